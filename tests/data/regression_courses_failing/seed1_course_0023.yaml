# random course 23 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0023
friction: 0.2837
deviation_m: 3.06
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [2.872, -7.83]
  - [6.092, -17.177]
  ramps:
  - {at_m: 2.271, length_m: 1.096, angle_rad: 0.496}
  - {at_m: 12.856, length_m: 0.9827794837895535, angle_rad: -0.5594716367908052}
zones:
- friction: 0.4633
  polygon:
  - [-2.372, -3.289]
  - [-2.041, -4.194]
  - [4.268, -1.88]
  - [3.937, -0.975]
- friction: 0.0122
  polygon:
  - [-2.699, -0.892]
  - [-1.067, 3.92]
  - [-2.857, 4.528]
  - [-4.49, -0.285]
