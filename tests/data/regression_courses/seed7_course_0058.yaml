# random course 58 of seed 7, terrain_speed.course_gen (terrain-speed courses random)
name: random_s7_0058
friction: 0.011
deviation_m: 3.53
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-9.873, -6.378]
  - [-11.154, -1.549]
  - [-17.092, -3.588]
  - [-15.667, 7.122]
  ramps: []
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-9.65, -15.486]
  - [-22.557, -1.814]
  - [-15.667, 7.122]
  ramps: []
zones:
- friction: 0.3056
  polygon:
  - [-2.802, -15.141]
  - [-1.868, -12.718]
  - [-3.911, -11.93]
  - [-4.846, -14.353]
- friction: 0.1603
  polygon:
  - [-15.796, -12.479]
  - [-11.132, -9.621]
  - [-13.779, -5.299]
  - [-18.444, -8.157]
- friction: 0.0305
  polygon:
  - [-7.222, -11.153]
  - [-5.952, -9.869]
  - [-6.972, -8.86]
  - [-8.242, -10.143]
- friction: 0.0703
  polygon:
  - [-2.37, -4.207]
  - [-2.65, -3.702]
  - [-4.525, -2.465]
  - [-8.084, -5.108]
  - [-8.096, -5.277]
  - [-7.998, -6.158]
  - [-2.302, -6.407]
