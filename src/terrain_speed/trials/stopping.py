"""The stopping trial behind Table I: rolling straight at a speed, the vehicle brakes to a
stop; the distance and time it took are measured."""

from __future__ import annotations

import dataclasses
import inspect
import math
import time
from typing import Any

import mujoco

from terrain_speed.sim.loop import LoopParams, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.trials.grid import MU_RANGE, SPEED_RANGE_MPS
from terrain_speed.trials.kind import Grid, Row, TrialKind
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course, build_course
from terrain_speed.world.course_schema import parse_course

INPUT_COLUMNS = ("mu", "speed_mps")


@dataclasses.dataclass(frozen=True)
class StoppingTrial:
    """Rolling straight at `speed_mps` on friction `mu`, the vehicle is commanded to stop."""

    mu: float
    speed_mps: float = 2.0
    stopped_below_mps: float = 0.02  # "stopped": forward speed below this
    track_m: float = 60.0  # straight path long enough for mu = 0.001 at top speed

    def course(self) -> Course:
        """Returns a long straight course on open ground."""
        return build_course(
            parse_course(
                {
                    "name": f"stopping_mu{self.mu:g}",
                    "friction": self.mu,
                    "deviation_m": 5.0,
                    "walls": False,
                    "paths": [{"name": "trial", "waypoints": [[0.0, 0.0], [self.track_m, 0.0]]}],
                }
            )
        )


@dataclasses.dataclass(frozen=True)
class StoppingResult:
    """How far and how long the vehicle took to stop."""

    mu: float
    speed_mps: float
    stopping_distance_m: float
    stopping_time_s: float
    stopped: bool  # False: still rolling when the track or the time ran out
    sim_steps: int
    wall_time_s: float


def run_stopping_trial(
    trial: StoppingTrial,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    max_time_s: float = 60.0,
) -> StoppingResult:
    """Brakes from `trial.speed_mps` (wheel speeds commanded to zero) and measures the stop."""
    sim = Simulation(trial.course(), vehicle, physics, LoopParams(record_traces=False))
    sim.reset(trial.speed_mps)
    m, d = sim.model, sim.data
    x0, _, _, _ = sim.pose()
    t0 = time.perf_counter()
    steps = 0
    stopped = False
    d.ctrl[:] = 0.0
    while d.time < max_time_s:
        mujoco.mj_step(m, d, sim.nstep)
        steps += sim.nstep
        if abs(sim.speed_mps()) < trial.stopped_below_mps:
            stopped = True
            break
    x1, _, _, _ = sim.pose()
    return StoppingResult(
        mu=trial.mu,
        speed_mps=trial.speed_mps,
        stopping_distance_m=float(x1 - x0),
        stopping_time_s=float(d.time),
        stopped=stopped,
        sim_steps=steps,
        wall_time_s=time.perf_counter() - t0,
    )


@dataclasses.dataclass(frozen=True)
class StoppingGrid:
    """Stopping trials (Table I): brake from `speed_mps` on each mu."""

    mu: tuple[float, ...]
    speed_mps: float = 2.0
    max_time_s: float = 60.0  # a run still rolling after this is recorded as not stopped

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (mu)."""
        return [{"mu": m, "speed_mps": self.speed_mps} for m in self.mu]


def stopping_trial(row: Row) -> StoppingTrial:
    """Returns the stopping trial of a grid row."""
    return StoppingTrial(row["mu"], row["speed_mps"])


def stopping_metrics(trial: StoppingTrial, grid: Grid, loop: LoopParams) -> dict[str, Any]:
    """Returns the stop's metric columns (the trial records no traces, whatever `loop` says)."""
    assert isinstance(grid, StoppingGrid)
    s = run_stopping_trial(trial, max_time_s=grid.max_time_s)
    return {
        "stopping_distance_m": s.stopping_distance_m,
        "stopping_time_s": s.stopping_time_s,
        "stopped": s.stopped,
        "sim_steps": s.sim_steps,
        "wall_time_s": s.wall_time_s,
    }


def failed_stop() -> dict[str, Any]:
    """Returns the metric columns of a stopping trial that raised (timing added by the row)."""
    return {
        "stopping_distance_m": math.nan,
        "stopping_time_s": math.nan,
        "stopped": False,
        "sim_steps": 0,
    }


def not_stopped(row: Row) -> str | None:
    """Returns "not_stopped" for a stop that ran out of time or track (None: it stopped)."""
    return None if row["stopped"] else "not_stopped"


def runner_defaults() -> dict[str, Any]:
    """Returns `run_stopping_trial`'s default settings, recorded in provenance."""
    sig = inspect.signature(run_stopping_trial)
    return {
        "run_stopping_trial": {
            k: p.default for k, p in sig.parameters.items() if p.default is not p.empty
        }
    }


STOPPING = TrialKind(
    name="stopping",
    setup=StoppingTrial,
    grid=StoppingGrid,
    input_columns=INPUT_COLUMNS,
    build=stopping_trial,
    run=stopping_metrics,
    failed=failed_stop,
    failure_causes=("not_stopped", "error"),
    failure_cause=not_stopped,
    ranges=(("mu", *MU_RANGE), ("speed_mps", *SPEED_RANGE_MPS)),
    runner_defaults=runner_defaults,
    seeded=False,
    outcome_column="stopped",
    sim_time_column="stopping_time_s",
    for_models=True,
)
