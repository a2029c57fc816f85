# random course 0 of seed 9003, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9003_0000
friction: 0.8796
deviation_m: 1.26
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [7.579, 0.737]
  - [7.771, 0.761]
  - [7.961, 0.793]
  - [8.149, 0.835]
  - [8.335, 0.887]
  - [8.518, 0.947]
  - [8.698, 1.016]
  - [8.874, 1.094]
  - [9.047, 1.181]
  - [15.705, 4.73]
  ramps:
  - {at_m: 2.607, length_m: 2.597, angle_rad: 0.435}
  - {at_m: 10.9277, length_m: 2.381697061139698, angle_rad: -0.47743831765756783}
zones:
- friction: 0.0156
  polygon:
  - [0.32, 1.242]
  - [-0.333, 1.037]
  - [-0.953, -0.166]
  - [0.212, -0.557]
  - [0.537, -0.458]
