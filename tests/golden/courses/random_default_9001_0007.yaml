# random course 7 of seed 9001, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9001_0007
friction: 0.0271
deviation_m: 1.17
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-3.249, -6.254]
  - [1.233, -7.183]
  - [2.319, -16.998]
  - [12.155, -11.613]
  - [12.995, -15.557]
  ramps:
  - {at_m: 13.791, length_m: 2.495, angle_rad: 0.714}
  - {at_m: 23.482, length_m: 2.501954848821853, angle_rad: -0.7115938170873531}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [9.749, -0.5]
  - [12.995, -15.557]
  ramps:
  - {at_m: 3.102, length_m: 1.488, angle_rad: 0.123}
  - {at_m: 6.983, length_m: 0.24502706302997096, angle_rad: -0.8406430894506}
zones:
- friction: 0.0576
  polygon:
  - [0.01, -9.498]
  - [0.218, -11.372]
  - [3.14, -11.048]
  - [2.932, -9.174]
- friction: 0.0713
  polygon:
  - [3.023, -1.627]
  - [4.497, -1.703]
  - [4.648, 1.234]
  - [3.173, 1.309]
- friction: 0.0765
  polygon:
  - [11.735, -6.415]
  - [8.297, -7.398]
  - [8.83, -10.959]
  - [9.075, -11.143]
- friction: 0.0864
  polygon:
  - [13.023, -13.058]
  - [12.984, -9.356]
  - [11.868, -9.368]
  - [11.907, -13.069]
- friction: 0.0464
  polygon:
  - [14.683, -9.662]
  - [11.866, -8.699]
  - [11.17, -10.732]
  - [13.987, -11.696]
