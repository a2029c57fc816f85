# random course 92 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0092
friction: 0.3677
deviation_m: 1.63
walls: true
start_elevation_m: 1.25
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [8.421, -3.369]
  - [17.201, -1.142]
  - [21.486, -8.634]
  - [26.81, -7.893]
  - [28.069, -15.025]
  ramps:
  - {at_m: 12.927, length_m: 0.616, angle_rad: 0.221}
  - {at_m: 20.784, length_m: 3.465, angle_rad: 0.293}
zones: []
