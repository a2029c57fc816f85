# random course 2 of seed 9002, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9002_0002
friction: 0.0087
deviation_m: 1.2
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-13.52, -2.804]
  - [-13.107, -7.71]
  - [-17.823, -8.147]
  - [-20.506, -0.097]
  - [-7.18, 1.28]
  - [-0.404, 12.625]
  ramps:
  - {at_m: 3.07, length_m: 4.172, angle_rad: 0.468}
  - {at_m: 9.563, length_m: 2.9387143400472846, angle_rad: -0.6950392939629236}
  - {at_m: 34.62, length_m: 6.886, angle_rad: 0.474}
  - {at_m: 47.656, length_m: 5.968509387877407, angle_rad: -0.554613909864875}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [14.181, -0.184]
  - [12.19, 10.752]
  - [-0.404, 12.625]
  ramps:
  - {at_m: 3.045, length_m: 5.744, angle_rad: 0.374}
  - {at_m: 10.788, length_m: 2.67483453992635, angle_rad: -0.9019592605342371}
zones:
- friction: 0.139
  polygon:
  - [-3.311, 0.845]
  - [-6.956, 0.089]
  - [-6.347, -2.848]
  - [-2.701, -2.092]
- friction: 0.2296
  polygon:
  - [-17.699, -1.315]
  - [-11.604, -0.685]
  - [-11.913, 2.299]
  - [-18.007, 1.669]
- friction: 0.5383
  polygon:
  - [-4.71, 2.491]
  - [-2.108, 6.847]
  - [-4.683, 8.385]
  - [-7.285, 4.029]
- friction: 0.0228
  polygon:
  - [10.768, -1.64]
  - [12.426, -1.661]
  - [12.465, 1.338]
  - [10.807, 1.36]
