# random course 65 of seed 12, terrain_speed.course_gen (terrain-speed courses random)
name: random_s12_0065
friction: 0.3588
deviation_m: 1.71
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-8.506, 7.551]
  - [-17.04, 12.09]
  - [-26.239, 10.336]
  - [-34.477, 19.084]
  - [-32.206, 13.965]
  ramps:
  - {at_m: 15.011, length_m: 0.646, angle_rad: 0.679}
  - {at_m: 33.724, length_m: 0.9581303909255644, angle_rad: -0.4372242684604368}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-10.64, 13.877]
  - [-17.3, 18.797]
  - [-22.577, 19.894]
  - [-32.206, 13.965]
  ramps:
  - {at_m: 20.693, length_m: 2.5, angle_rad: 0.629}
  - {at_m: 33.822, length_m: 2.8810243923708754, angle_rad: -0.5357977093791018}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-11.054, -9.889]
  - [-15.479, -0.974]
  - [-39.264, 5.64]
  - [-32.206, 13.965]
  ramps:
  - {at_m: 18.63, length_m: 2.303, angle_rad: 0.154}
  - {at_m: 28.092, length_m: 0.5541110301854902, angle_rad: -0.6912865598960851}
  - {at_m: 32.818, length_m: 1.224, angle_rad: 0.697}
  - {at_m: 53.256, length_m: 1.5756621303610472, angle_rad: -0.5220453769698239}
zones:
- friction: 0.2572
  polygon:
  - [-10.942, -5.593]
  - [-11.954, -3.555]
  - [-15.555, -5.342]
  - [-14.543, -7.381]
- friction: 0.6524
  polygon:
  - [-35.284, 7.226]
  - [-34.401, 8.268]
  - [-37.467, 10.868]
  - [-38.35, 9.826]
