# straight descent after a 10 m run-up (the ramp trials' geometry, longer); regression course
name: desc_L0.5_a-0.7_mu1.0
friction: 1.0
deviation_m: 1.0
walls: false
start_elevation_m: 0.3321
paths:
- name: main
  waypoints: [[0, 0], [25, 0]]
  ramps:
  - {at_m: 10.0, length_m: 0.5, angle_rad: -0.7}
