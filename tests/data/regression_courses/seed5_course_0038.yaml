# random course 38 of seed 5, terrain_speed.course_gen (terrain-speed courses random)
name: random_s5_0038
friction: 0.0313
deviation_m: 1.97
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [5.909, 9.726]
  - [10.06, 7.548]
  - [8.501, -5.939]
  ramps:
  - {at_m: 19.171, length_m: 1.382, angle_rad: 0.647}
  - {at_m: 23.392, length_m: 1.1899395835896849, angle_rad: -0.7755217495535507}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-0.243, -10.535]
  - [-1.547, -16.9]
  - [8.501, -5.939]
  ramps: []
zones:
- friction: 0.0565
  polygon:
  - [6.964, 0.533]
  - [6.866, -0.311]
  - [11.376, -0.832]
  - [11.474, 0.012]
- friction: 0.3402
  polygon:
  - [-3.697, -2.556]
  - [0.382, -2.72]
  - [2.488, 0.434]
- friction: 0.1438
  polygon:
  - [9.417, -10.722]
  - [3.915, -9.014]
  - [3.176, -11.393]
  - [8.678, -13.101]
- friction: 0.7616
  polygon:
  - [3.137, -16.0]
  - [3.211, -8.413]
  - [-2.662, -8.355]
  - [-2.736, -15.943]
- friction: 0.8771
  polygon:
  - [0.651, -5.509]
  - [-1.022, -5.179]
  - [-1.335, -6.766]
  - [0.339, -7.096]
