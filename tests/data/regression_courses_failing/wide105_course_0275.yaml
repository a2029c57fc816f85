# random course 275 of seed 105, terrain_speed.course_gen (terrain-speed courses random)
name: random_s105_0275
friction: 0.0709
deviation_m: 0.36
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-7.81, -8.385]
  - [-16.468, -16.1]
  ramps:
  - {at_m: 2.662, length_m: 4.123, angle_rad: 0.257}
  - {at_m: 14.306, length_m: 2.2132572198376823, angle_rad: -0.4932642386826216}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [6.645, -9.032]
  - [2.966, -6.045]
  - [-16.468, -16.1]
  ramps:
  - {at_m: 3.489, length_m: 2.147, angle_rad: 0.914}
  - {at_m: 6.123, length_m: 2.843388693465027, angle_rad: -0.640992635598963}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [9.194, -7.475]
  - [0.879, -12.117]
  - [-5.764, -9.144]
  - [-16.468, -16.1]
  ramps: []
zones:
- friction: 0.1737
  polygon:
  - [-10.375, -9.786]
  - [-11.83, -11.083]
  - [-10.952, -12.069]
  - [-9.497, -10.772]
- friction: 0.0253
  polygon:
  - [3.097, -5.323]
  - [4.447, -7.159]
  - [5.511, -6.377]
  - [4.16, -4.541]
