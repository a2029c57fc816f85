# A small grid for tests and smoke runs (same trial set-ups as the seed preset).
flat:  # 3 turns x 2 mu x 4 speeds = 24 trials
  turn_deg: [0, 90, 150]
  mu: [1.0, 0.05]
  speed_mps: [0.4, 1.0, 1.6, 2.0]
  delta_m: 4.0
ramp:  # 2 lengths x 2 angles x 2 mu x 5 speeds = 40 trials
  length_m: [1.0, 3.0]
  angle_rad: [0.6, -0.6]
  mu: [0.09, 1.0]
  speed_mps: {start: 0.2, stop: 2.0, step: 0.45}
  delta_m: 1.0
stopping:
  mu: [1.0, 0.2, 0.04, 0.009]
  speed_mps: 2.0
  max_time_s: 60.0
patch:  # 1 turn x 1 patch mu x 1 floor mu x 2 sizes x 3 speeds = 6 trials
  turn_deg: [90]
  mu: [0.02]
  floor_mu: [1.0]
  patch_m: [1.0, 3.0]
  speed_mps: [0.4, 1.2, 2.0]
  delta_m: 4.0
arc:  # 1 turn x 1 mu x 2 radii x 3 speeds = 6 trials
  turn_deg: [90]
  mu: [0.2]
  radius_m: [0.0, 4.0]
  speed_mps: [0.4, 1.2, 2.0]
  delta_m: 4.0
descent:  # 1 length x 1 angle x 2 mu x 3 speeds = 6 trials
  length_m: [0.6]
  angle_rad: [-0.6]
  mu: [0.09, 1.0]
  speed_mps: [0.5, 1.25, 2.0]
  delta_m: 1.0
crawl:  # 1 turn x 1 mu x 2 speeds = 2 trials
  turn_deg: [90]
  mu: [0.005]
  radius_m: [0.0]
  speed_mps: [0.1, 0.2]
  delta_m: 4.0
