# random course 10 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0010
friction: 0.4822
deviation_m: 1.14
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [6.269, 0.066]
  - [16.531, 8.31]
  - [26.846, 2.423]
  ramps:
  - {at_m: 9.712, length_m: 1.305, angle_rad: 0.602}
  - {at_m: 14.056, length_m: 2.6269812782217485, angle_rad: -0.2851649050639582}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [8.545, -6.871]
  - [30.118, -3.867]
  - [26.846, 2.423]
  ramps:
  - {at_m: 13.379, length_m: 3.369, angle_rad: 0.456}
  - {at_m: 35.734, length_m: 2.4278509945116467, angle_rad: -0.6574049221622573}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [7.853, 14.05]
  - [20.557, 16.029]
  - [26.846, 2.423]
  ramps:
  - {at_m: 2.984, length_m: 4.073, angle_rad: 0.648}
  - {at_m: 9.267, length_m: 3.5398148369836644, angle_rad: -0.767737691422285}
  - {at_m: 19.488, length_m: 2.189, angle_rad: 0.225}
  - {at_m: 26.114, length_m: 0.9884583030611976, angle_rad: -0.5167790646120847}
zones:
- friction: 0.054
  polygon:
  - [13.241, 3.82]
  - [15.207, 5.399]
  - [13.403, 7.644]
  - [11.438, 6.065]
- friction: 0.2475
  polygon:
  - [30.017, -0.552]
  - [29.13, 1.153]
  - [26.575, -0.176]
  - [27.462, -1.881]
- friction: 0.152
  polygon:
  - [2.713, 1.902]
  - [4.297, 4.737]
  - [1.783, 6.142]
  - [0.199, 3.307]
