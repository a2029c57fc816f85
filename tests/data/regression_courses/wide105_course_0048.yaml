# random course 48 of seed 105, terrain_speed.course_gen (terrain-speed courses random)
name: random_s105_0048
friction: 0.0338
deviation_m: 2.05
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-4.529, 2.333]
  - [-0.13, -2.269]
  - [-8.383, -7.605]
  - [-1.549, -18.787]
  - [4.384, -9.02]
  ramps:
  - {at_m: 14.614, length_m: 1.65, angle_rad: 0.161}
  - {at_m: 17.15, length_m: 0.7669559293245469, angle_rad: -0.35210548400340863}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [11.377, 5.533]
  - [9.744, 1.952]
  - [10.465, -3.668]
  - [4.384, -9.02]
  ramps: []
zones:
- friction: 0.0315
  polygon:
  - [-4.054, -2.008]
  - [-5.422, -2.892]
  - [-2.87, -6.839]
  - [-1.502, -5.954]
- friction: 0.155
  polygon:
  - [-6.183, -3.384]
  - [-6.788, -3.775]
  - [-4.236, -7.722]
  - [-3.632, -7.331]
- friction: 0.5884
  polygon:
  - [10.32, 3.009]
  - [-0.332, 7.915]
  - [-3.647, 0.719]
  - [7.005, -4.187]
- friction: 0.0313
  polygon:
  - [1.86, -1.487]
  - [2.987, -0.121]
  - [1.98, 0.71]
  - [0.852, -0.656]
- friction: 0.005
  polygon:
  - [4.493, -5.521]
  - [-1.672, 6.776]
  - [-5.666, 4.773]
  - [0.499, -7.524]
