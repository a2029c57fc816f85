# random course 95 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0095
friction: 0.6509
deviation_m: 0.73
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [2.488, 12.386]
  - [0.151, 9.808]
  - [-12.887, 9.207]
  - [-20.803, 19.897]
  - [-17.432, 31.114]
  - [-14.984, 26.937]
  ramps:
  - {at_m: 1.847, length_m: 3.028, angle_rad: 0.131}
  - {at_m: 18.131, length_m: 1.516, angle_rad: 0.546}
  - {at_m: 22.697, length_m: 5.262945408568381, angle_rad: -0.22666799103725105}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-13.36, 0.793]
  - [-14.984, 26.937]
  ramps:
  - {at_m: 15.589, length_m: 0.594, angle_rad: 0.117}
  - {at_m: 20.294, length_m: 0.11024446387548044, angle_rad: -0.6802169848851936}
zones:
- friction: 0.4349
  polygon:
  - [1.374, 1.608]
  - [1.965, 4.551]
  - [-0.055, 4.957]
  - [-0.646, 2.014]
- friction: 0.0887
  polygon:
  - [-12.469, 3.058]
  - [-12.505, 3.647]
  - [-14.561, 3.519]
  - [-14.525, 2.93]
