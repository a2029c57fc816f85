"""The raw `mj_step` rate of a run's own trajectory: the fair baseline for loop overhead.

A closed-loop run is replayed open-loop: the same model, reset to the same start, stepped
`nstep` physics steps per tick with the wheel targets the controller commanded at that tick
(taken from the run's traces). Physics is deterministic, so the replay follows the run's
trajectory (same contacts, same solver work) while doing nothing in Python but set four
numbers per tick: the rest of the loop's time is the loop's overhead.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from terrain_speed.sim.loop import RunResult, Simulation
from terrain_speed.vehicle.jackal import wheel_speeds_radps


def wheel_targets(sim: Simulation, traced: RunResult) -> list[tuple[float, float, float, float]]:
    """Returns the per-tick wheel targets (FL, FR, RL, RR) of a run with traces."""
    out = []
    for v, w in zip(
        traced.traces["cmd_speed_mps"], traced.traces["cmd_yaw_rate_radps"], strict=True
    ):
        wl, wr = wheel_speeds_radps(float(v), float(w), sim.vehicle)
        out.append((wl, wr, wl, wr))
    return out


def replay_steps_per_s(sim: Simulation, traced: RunResult, initial_speed_mps: float) -> float:
    """Returns physics steps per second of an open-loop replay of `traced` on `sim`."""
    targets = wheel_targets(sim, traced)
    m, d, nstep, ctrl = sim.model, sim.data, sim.nstep, sim.data.ctrl
    sim.reset(initial_speed_mps)
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for target in targets:
        ctrl[:] = target
        step(m, d, nstep)
    elapsed = time.perf_counter() - t0
    return len(targets) * nstep / elapsed if elapsed > 0 else float(np.inf)
