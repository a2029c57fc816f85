# random course 48 of seed 6, terrain_speed.course_gen (terrain-speed courses random)
name: random_s6_0048
friction: 0.5603
deviation_m: 1.89
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-11.344, 7.191]
  - [-18.066, 11.185]
  - [-8.49, 12.75]
  - [-0.334, 17.321]
  ramps:
  - {at_m: 2.005, length_m: 0.706, angle_rad: 0.128}
  - {at_m: 5.875, length_m: 0.4650245292244914, angle_rad: -0.1950334177121258}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [12.209, 19.918]
  - [-0.334, 17.321]
  ramps: []
zones:
- friction: 0.0154
  polygon:
  - [7.222, 8.388]
  - [7.298, 12.197]
  - [5.12, 12.24]
  - [5.045, 8.431]
- friction: 0.0423
  polygon:
  - [-8.017, 11.987]
  - [-8.535, 11.514]
  - [-7.377, 10.46]
- friction: 0.0386
  polygon:
  - [-3.409, 8.923]
  - [3.198, 14.932]
  - [-2.151, 20.814]
  - [-8.759, 14.804]
- friction: 0.0107
  polygon:
  - [13.107, 24.616]
  - [9.334, 23.733]
  - [8.464, 22.079]
  - [9.428, 17.025]
  - [13.137, 15.208]
  - [16.619, 17.415]
  - [17.516, 18.769]
