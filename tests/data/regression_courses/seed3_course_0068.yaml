# random course 68 of seed 3, terrain_speed.course_gen (terrain-speed courses random)
name: random_s3_0068
friction: 0.7022
deviation_m: 1.3
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [6.166, -1.812]
  - [8.445, 2.647]
  - [6.805, -6.945]
  ramps: []
zones:
- friction: 0.9039
  polygon:
  - [8.206, -2.097]
  - [5.201, 1.353]
  - [2.484, -1.013]
  - [5.489, -4.463]
- friction: 0.0095
  polygon:
  - [11.084, 2.846]
  - [6.282, 2.461]
  - [6.206, 1.425]
  - [6.405, 0.72]
