# random course 90 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0090
friction: 0.1475
deviation_m: 0.77
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-1.596, 4.167]
  - [2.014, 5.244]
  - [6.692, 8.77]
  - [15.037, 2.331]
  - [18.638, 8.016]
  - [19.841, 11.703]
  ramps:
  - {at_m: 16.15, length_m: 2.815, angle_rad: 0.204}
  - {at_m: 32.927, length_m: 1.2230231475235436, angle_rad: -0.4850939018574648}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-2.434, 2.548]
  - [-5.77, 9.901]
  - [11.076, 13.244]
  - [19.841, 11.703]
  ramps:
  - {at_m: 5.887, length_m: 2.237, angle_rad: 0.8}
  - {at_m: 30.363, length_m: 2.650243364639352, angle_rad: -0.6503955059178619}
zones:
- friction: 0.2751
  polygon:
  - [7.671, 6.663]
  - [9.854, 4.979]
  - [11.161, 6.673]
  - [8.979, 8.357]
- friction: 0.1604
  polygon:
  - [6.5, 6.055]
  - [3.508, 8.28]
  - [1.78, 5.957]
  - [4.772, 3.732]
