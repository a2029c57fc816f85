# random course 2 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0002
friction: 0.9424
deviation_m: 1.2
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-3.828, -1.237]
  - [-2.726, -9.888]
  - [1.881, -7.861]
  ramps:
  - {at_m: 6.222, length_m: 3.114, angle_rad: 0.516}
zones:
- friction: 0.4584
  polygon:
  - [-6.94, -3.87]
  - [1.939, 0.098]
  - [0.652, 2.977]
  - [-8.227, -0.991]
