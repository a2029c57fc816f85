# random course 5 of seed 103, terrain_speed.course_gen (terrain-speed courses random)
name: random_s103_0005
friction: 0.9279
deviation_m: 4.75
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-4.547, 3.656]
  - [-7.907, 3.634]
  - [-2.913, 12.817]
  - [-5.538, 11.046]
  ramps: []
zones:
- friction: 0.362
  polygon:
  - [-4.002, 9.293]
  - [-11.73, 9.406]
  - [-11.973, 8.931]
  - [-6.916, 2.803]
  - [-6.473, 2.927]
  - [-5.414, 3.451]
  - [-3.674, 5.743]
- friction: 0.0556
  polygon:
  - [2.943, 13.127]
  - [-8.143, 23.105]
  - [-14.75, 15.764]
  - [-3.663, 5.786]
- friction: 0.1412
  polygon:
  - [-2.558, 12.359]
  - [-12.863, 12.965]
  - [-13.429, 9.577]
- friction: 0.0063
  polygon:
  - [-14.576, 3.652]
  - [-6.577, 3.796]
  - [-6.677, 9.353]
  - [-14.676, 9.209]
