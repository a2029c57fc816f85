"""Closed-loop overhead: raw `mj_step` rate of the trial scene vs a real trial through the loop.

Run: .venv/bin/python benchmarks/bench_loop.py [--repeats 5]

Both rates are physics steps per wall second, measured side by side in one process on the
same model and the same trajectory: "raw" replays the run's own wheel commands open-loop
(benchmarks/replay.py), so the difference is exactly the loop's Python (pursuit, read-outs,
verdicts). The issue's target is loop >= 85% of raw.
"""

from __future__ import annotations

import argparse
import math
import statistics

from replay import replay_steps_per_s

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.sim.loop import LoopParams, Simulation
from terrain_speed.trials import FlatTrial


def rates(trial: FlatTrial) -> tuple[float, float]:
    """Returns (loop, raw replay) physics steps/s for one trial, measured back to back."""
    traced_sim = Simulation(trial.course(), loop=LoopParams(record_traces=True))
    traced = traced_sim.run(ConstantSpeed(trial.speed_mps), trial.speed_mps)
    sim = Simulation(trial.course(), loop=LoopParams(record_traces=False))
    result = sim.run(ConstantSpeed(trial.speed_mps), initial_speed_mps=trial.speed_mps)
    assert result.sim_steps == traced.sim_steps  # deterministic: the same trajectory
    loop = result.sim_steps / result.wall_time_s
    return loop, replay_steps_per_s(sim, traced, trial.speed_mps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    cases = [
        FlatTrial(math.radians(turn), mu, speed)
        for turn, mu, speed in ((90, 0.5, 1.0), (135, 0.09, 0.6), (45, 1.0, 2.0))
    ]
    ratios = []
    for trial in cases:
        loops, raws = zip(*(rates(trial) for _ in range(args.repeats)), strict=True)
        loop, raw = statistics.median(loops), statistics.median(raws)
        ratios.append(loop / raw)
        print(
            f"flat trial {math.degrees(trial.turn_rad):.0f} deg, mu={trial.mu:g}, "
            f"{trial.speed_mps:g} m/s: raw replay {raw:,.0f} steps/s, loop {loop:,.0f} steps/s, "
            f"ratio {loop / raw:.3f} (median of {args.repeats})"
        )
    print(f"median ratio loop/raw {statistics.median(ratios):.3f}; target >= 0.85")


if __name__ == "__main__":
    main()
