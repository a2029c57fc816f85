# random course 31 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0031
friction: 0.6351
deviation_m: 1.07
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-1.334, 10.084]
  - [-4.547, 12.123]
  ramps:
  - {at_m: 1.857, length_m: 3.481, angle_rad: 0.108}
  - {at_m: 12.042, length_m: 0.5107210240506418, angle_rad: -0.8251979348682068}
zones:
- friction: 0.0532
  polygon:
  - [-2.179, 12.243]
  - [-2.471, 12.428]
  - [-3.94, 10.115]
  - [-3.647, 9.929]
