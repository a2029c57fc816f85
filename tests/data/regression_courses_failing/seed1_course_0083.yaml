# random course 83 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0083
friction: 0.3475
deviation_m: 3.47
walls: false
start_elevation_m: 1.45
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-12.314, -0.645]
  - [-12.58, 3.94]
  ramps:
  - {at_m: 2.16, length_m: 2.726, angle_rad: 0.143}
  - {at_m: 6.978, length_m: 0.8730967882450833, angle_rad: -0.4611265846190994}
zones:
- friction: 0.0511
  polygon:
  - [-7.166, 3.4]
  - [-7.946, 3.359]
  - [-7.552, -4.171]
  - [-6.771, -4.13]
