# random course 84 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0084
friction: 0.0503
deviation_m: 0.7
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [2.529, 2.431]
  - [14.453, 3.153]
  - [10.497, 14.459]
  - [19.119, 14.54]
  ramps:
  - {at_m: 5.281, length_m: 1.907, angle_rad: 0.222}
  - {at_m: 29.913, length_m: 1.1280456618676342, angle_rad: -0.3814035404645736}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [9.63, 20.128]
  - [15.836, 17.756]
  - [19.119, 14.54]
  ramps: []
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [9.437, -3.711]
  - [19.855, -0.223]
  - [19.119, 14.54]
  ramps:
  - {at_m: 2.487, length_m: 2.216, angle_rad: 0.848}
  - {at_m: 11.711, length_m: 2.226754746799095, angle_rad: -0.8425410893597078}
  - {at_m: 23.381, length_m: 2.47, angle_rad: 0.229}
  - {at_m: 29.815, length_m: 1.7631230020756545, angle_rad: -0.3236348686822943}
zones:
- friction: 0.0585
  polygon:
  - [20.742, 2.078]
  - [20.622, 4.481]
  - [18.624, 4.381]
  - [18.744, 1.979]
- friction: 0.6854
  polygon:
  - [3.957, 1.676]
  - [1.512, 4.039]
  - [-0.739, 1.71]
  - [1.706, -0.653]
- friction: 0.0078
  polygon:
  - [9.136, 11.944]
  - [7.739, 14.492]
  - [1.975, 14.585]
- friction: 0.0103
  polygon:
  - [5.371, 15.891]
  - [0.016, 12.612]
  - [9.76, 7.876]
