# random course 74 of seed 3, terrain_speed.course_gen (terrain-speed courses random)
name: random_s3_0074
friction: 0.7229
deviation_m: 1.97
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-1.247, -6.061]
  - [6.454, 1.071]
  - [5.049, 10.894]
  ramps: []
zones:
- friction: 0.0574
  polygon:
  - [0.461, -2.47]
  - [0.886, -9.022]
  - [1.103, -7.974]
  - [2.245, -7.706]
  - [2.468, -7.715]
- friction: 0.1258
  polygon:
  - [8.212, 3.043]
  - [3.861, 5.564]
  - [1.979, 2.316]
  - [6.33, -0.205]
- friction: 0.5007
  polygon:
  - [4.826, 12.015]
  - [2.761, 11.307]
  - [2.113, 10.71]
  - [2.133, 9.942]
  - [3.249, 7.829]
- friction: 0.015
  polygon:
  - [-1.233, -4.712]
  - [-2.771, -5.356]
  - [-2.523, -6.162]
  - [-2.476, -6.68]
  - [-0.523, -6.209]
