# random course 25 of seed 2, terrain_speed.course_gen (terrain-speed courses random)
name: random_s2_0025
friction: 0.007
deviation_m: 3.1
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [0.845, -3.816]
  - [-3.121, -4.324]
  - [-1.597, 0.23]
  ramps: []
zones: []
