# random course 75 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0075
friction: 0.0675
deviation_m: 0.64
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [0.06, 11.752]
  - [2.308, 7.229]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [7.208, -3.441]
  - [13.766, 2.636]
  - [2.308, 7.229]
  ramps:
  - {at_m: 2.225, length_m: 0.79, angle_rad: 0.568}
  - {at_m: 6.507, length_m: 0.5431951697895249, angle_rad: -0.898458118366155}
  - {at_m: 19.422, length_m: 3.878, angle_rad: 0.547}
  - {at_m: 24.639, length_m: 3.786703898040577, angle_rad: -0.5617491890879668}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-7.243, 8.41]
  - [-3.927, 7.403]
  - [2.308, 7.229]
  ramps: []
zones:
- friction: 0.1844
  polygon:
  - [5.467, -3.652]
  - [5.773, -3.797]
  - [6.582, -2.101]
  - [6.277, -1.955]
- friction: 0.0317
  polygon:
  - [4.266, 9.724]
  - [-1.649, 11.402]
  - [-2.389, 8.794]
  - [3.526, 7.116]
