# random course 48 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0048
friction: 0.097
deviation_m: 0.67
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [10.571, 7.531]
  - [2.114, 16.892]
  ramps:
  - {at_m: 15.491, length_m: 4.382, angle_rad: 0.41}
  - {at_m: 22.143, length_m: 2.4546619470664273, angle_rad: -0.7917547087689237}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-2.136, 11.28]
  - [-10.795, 18.459]
  - [2.114, 16.892]
  ramps:
  - {at_m: 2.131, length_m: 1.304, angle_rad: 0.481}
  - {at_m: 6.631, length_m: 0.8166528640386184, angle_rad: -0.8312393971129381}
  - {at_m: 12.967, length_m: 2.401, angle_rad: 0.473}
  - {at_m: 18.3, length_m: 1.5609884399323544, angle_rad: -0.7763893296258686}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [11.054, -2.972]
  - [8.171, 2.793]
  - [13.686, 17.85]
  - [2.114, 16.892]
  ramps:
  - {at_m: 2.173, length_m: 1.054, angle_rad: 0.106}
  - {at_m: 13.175, length_m: 0.307185826157404, angle_rad: -0.3715079970205689}
zones:
- friction: 0.091
  polygon:
  - [5.148, 14.981]
  - [3.992, 16.261]
  - [2.552, 14.96]
  - [3.708, 13.68]
- friction: 0.1373
  polygon:
  - [11.709, 17.525]
  - [10.376, 18.559]
  - [9.985, 18.055]
  - [11.318, 17.021]
