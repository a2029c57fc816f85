# random course 61 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0061
friction: 0.6891
deviation_m: 1.07
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-7.271, -0.334]
  - [-6.433, -10.033]
  - [-10.344, -9.548]
  - [-15.124, -7.813]
  - [-15.993, -3.947]
  ramps:
  - {at_m: 9.265, length_m: 1.004, angle_rad: 0.445}
  - {at_m: 18.884, length_m: 0.5914778706755636, angle_rad: -0.8193141210871329}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-4.514, 5.43]
  - [-15.993, -3.947]
  ramps:
  - {at_m: 2.69, length_m: 2.476, angle_rad: 0.596}
  - {at_m: 9.549, length_m: 2.379934381484704, angle_rad: -0.6236412946683272}
zones: []
