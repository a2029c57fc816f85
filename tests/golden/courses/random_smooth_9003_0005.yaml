# random course 5 of seed 9003, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9003_0005
friction: 0.0363
deviation_m: 3.27
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [12.01, -3.659]
  - [12.163, -3.731]
  - [12.289, -3.845]
  - [12.376, -3.989]
  - [12.418, -4.153]
  - [13.677, -16.228]
  ramps:
  - {at_m: 17.0118, length_m: 3.262, angle_rad: 0.172}
  - {at_m: 22.1168, length_m: 0.7338048534162288, angle_rad: -0.8645930828717969}
zones:
- friction: 0.723
  polygon:
  - [9.789, -13.361]
  - [9.838, -13.834]
  - [16.94, -13.094]
  - [16.89, -12.62]
