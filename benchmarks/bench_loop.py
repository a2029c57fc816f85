"""Closed-loop overhead: raw `mj_step` rate of the trial scene vs a real trial through the loop.

Run: .venv/bin/python benchmarks/bench_loop.py [--repeats 5]

Both rates are physics steps per wall second, measured side by side in one process on the
same model; the loop's rate counts only the physics steps it advanced. The issue's target is
loop >= 85% of raw.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import mujoco

from terrain_speed.baselines import ConstantSpeed
from terrain_speed.sim import LoopParams, Simulation
from terrain_speed.trials import FlatTrial


def raw_rate(sim: Simulation, steps: int, speed_mps: float) -> float:
    """Returns mj_step steps/s with the vehicle driving straight (wheel targets held)."""
    sim.reset(speed_mps)
    w = speed_mps / sim.vehicle.wheel_radius_m
    sim.data.ctrl[:] = w
    t0 = time.perf_counter()
    mujoco.mj_step(sim.model, sim.data, steps)
    return steps / (time.perf_counter() - t0)


def loop_rate(sim: Simulation, speed_mps: float) -> tuple[float, int]:
    """Returns (physics steps/s, steps) of a full trial through the closed loop."""
    result = sim.run(ConstantSpeed(speed_mps), initial_speed_mps=speed_mps)
    return result.sim_steps / result.wall_time_s, result.sim_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--speed", type=float, default=1.0)
    args = parser.parse_args()
    trial = FlatTrial(math.radians(90), 0.5, args.speed)
    results = {}
    for traces in (False, True):
        sim = Simulation(trial.course(), loop=LoopParams(record_traces=traces))
        raws, loops = [], []
        for _ in range(args.repeats):
            loop, steps = loop_rate(sim, args.speed)
            raws.append(raw_rate(sim, steps, args.speed))
            loops.append(loop)
        raw, lp = statistics.median(raws), statistics.median(loops)
        results[traces] = (raw, lp)
        print(
            f"traces={'on ' if traces else 'off'}: raw mj_step {raw:,.0f} steps/s, "
            f"loop {lp:,.0f} steps/s, ratio {lp / raw:.3f} (median of {args.repeats}; "
            f"{steps} steps per trial, {sim.nstep} steps per control tick)"
        )


if __name__ == "__main__":
    main()
