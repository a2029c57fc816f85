# random course 40 of seed 2, terrain_speed.course_gen (terrain-speed courses random)
name: random_s2_0040
friction: 0.4765
deviation_m: 2.19
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [6.338, 7.029]
  - [9.933, 6.427]
  - [4.839, 3.059]
  - [7.754, -1.231]
  - [13.213, -7.837]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-0.347, -8.539]
  - [-0.165, -13.473]
  - [5.176, -21.61]
  - [13.213, -7.837]
  ramps:
  - {at_m: 26.839, length_m: 2.716, angle_rad: 0.419}
  - {at_m: 31.635, length_m: 3.488344387286695, angle_rad: -0.3223203711899151}
zones:
- friction: 0.1143
  polygon:
  - [1.638, -5.41]
  - [1.561, -2.511]
  - [-0.993, -2.579]
  - [-0.916, -5.477]
- friction: 0.0163
  polygon:
  - [2.783, -12.163]
  - [1.577, -10.079]
  - [-3.202, -10.776]
  - [-3.271, -10.879]
  - [-3.786, -12.891]
  - [-3.484, -14.062]
  - [-0.422, -15.97]
- friction: 0.0225
  polygon:
  - [8.416, -1.452]
  - [8.577, 5.356]
  - [5.001, 5.44]
  - [4.84, -1.368]
- friction: 0.3107
  polygon:
  - [8.361, -4.357]
  - [-0.737, -0.355]
  - [-4.694, -9.35]
  - [4.404, -13.352]
