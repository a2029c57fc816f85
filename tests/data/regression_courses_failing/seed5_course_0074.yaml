# random course 74 of seed 5, terrain_speed.course_gen (terrain-speed courses random)
name: random_s5_0074
friction: 0.008
deviation_m: 1.62
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-4.16, 3.724]
  - [1.816, -7.151]
  - [-1.114, -13.286]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-14.183, -11.484]
  - [-10.475, -13.795]
  - [-1.114, -13.286]
  ramps:
  - {at_m: 26.26, length_m: 0.575, angle_rad: 0.259}
  - {at_m: 28.898, length_m: 0.2928424644877922, angle_rad: -0.5269312740541096}
zones:
- friction: 0.228
  polygon:
  - [-4.101, -15.371]
  - [-3.848, -15.357]
  - [-4.056, -11.523]
  - [-4.309, -11.537]
