# random course 14 of seed 2, terrain_speed.course_gen (terrain-speed courses random)
name: random_s2_0014
friction: 0.0124
deviation_m: 3.2
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-3.555, 5.786]
  - [-7.992, 7.517]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [12.236, 11.21]
  - [0.255, 16.062]
  - [-7.992, 7.517]
  ramps: []
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [8.728, 7.074]
  - [-7.992, 7.517]
  ramps: []
zones:
- friction: 0.0473
  polygon:
  - [4.419, 9.056]
  - [-0.453, 10.744]
  - [-2.99, 8.649]
  - [-3.383, 5.571]
  - [-2.847, 4.296]
  - [4.02, 3.638]
- friction: 0.3958
  polygon:
  - [-9.213, 10.311]
  - [-11.06, 8.437]
  - [-10.65, 6.495]
  - [-6.314, 4.701]
  - [-5.96, 5.576]
  - [-5.573, 5.481]
  - [-5.733, 6.694]
- friction: 0.0961
  polygon:
  - [12.901, 10.942]
  - [11.309, 11.903]
  - [11.882, 7.593]
