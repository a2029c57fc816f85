# random course 82 of seed 6, terrain_speed.course_gen (terrain-speed courses random)
name: random_s6_0082
friction: 0.12
deviation_m: 0.87
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [1.578, 3.342]
  - [2.279, 7.519]
  - [-4.667, -4.4]
  - [1.455, -7.894]
  - [5.471, -14.818]
  ramps:
  - {at_m: 23.471, length_m: 2.162, angle_rad: 0.141}
  - {at_m: 31.038, length_m: 0.745216210670338, angle_rad: -0.41994593331505947}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [9.791, 2.313]
  - [8.464, -1.02]
  - [11.815, -1.826]
  - [5.471, -14.818]
  ramps:
  - {at_m: 3.312, length_m: 2.301, angle_rad: 0.629}
  - {at_m: 6.411, length_m: 2.258244552325366, angle_rad: -0.6428455657984539}
  - {at_m: 20.015, length_m: 3.171, angle_rad: 0.16}
  - {at_m: 24.597, length_m: 1.1637400727616998, angle_rad: -0.4490566114208726}
zones:
- friction: 0.4187
  polygon:
  - [3.492, -0.377]
  - [5.303, 0.051]
  - [4.765, 2.328]
  - [2.954, 1.9]
- friction: 0.1195
  polygon:
  - [6.508, 0.335]
  - [8.267, 0.751]
  - [7.729, 3.028]
  - [5.97, 2.613]
- friction: 0.1769
  polygon:
  - [7.472, -8.054]
  - [7.012, -8.996]
  - [9.114, -10.023]
  - [9.574, -9.081]
