# A 1 m climb at +0.6 rad 3 m after a 60 deg turn on mu = 1 (found by a throw-away random-course
# script while the braking envelope was chosen): the planner enters it ~11 deg off-heading at
# 1.5 m/s and flips near the crest; the ramp trials only approach straight on.
deviation_m: 2.0
friction: 1.0
name: offheading_climb_after_turn
paths:
- name: main
  ramps:
  - angle_rad: 0.6
    at_m: 14.321
    length_m: 1.0
  - angle_rad: -0.6
    at_m: 17.147
    length_m: 1.0
  waypoints:
  - - 0.0
    - 0.0
  - - 11.321
    - 0.0
  - - 17.297
    - 10.406
  - - 25.714
    - 16.734
  - - 29.215
    - 28.531
walls: false
