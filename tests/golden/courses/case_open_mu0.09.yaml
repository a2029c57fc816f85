# case study cell: open (walls=False, delta 3 m), mu 0.09
name: case_study_open
friction: 0.09
deviation_m: 3.0
walls: false
start_elevation_m: 0.0
paths:
- name: main
  waypoints:
  - - 0.0
    - 0.0
  - - 12.0
    - 0.0
  - - 34.517
    - 13.0
  - - 37.105
    - 22.659
  - - 54.492
    - 18.001
  - - 61.563
    - 25.072
  - - 61.563
    - 13.072
  ramps:
  - at_m: 20.0
    length_m: 3.0
    angle_rad: 0.4
  - at_m: 26.763
    length_m: 3.0
    angle_rad: -0.4
  - at_m: 57.0
    length_m: 1.0
    angle_rad: 0.6
  - at_m: 59.825
    length_m: 1.0
    angle_rad: -0.6
- name: around_b
  waypoints:
  - - 0.0
    - 0.0
  - - 12.0
    - 0.0
  - - 34.517
    - 13.0
  - - 37.105
    - 22.659
  - - 45.59
    - 31.144
  - - 61.563
    - 25.072
  - - 61.563
    - 13.072
  ramps:
  - at_m: 20.0
    length_m: 3.0
    angle_rad: 0.4
  - at_m: 26.763
    length_m: 3.0
    angle_rad: -0.4
- name: around_ab
  waypoints:
  - - 0.0
    - 0.0
  - - 12.0
    - 0.0
  - - 19.0
    - -12.124
  - - 61.563
    - -12.124
  - - 61.563
    - 13.072
  ramps: []
zones: []
