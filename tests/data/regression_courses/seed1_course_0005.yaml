# random course 5 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0005
friction: 0.6844
deviation_m: 1.89
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [-7.623, -2.622]
  - [-7.451, 7.001]
  - [-1.307, 14.413]
  ramps:
  - {at_m: 21.033, length_m: 0.908, angle_rad: 0.24}
  - {at_m: 25.273, length_m: 0.3007463054462802, angle_rad: -0.8004381741018091}
zones:
- friction: 0.0099
  polygon:
  - [-4.832, 5.872]
  - [-7.023, 6.708]
  - [-6.574, 3.847]
- friction: 0.0927
  polygon:
  - [-5.179, 1.72]
  - [-7.494, 1.36]
  - [-7.392, -0.029]
  - [-5.327, 0.245]
- friction: 0.1746
  polygon:
  - [-8.822, 2.657]
  - [-4.73, 7.789]
  - [-9.185, 11.34]
  - [-13.277, 6.208]
- friction: 0.1625
  polygon:
  - [-2.253, 6.387]
  - [3.945, 15.811]
  - [-2.704, 20.184]
  - [-8.902, 10.761]
