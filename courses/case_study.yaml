# The case study of section VI (Fig. 9), re-created from the paper's description:
#  - the main path turns 30, 45, -90, 60 and -135 degrees (left +, right -), and no straight
#    of any path is shorter than 7.5 m;
#  - it climbs and descends a 3 m ramp at 0.4 rad (ramps A) and a 1 m ramp at 0.6 rad
#    (ramps B), each pair joined by a raised plateau;
#  - two alternatives for replanning, ranked by length (the paper's cost): `around_b` shares
#    the main path up to just before ramps B and avoids them; `around_ab` leaves at the
#    first turn and avoids both pairs. Each leaves the main path within the 10 m sensing
#    range before the ramps it avoids, so a switch happens where both paths coincide.
# The file is the walls variant (walls at delta = 1 m); the open-ground variant (no walls,
# delta = 3 m) is the same file with `walls` and `deviation_m` overridden
# (terrain_speed.casestudy.VARIANTS). The friction is overridden per cell (--mu).
name: case_study
friction: 1.0
deviation_m: 1.0
walls: true
paths:
  - name: main            # 88.0 m
    waypoints: [[0, 0], [12.0, 0.0], [34.517, 13.0], [37.105, 22.659], [54.492, 18.001],
                [61.563, 25.072], [61.563, 13.072]]
    ramps:
      - {at_m: 20.0, length_m: 3.0, angle_rad: 0.4}    # A up: 8 m after the 30 deg turn
      - {at_m: 26.763, length_m: 3.0, angle_rad: -0.4} # A down, after a 4 m plateau
      - {at_m: 57.0, length_m: 1.0, angle_rad: 0.6}    # B up: 9 m after the -90 deg turn
      - {at_m: 59.825, length_m: 1.0, angle_rad: -0.6} # B down, after a 2 m plateau
  - name: around_b        # 89.1 m: main as far as the -90 deg turn, then around ramps B
    waypoints: [[0, 0], [12.0, 0.0], [34.517, 13.0], [37.105, 22.659], [45.59, 31.144],
                [61.563, 25.072], [61.563, 13.072]]
    ramps:
      - {at_m: 20.0, length_m: 3.0, angle_rad: 0.4}
      - {at_m: 26.763, length_m: 3.0, angle_rad: -0.4}
  - name: around_ab       # 93.8 m: leaves at the first turn, no ramps
    waypoints: [[0, 0], [12.0, 0.0], [19.0, -12.124], [61.563, -12.124], [61.563, 13.072]]
