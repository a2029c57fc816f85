# random course 76 of seed 5, terrain_speed.course_gen (terrain-speed courses random)
name: random_s5_0076
friction: 0.0046
deviation_m: 1.4
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-0.138, 9.273]
  - [11.57, 10.299]
  - [8.157, 22.519]
  - [9.127, 31.627]
  ramps:
  - {at_m: 11.606, length_m: 2.958, angle_rad: 0.372}
  - {at_m: 17.115, length_m: 1.4066008500253226, angle_rad: -0.8700730128904071}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [11.662, -3.805]
  - [19.486, 30.639]
  - [9.127, 31.627]
  ramps:
  - {at_m: 2.245, length_m: 3.71, angle_rad: 0.321}
  - {at_m: 8.139, length_m: 2.146801514553965, angle_rad: -0.576698149899661}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-2.354, 21.166]
  - [-7.155, 26.965]
  - [9.127, 31.627]
  ramps: []
zones:
- friction: 0.0668
  polygon:
  - [2.333, 7.783]
  - [5.079, 8.024]
  - [4.782, 11.411]
  - [2.037, 11.17]
- friction: 0.0644
  polygon:
  - [7.21, -4.141]
  - [8.921, -4.699]
  - [9.976, -1.467]
  - [8.265, -0.908]
- friction: 0.7248
  polygon:
  - [10.514, 19.773]
  - [7.116, 18.983]
  - [5.362, 12.695]
  - [10.557, 10.958]
  - [11.301, 12.187]
