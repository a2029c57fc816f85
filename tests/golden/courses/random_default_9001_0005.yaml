# random course 5 of seed 9001, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9001_0005
friction: 0.0924
deviation_m: 0.93
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-0.423, -4.891]
  - [4.263, -16.09]
  - [3.111, -19.935]
  - [-7.627, -25.554]
  - [-10.321, -26.968]
  ramps:
  - {at_m: 7.253, length_m: 2.228, angle_rad: 0.363}
  - {at_m: 12.548, length_m: 1.2886882610240038, angle_rad: -0.6609850939748915}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-8.731, 1.799]
  - [-7.624, -2.924]
  - [-10.321, -26.968]
  ramps:
  - {at_m: 1.851, length_m: 1.407, angle_rad: 0.189}
  - {at_m: 4.675, length_m: 2.488, angle_rad: 0.401}
  - {at_m: 16.024, length_m: 1.903541257625971, angle_rad: -0.70634407663021}
  - {at_m: 20.964, length_m: 3.222, angle_rad: 0.762}
  - {at_m: 25.415, length_m: 5.772418196400291, angle_rad: -0.39558144267792195}
zones:
- friction: 0.1796
  polygon:
  - [-0.653, -7.528]
  - [0.151, -9.449]
  - [2.42, -8.5]
  - [1.616, -6.578]
- friction: 0.0548
  polygon:
  - [-9.098, -5.031]
  - [-9.26, -6.47]
  - [-6.815, -6.745]
  - [-6.653, -5.306]
