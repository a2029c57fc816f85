# random course 167 of seed 107, terrain_speed.course_gen (terrain-speed courses random)
name: random_s107_0167
friction: 0.0158
deviation_m: 1.73
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [3.128, 0.82]
  - [-2.615, -4.249]
  - [-0.732, -6.901]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-7.776, -2.966]
  - [-0.732, -6.901]
  ramps: []
zones:
- friction: 0.5204
  polygon:
  - [-0.243, -4.163]
  - [-7.97, -1.395]
  - [-9.17, -4.745]
  - [-1.443, -7.513]
- friction: 0.0106
  polygon:
  - [0.926, 0.172]
  - [-8.666, 3.918]
  - [-11.89, -4.338]
  - [-2.298, -8.083]
- friction: 0.0082
  polygon:
  - [9.413, 1.162]
  - [-1.307, 6.928]
  - [-6.789, -3.264]
  - [3.931, -9.03]
- friction: 0.3107
  polygon:
  - [-0.451, -9.158]
  - [4.597, 3.243]
  - [-0.59, 5.354]
  - [-5.637, -7.047]
