# random course 6 of seed 9001, terrain_speed.course_gen (terrain-speed courses random)
name: random_s9001_0006
friction: 0.1158
deviation_m: 0.72
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-10.915, 2.486]
  - [-18.083, -8.152]
  - [-22.043, -11.035]
  ramps:
  - {at_m: 26.404, length_m: 1.246, angle_rad: 0.493}
zones:
- friction: 0.8042
  polygon:
  - [-3.177, -2.581]
  - [-1.015, 2.238]
  - [-2.58, 2.94]
  - [-4.742, -1.878]
- friction: 0.1715
  polygon:
  - [-8.734, 0.537]
  - [-12.25, 6.209]
  - [-14.479, 4.827]
  - [-10.963, -0.845]
