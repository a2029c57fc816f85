# random course 3 of seed 9001, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9001_0003
friction: 0.0575
deviation_m: 1.72
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [10.442, -7.367]
  - [15.542, -3.682]
  - [20.29, 9.449]
  - [15.71, 17.613]
  - [4.81, 16.57]
  ramps:
  - {at_m: 3.255, length_m: 2.047, angle_rad: 0.5}
  - {at_m: 36.1, length_m: 1.5503960637732654, angle_rad: -0.6854084538371983}
  - {at_m: 45.893, length_m: 3.357, angle_rad: 0.258}
  - {at_m: 51.228, length_m: 1.2593725725629334, angle_rad: -0.7479315903842622}
zones:
- friction: 0.2154
  polygon:
  - [12.036, 19.291]
  - [8.805, 18.981]
  - [9.189, 14.96]
  - [12.421, 15.269]
- friction: 0.4616
  polygon:
  - [6.725, 18.782]
  - [5.806, 18.695]
  - [6.191, 14.673]
  - [7.11, 14.761]
- friction: 0.0122
  polygon:
  - [5.485, 18.517]
  - [4.706, 18.498]
  - [4.417, 18.331]
  - [4.376, 18.296]
  - [4.232, 18.143]
  - [4.079, 17.881]
  - [4.978, 16.331]
