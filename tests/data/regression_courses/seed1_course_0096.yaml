# random course 96 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0096
friction: 0.265
deviation_m: 0.95
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [3.287, -3.05]
  - [5.637, 1.378]
  - [14.963, 0.255]
  - [19.76, -8.542]
  - [23.685, -7.308]
  ramps:
  - {at_m: 7.557, length_m: 0.515, angle_rad: 0.846}
  - {at_m: 12.423, length_m: 0.49693969040857994, angle_rad: -0.8880487641470057}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [3.587, -15.396]
  - [18.59, -13.385]
  - [23.685, -7.308]
  ramps:
  - {at_m: 18.817, length_m: 4.243, angle_rad: 0.116}
  - {at_m: 24.656, length_m: 2.1953492456847767, angle_rad: -0.22560216154999715}
zones:
- friction: 0.2404
  polygon:
  - [8.393, -0.213]
  - [8.704, -0.25]
  - [9.003, 2.232]
  - [8.691, 2.269]
- friction: 0.0132
  polygon:
  - [1.507, 3.842]
  - [-2.233, -3.213]
  - [0.761, -4.561]
  - [2.551, -3.76]
- friction: 0.0107
  polygon:
  - [-2.619, -11.116]
  - [7.578, -10.207]
  - [6.87, -2.26]
  - [-3.327, -3.169]
