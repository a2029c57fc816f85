# random course 91 of seed 3, terrain_speed.course_gen (terrain-speed courses random)
name: random_s3_0091
friction: 0.3237
deviation_m: 0.58
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [4.978, 3.911]
  - [4.525, 7.913]
  - [-7.573, 8.656]
  ramps:
  - {at_m: 2.577, length_m: 3.468, angle_rad: 0.694}
  - {at_m: 12.424, length_m: 3.16980536005332, angle_rad: -0.7751007823208969}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-10.069, -6.752]
  - [-12.37, -4.871]
  - [-7.573, 8.656]
  ramps:
  - {at_m: 3.329, length_m: 3.563, angle_rad: 0.629}
  - {at_m: 17.808, length_m: 5.416262987743167, angle_rad: -0.3974056714127082}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-1.845, 6.445]
  - [-7.573, 8.656]
  ramps: []
zones:
- friction: 0.5952
  polygon:
  - [2.57, 0.9]
  - [4.666, 2.547]
  - [3.579, 3.931]
  - [1.483, 2.284]
- friction: 0.3608
  polygon:
  - [2.517, 8.918]
  - [0.257, 9.057]
  - [0.149, 7.3]
  - [2.409, 7.161]
- friction: 0.142
  polygon:
  - [-3.255, -1.123]
  - [-5.648, -2.728]
  - [-4.668, -4.19]
  - [-2.275, -2.585]
- friction: 0.1315
  polygon:
  - [-0.931, 10.403]
  - [-1.311, 11.124]
  - [-8.186, 11.791]
  - [-9.429, 8.523]
  - [-7.905, 5.372]
  - [-7.74, 5.236]
  - [-5.182, 4.298]
- friction: 0.026
  polygon:
  - [-5.585, 12.647]
  - [-7.684, 10.689]
  - [-6.68, 10.303]
  - [0.714, 3.96]
