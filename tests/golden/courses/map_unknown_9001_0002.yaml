# random course 2 of seed 9001, terrain_speed.studies.course_gen (terrain-speed courses random)
name: random_s9001_0002
friction: 0.1056
deviation_m: 2.31
walls: false
start_elevation_m: 1.42
paths:
- name: main
  waypoints:
  - [0.0, 0.0]
  - [12.229, -6.718]
  - [8.938, -17.277]
  ramps:
  - {at_m: 2.814, length_m: 2.214, angle_rad: 0.179}
  - {at_m: 17.425, length_m: 2.001824157934801, angle_rad: -0.19821227029395916}
- name: detour_1
  waypoints:
  - [0.0, 0.0]
  - [-8.289, -15.894]
  - [8.938, -17.277]
  ramps:
  - {at_m: 22.239, length_m: 0.586, angle_rad: 0.789}
  - {at_m: 23.935, length_m: 0.8824581223568405, angle_rad: -0.49070229355734885}
- name: detour_2
  waypoints:
  - [0.0, 0.0]
  - [-7.541, -11.496]
  - [-1.499, -10.608]
  - [8.938, -17.277]
  ramps: []
zones:
- friction: 0.0914
  polygon:
  - [-4.198, -18.841]
  - [-3.787, -18.874]
  - [-3.369, -13.671]
  - [-3.781, -13.638]
map:
  friction: unknown
  zones:
  - friction: unknown
    polygon:
    - [-4.198, -18.841]
    - [-3.787, -18.874]
    - [-3.369, -13.671]
    - [-3.781, -13.638]
