# random course 4 of seed 9001, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9001_0004
friction: 0.1065
deviation_m: 1.26
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [2.272, 7.844]
  - [6.079, 9.677]
  - [14.378, 18.201]
  - [11.008, 20.515]
  - [12.195, 32.65]
  ramps:
  - {at_m: 15.497, length_m: 3.177, angle_rad: 0.31}
  - {at_m: 30.436, length_m: 8.780666220149156, angle_rad: -0.11060094945339093}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [20.642, 18.699]
  - [24.433, 32.021]
  - [12.195, 32.65]
  ramps:
  - {at_m: 31.295, length_m: 3.331, angle_rad: 0.247}
  - {at_m: 44.978, length_m: 1.827, angle_rad: 0.539}
  - {at_m: 48.835, length_m: 2.9878035636248614, angle_rad: -0.626660009044374}
zones:
- friction: 0.3217
  polygon:
  - [12.761, 22.413]
  - [13.611, 31.099]
  - [10.506, 31.402]
  - [9.656, 22.717]
- friction: 0.291
  polygon:
  - [21.242, 33.747]
  - [19.677, 33.828]
  - [19.516, 30.712]
  - [21.082, 30.631]
- friction: 0.3413
  polygon:
  - [2.232, 9.636]
  - [2.023, 8.731]
  - [2.564, 8.236]
  - [2.952, 8.28]
