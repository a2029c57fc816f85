# random course 205 of seed 105, terrain_speed.course_gen (terrain-speed courses random)
name: random_s105_0205
friction: 0.0637
deviation_m: 0.63
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-1.621, 8.584]
  - [-3.42, 11.599]
  - [-6.268, 12.656]
  - [-3.895, 7.373]
  - [-0.84, -6.278]
  - [-8.629, 2.65]
  - [-13.119, 5.828]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-12.976, -5.46]
  - [-15.435, -2.399]
  - [-13.119, 5.828]
  ramps: []
zones: []
