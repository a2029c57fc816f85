"""Running a course trial (flat, patch, arc, ramp) at its constant commanded speed, and what
its row says when it fails.

The turn and ramp trials start the vehicle already rolling at the commanded speed, so a
trial measures what happens when the vehicle *arrives* at the turn or ramp at that speed
(the speed the planner must have reached there).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any, ClassVar, Protocol

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.sim.loop import LoopParams, RunResult, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.trials.kind import Grid, Row, TrialKind
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course

# A course trial's failure causes, in the order sweep summaries list them.
COURSE_FAILURES = ("flipped", "stalled", "deviation", "wall", "timeout", "error")


class CourseTrial(Protocol):
    """A frozen trial dataclass that builds its course and is driven at `speed_mps`."""

    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

    @property
    def speed_mps(self) -> float:
        """Returns the constant commanded speed, m/s."""
        ...

    def course(self) -> Course:
        """Returns the trial's course."""
        ...

    def __hash__(self) -> int:  # frozen: one cached simulation per course
        ...


@functools.lru_cache(maxsize=8)
def _simulation(
    trial: CourseTrial,
    vehicle: VehicleParams | None,
    physics: PhysicsParams | None,
    loop: LoopParams | None,
) -> Simulation:
    """Returns the simulation of a trial's course, built once for all its speeds.

    A sweep runs every speed of one course back to back; building the MuJoCo model is a few
    milliseconds, a tenth of a short ramp trial. `Simulation.run` resets the data fully, so a
    reused simulation gives exactly what a fresh one would (tests/test_trials.py).
    """
    return Simulation(trial.course(), vehicle, physics, loop)


def run_trial(
    trial: CourseTrial,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    loop: LoopParams | None = None,
) -> RunResult:
    """Runs one trial at its constant commanded speed and returns the outcome."""
    sim = _simulation(dataclasses.replace(trial, speed_mps=0.0), vehicle, physics, loop)
    return sim.run(ConstantSpeed(trial.speed_mps), initial_speed_mps=trial.speed_mps)


def course_metrics(trial: CourseTrial, grid: Grid, loop: LoopParams) -> dict[str, Any]:
    """Returns the outcome metrics of one course trial (a sweep's row columns)."""
    return run_trial(trial, loop=loop).metrics()


def failed_metrics() -> dict[str, Any]:
    """Returns the metric columns of a trial that raised (same keys as RunResult.metrics)."""
    return RunResult(
        reached_goal=False,
        max_deviation_m=math.nan,
        deviation_violation=False,
        flipped=False,
        stalled=False,
        wall_contact=False,
        timed_out=False,
        halted=False,
        time_s=0.0,
        sim_steps=0,
        timestep_s=PhysicsParams().timestep_s,
        wall_time_s=0.0,
        deviation_m=math.nan,
        path_taken="",
        replans=0,
        abort_reason="error",
    ).metrics()


def failure_cause(row: Row) -> str | None:
    """Returns the first cause of a finished course trial's failure (None: it succeeded)."""
    if row["success"]:
        return None
    for column, cause in (
        ("flipped", "flipped"),
        ("stalled", "stalled"),
        ("wall_contact", "wall"),
        ("timed_out", "timeout"),
    ):
        if row[column]:
            return cause
    return "deviation"  # deviation beyond delta, or aborted for it


def course_kind(
    name: str,
    setup: type[Any],
    grid: type[Grid],
    input_columns: tuple[str, ...],
    build: Callable[[Row], Any],
    ranges: tuple[tuple[str, float, float], ...],
    **options: Any,
) -> TrialKind:
    """Returns the record of a course-trial kind (run, failure rows and causes shared)."""
    return TrialKind(
        name=name,
        setup=setup,
        grid=grid,
        input_columns=input_columns,
        build=build,
        run=course_metrics,
        failed=failed_metrics,
        failure_causes=COURSE_FAILURES,
        failure_cause=failure_cause,
        ranges=ranges,
        **options,
    )
