# random course 70 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0070
friction: 0.7793
deviation_m: 1.65
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [5.743, -4.887]
  - [8.636, -3.823]
  - [8.972, 5.761]
  ramps:
  - {at_m: 13.135, length_m: 3.153, angle_rad: 0.315}
  - {at_m: 17.993, length_m: 1.5139961667091677, angle_rad: -0.7013031907938326}
zones:
- friction: 0.2018
  polygon:
  - [10.843, 3.474]
  - [10.884, 4.63]
  - [6.986, 4.766]
  - [6.945, 3.61]
- friction: 0.267
  polygon:
  - [1.451, -0.465]
  - [0.872, -0.522]
  - [0.312, -0.963]
  - [1.625, -1.154]
