# random course 85 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0085
friction: 0.1283
deviation_m: 0.99
walls: false
start_elevation_m: 1.26
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [1.372, 7.991]
  - [-6.266, 8.549]
  ramps:
  - {at_m: 9.959, length_m: 0.932, angle_rad: 0.687}
  - {at_m: 11.777, length_m: 0.9086669008480004, angle_rad: -0.7082509265177053}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-6.762, -0.075]
  - [-6.266, 8.549]
  ramps:
  - {at_m: 2.515, length_m: 1.899, angle_rad: 0.275}
  - {at_m: 8.717, length_m: 0.7304519353133803, angle_rad: -0.783773400734322}
zones:
- friction: 0.398
  polygon:
  - [-0.38, 9.412]
  - [-1.099, 9.465]
  - [-1.287, 6.892]
  - [-0.568, 6.839]
- friction: 0.5525
  polygon:
  - [-2.529, 1.262]
  - [-4.357, 1.242]
  - [-4.328, -1.338]
  - [-2.501, -1.318]
