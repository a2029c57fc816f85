# random course 197 of seed 104, terrain_speed.course_gen (terrain-speed courses random)
name: random_s104_0197
friction: 0.3769
deviation_m: 0.38
walls: false
start_elevation_m: 0.55
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [2.096, -2.971]
  - [-1.847, -5.614]
  - [0.576, 4.427]
  - [2.876, 2.167]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-5.782, 7.245]
  - [-5.539, 9.935]
  - [2.876, 2.167]
  ramps:
  - {at_m: 2.455, length_m: 0.717, angle_rad: 0.119}
  - {at_m: 4.733, length_m: 0.12027981560653267, angle_rad: -0.7862344004786079}
zones:
- friction: 0.0216
  polygon:
  - [-1.0, 2.343]
  - [-1.444, 2.899]
  - [-2.507, 2.051]
  - [-2.063, 1.495]
