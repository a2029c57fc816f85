# random course 7 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0007
friction: 0.4359
deviation_m: 1.46
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-4.093, 4.265]
  - [-6.199, 9.34]
  - [-17.584, 2.621]
  ramps:
  - {at_m: 3.109, length_m: 0.821, angle_rad: 0.528}
  - {at_m: 8.171, length_m: 0.88752107621859, angle_rad: -0.48481606076059736}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-2.804, -12.396]
  - [-10.969, -6.215]
  - [-17.584, 2.621]
  ramps:
  - {at_m: 2.591, length_m: 4.425, angle_rad: 0.443}
  - {at_m: 16.068, length_m: 4.165845194973619, angle_rad: -0.47272932843458454}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-17.261, -4.987]
  - [-17.584, 2.621]
  ramps: []
zones:
- friction: 0.469
  polygon:
  - [-4.42, -8.965]
  - [-7.377, -6.727]
  - [-9.501, -9.533]
  - [-6.544, -11.772]
- friction: 0.0165
  polygon:
  - [-17.192, 5.904]
  - [-17.389, 5.792]
  - [-18.125, 5.086]
  - [-16.942, 1.274]
  - [-15.458, 1.173]
  - [-14.264, 1.826]
  - [-13.653, 2.768]
- friction: 0.0557
  polygon:
  - [-9.455, -10.223]
  - [-9.605, 1.353]
  - [-16.329, 1.266]
  - [-16.179, -10.31]
- friction: 0.2086
  polygon:
  - [-7.46, -2.413]
  - [-16.824, -1.162]
  - [-17.487, -6.131]
  - [-8.124, -7.381]
- friction: 0.2512
  polygon:
  - [-10.677, -3.518]
  - [-9.502, -2.035]
  - [-10.243, -1.448]
  - [-11.418, -2.932]
