# random course 34 of seed 11, terrain_speed.course_gen (terrain-speed courses random)
name: random_s11_0034
friction: 0.4411
deviation_m: 0.9
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-3.108, 2.432]
  - [-2.701, -1.282]
  - [0.792, -6.722]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [7.81, -4.703]
  - [9.369, -5.957]
  - [0.792, -6.722]
  ramps:
  - {at_m: 2.778, length_m: 2.139, angle_rad: 0.23}
  - {at_m: 14.441, length_m: 1.684364949701656, angle_rad: -0.2937170001374503}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-7.37, -0.243]
  - [0.792, -6.722]
  ramps: []
zones:
- friction: 0.0238
  polygon:
  - [0.097, 0.839]
  - [-7.135, -5.115]
  - [-5.738, -6.836]
  - [0.93, -6.079]
  - [1.326, -5.52]
- friction: 0.5319
  polygon:
  - [-3.749, -4.395]
  - [0.276, 1.619]
  - [-1.69, 2.935]
  - [-5.715, -3.08]
- friction: 0.8243
  polygon:
  - [-2.081, -6.076]
  - [1.567, -1.032]
  - [-3.218, 2.428]
  - [-6.865, -2.616]
