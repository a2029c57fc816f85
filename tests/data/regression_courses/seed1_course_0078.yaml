# random course 78 of seed 1, terrain_speed.course_gen (terrain-speed courses random)
name: random_s1_0078
friction: 0.0535
deviation_m: 0.76
walls: true
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [11.153, 3.908]
  - [18.047, 0.246]
  - [7.959, -4.632]
  ramps:
  - {at_m: 3.332, length_m: 1.332, angle_rad: 0.153}
  - {at_m: 8.491, length_m: 0.4691912048244024, angle_rad: -0.44744481825894555}
  - {at_m: 14.431, length_m: 2.322, angle_rad: 0.73}
  - {at_m: 21.417, length_m: 2.2950058995895, angle_rad: -0.7405763631673081}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [5.822, 11.384]
  - [11.343, 3.479]
  - [7.959, -4.632]
  ramps:
  - {at_m: 2.788, length_m: 2.911, angle_rad: 0.306}
  - {at_m: 7.702, length_m: 3.8753845307416612, angle_rad: -0.22825894225872406}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [0.974, -9.715]
  - [7.959, -4.632]
  ramps:
  - {at_m: 2.353, length_m: 3.246, angle_rad: 0.295}
  - {at_m: 6.998, length_m: 1.3885929034049203, angle_rad: -0.7472700602934018}
zones:
- friction: 0.1839
  polygon:
  - [8.364, 1.807]
  - [8.763, 1.947]
  - [8.062, 3.948]
  - [7.663, 3.808]
- friction: 0.5927
  polygon:
  - [2.213, 2.0]
  - [3.477, 4.471]
  - [1.59, 5.436]
  - [0.326, 2.965]
- friction: 0.0735
  polygon:
  - [-0.82, -2.447]
  - [-0.51, -5.537]
  - [1.599, -5.326]
  - [1.289, -2.236]
- friction: 0.4655
  polygon:
  - [6.745, -5.737]
  - [11.404, -4.806]
  - [10.537, -0.463]
  - [5.878, -1.393]
- friction: 0.0644
  polygon:
  - [12.395, 2.666]
  - [12.25, 2.989]
  - [11.262, 2.97]
  - [11.2, 2.655]
  - [11.309, 2.092]
  - [12.573, 2.292]
