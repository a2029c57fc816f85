# random course 30 of seed 2, terrain_speed.course_gen (terrain-speed courses random)
name: random_s2_0030
friction: 0.0078
deviation_m: 1.35
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-2.512, -6.595]
  - [7.897, -15.619]
  ramps:
  - {at_m: 2.641, length_m: 0.551, angle_rad: 0.509}
  - {at_m: 4.603, length_m: 0.46341073632923296, angle_rad: -0.6180041643433715}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [12.207, 3.448]
  - [7.866, -5.0]
  - [17.174, -1.507]
  - [7.897, -15.619]
  ramps: []
zones:
- friction: 0.2451
  polygon:
  - [-3.18, -3.714]
  - [-3.315, -4.067]
  - [-0.231, -5.242]
  - [-0.096, -4.889]
- friction: 0.2801
  polygon:
  - [5.484, -11.247]
  - [4.681, -10.493]
  - [3.753, -10.097]
  - [0.027, -12.789]
  - [1.174, -15.424]
  - [1.789, -15.798]
  - [1.897, -15.845]
  - [3.265, -16.063]
- friction: 0.0091
  polygon:
  - [4.415, -15.777]
  - [8.066, -11.953]
  - [6.449, -10.409]
  - [2.798, -14.233]
