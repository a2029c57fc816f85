# random course 4 of seed 9002, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9002_0004
friction: 0.7898
deviation_m: 0.78
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-9.494, 4.937]
  - [-3.399, 3.649]
  ramps: []
zones:
- friction: 0.6201
  polygon:
  - [-1.216, -0.404]
  - [-2.951, 9.778]
  - [-10.264, 8.532]
  - [-8.529, -1.65]
