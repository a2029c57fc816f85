# random course 96 of seed 5, terrain_speed.course_gen (terrain-speed courses random)
name: random_s5_0096
friction: 0.0064
deviation_m: 1.34
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-4.226, -1.021]
  - [-3.565, -4.119]
  - [-15.062, -10.421]
  - [-18.792, -20.438]
  - [-22.863, -18.906]
  - [-22.586, -12.665]
  ramps:
  - {at_m: 9.694, length_m: 2.44, angle_rad: 0.787}
  - {at_m: 23.586, length_m: 2.837701224304209, angle_rad: -0.654773447521335}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-17.146, -3.821]
  - [-27.743, -8.332]
  - [-22.586, -12.665]
  ramps:
  - {at_m: 20.668, length_m: 3.677, angle_rad: 0.309}
  - {at_m: 31.651, length_m: 1.9930481938830729, angle_rad: -0.5956528728986077}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-6.769, -16.086]
  - [-14.878, -23.472]
  - [-22.586, -12.665]
  ramps: []
zones:
- friction: 0.0357
  polygon:
  - [-4.196, -18.328]
  - [-3.931, -11.509]
  - [-6.192, -11.421]
  - [-6.457, -18.24]
- friction: 0.0667
  polygon:
  - [-4.33, -17.751]
  - [-7.89, -15.071]
  - [-9.482, -17.185]
  - [-5.922, -19.865]
- friction: 0.0127
  polygon:
  - [1.633, -3.269]
  - [2.316, 2.968]
  - [-1.708, 3.408]
  - [-2.391, -2.829]
