# The paper's data-collection grids exactly (Glaubit et al., sections V-B-1 and V-C-1, Table I):
# the sweep benchmark's workload (benchmarks/bench_sweep.py). The shipped models use `seed`.
# Ranges are inclusive: {start, stop, step} expands to start + k * step, rounded to 10 decimals.
flat:  # 12 turns x 5 mu x 10 speeds = 600 trials, all run at delta = 4 m (judged later at smaller deltas)
  turn_deg: {start: 0, stop: 165, step: 15}
  mu: [1.0, 0.5, 0.09, 0.05, 0.009]
  speed_mps: {start: 0.2, stop: 2.0, step: 0.2}
  delta_m: 4.0
ramp:  # 6 lengths x 8 signed angles x 3 mu x 20 speeds = 2880 trials; + climbs, - descends
  length_m: {start: 0.5, stop: 3.0, step: 0.5}
  angle_rad: [0.4, 0.5, 0.55, 0.6, -0.4, -0.5, -0.55, -0.6]
  mu: [0.09, 0.5, 1.0]
  speed_mps: {start: 0.1, stop: 2.0, step: 0.1}
  delta_m: 1.0
stopping:  # brake from top speed on each mu of the flat grid and a few more (Table I bins)
  mu: [1.0, 0.5, 0.2, 0.09, 0.05, 0.04, 0.02, 0.009, 0.005, 0.002]
  speed_mps: 2.0
  # At mu = 0.002 sliding friction alone needs v^2 / (2 mu g) ~ 100 m and ~100 s to stop.
  max_time_s: 200.0
