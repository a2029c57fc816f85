# random course 92 of seed 4, terrain_speed.course_gen (terrain-speed courses random)
name: random_s4_0092
friction: 0.6582
deviation_m: 0.64
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-3.067, -3.132]
  - [-8.425, 8.168]
  ramps:
  - {at_m: 6.862, length_m: 3.443, angle_rad: 0.248}
  - {at_m: 12.903, length_m: 2.318285970871335, angle_rad: -0.37315276771918976}
zones:
- friction: 0.0152
  polygon:
  - [-5.939, 9.056]
  - [-7.005, 9.944]
  - [-9.311, 8.487]
  - [-9.908, 8.382]
  - [-6.911, 7.47]
- friction: 0.0068
  polygon:
  - [-1.874, -1.335]
  - [-2.71, -1.012]
  - [-4.649, -1.446]
  - [-3.337, -3.79]
