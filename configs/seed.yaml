# The project's data collection, the shipped models' training data. Flat: the paper's grid
# (`paper` preset) with two more mu; stopping: the paper's; ramps: widened to what course files
# hold (random courses draw ramps of 0.5-4.5 m at 0.1-0.9 rad, on mu down to 0.05 when a ramp
# has its own surface). Past the trained box the planner refuses or clamps (docs/models.md),
# and the paper's 0.4-0.6 rad, 0.5-3 m, mu >= 0.09 box halted the vehicle before many ramps
# that a constant speed crosses (docs/reliability.md).
# Ranges are inclusive: {start, stop, step} expands to start + k * step, rounded to 10 decimals.
flat:  # 12 turns x 7 mu x 10 speeds = 840 trials, all run at delta = 4 m (judged later at smaller deltas)
  # The paper's five mu and 0.2 and 0.02 between its widest gaps (x5.6 each): random courses
  # draw mu log-uniform, and between 0.009 and 0.05 the network's speed for a 93-degree corner
  # on mu 0.022 (0.53 m/s) sent the vehicle straight on (docs/reliability.md).
  turn_deg: {start: 0, stop: 165, step: 15}
  mu: [1.0, 0.5, 0.2, 0.09, 0.05, 0.02, 0.009]
  speed_mps: {start: 0.2, stop: 2.0, step: 0.2}
  delta_m: 4.0
ramp:  # 8 lengths x 18 signed angles x 5 mu x 20 speeds = 14400 trials; + climbs, - descends
  # 0.2 and 0.3 m: random courses end a plateau with descents as short as 0.15 m, and a
  # ramp shorter than trained is judged at the trained edge, where 0.5 m at -0.7 rad flips
  # at middle speeds while every 0.2 m descent of the grid is crossed at all 20 speeds.
  length_m: [0.2, 0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 4.5]
  angle_rad: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, -0.1, -0.2, -0.3, -0.4, -0.5, -0.6, -0.7, -0.8, -0.9]
  mu: [0.05, 0.09, 0.2, 0.5, 1.0]
  speed_mps: {start: 0.1, stop: 2.0, step: 0.1}
  delta_m: 1.0
stopping:  # brake from top speed on each mu of the flat grid and a few more (Table I bins)
  mu: [1.0, 0.5, 0.2, 0.09, 0.05, 0.04, 0.02, 0.009, 0.005, 0.002]
  speed_mps: 2.0
  # At mu = 0.002 sliding friction alone needs v^2 / (2 mu g) ~ 100 m and ~100 s to stop.
  max_time_s: 200.0
patch:  # 5 turns x 3 patch mu x 3 floor mu x 4 sizes x 10 speeds = 1800 trials, delta = 4 m
  # Not trained on: a turn whose corner lies on a small low-mu patch, for study (few lost
  # corners of random courses lie on one, docs/reliability.md). patch_m: the square's half-size.
  turn_deg: [30, 60, 90, 120, 150]
  mu: [0.009, 0.02, 0.05]
  floor_mu: [0.2, 0.5, 1.0]
  patch_m: [0.5, 1.0, 2.0, 3.0]
  speed_mps: {start: 0.2, stop: 2.0, step: 0.2}
  delta_m: 4.0
arc:  # 8 turns x 9 mu x 6 radii x 10 speeds = 4320 trials, delta = 4 m (judged later at smaller deltas)
  # The turn as an arc of radius_m (0: the flat trial's sharp corner), as paths from a path
  # planner round their corners: the arc-speed table (`labels`, `train`) the planner takes
  # bends from. The flat grid's mu and two below it, where the flat network extrapolates
  # (the radius-0 rows vouch for turns there), and turns up to the sharpest random corners;
  # radii from the smooth courses' 0.5 m to 8 m.
  turn_deg: [15, 30, 45, 60, 90, 120, 150, 170]
  mu: [1.0, 0.5, 0.2, 0.09, 0.05, 0.02, 0.009, 0.005, 0.002]
  radius_m: [0.0, 0.5, 1.0, 2.0, 4.0, 8.0]
  speed_mps: {start: 0.2, stop: 2.0, step: 0.2}
  delta_m: 4.0
descent:  # 4 lengths x 9 descent angles x 5 mu x 20 speeds = 3600 trials: the descent fast bands
  # Short steep descents flip at middle speeds and are crossed fast; a descent's fast band
  # must hold on its next longer grid neighbour, and the ramp grid steps from 0.5 to 1 m,
  # where at -0.8 rad only 2.0 m/s crosses: these lengths say where the fast runs end.
  length_m: [0.4, 0.6, 0.7, 0.8]
  angle_rad: [-0.1, -0.2, -0.3, -0.4, -0.5, -0.6, -0.7, -0.8, -0.9]
  mu: [0.05, 0.09, 0.2, 0.5, 1.0]
  speed_mps: {start: 0.1, stop: 2.0, step: 0.1}
  delta_m: 1.0
crawl:  # 8 turns x 3 mu x 3 speeds = 72 trials, delta = 4 m: the crawl table
  # Sharp corners on the flat grid's lowest mu and the ice below it, at speeds up to the flat
  # grid's slowest: there the flat network's speed (scaled by sqrt(mu / 0.009)) falls under
  # 0.2 m/s, where no flat or arc trial drove. Not in the arc grid: a corner taken slower is
  # cut deeper, and the arc labels' "every slower speed" would then fail at narrow delta.
  turn_deg: [15, 30, 45, 60, 90, 120, 150, 170]
  mu: [0.009, 0.005, 0.002]
  radius_m: [0.0]
  speed_mps: [0.1, 0.15, 0.2]
  delta_m: 4.0
