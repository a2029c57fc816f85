"""The summary of one planner run on one course: what `terrain-speed run` reports.

Its keys, in order, are the `run --json` contract: the course and its settings, the planner,
every outcome metric by name (`RunResult.metrics`), the path taken, the replans, the mean
speed, where the time went against the top speed (`time_lost.time_lost_s`), how well it
knew the ground's friction (`mu_estimate`), and the planner's events when it records decisions.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from terrain_speed.sim.loop import RunResult
from terrain_speed.studies.faults import Fault
from terrain_speed.studies.mu_estimate import mu_estimate_metrics
from terrain_speed.studies.time_lost import time_lost_s
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course

TOP_SPEED_MPS = VehicleParams().top_speed_mps


def run_summary(
    course: Course,
    planner_name: str,
    speed_mps: float | None,
    faults: Sequence[Fault],
    result: RunResult,
) -> dict[str, Any]:
    """Returns the JSON-ready summary of `result`, a run of `planner_name` on `course`
    (`speed_mps`: the constant planner's speed, else None) with `faults` injected."""
    out: dict[str, Any] = {
        "course": course.name,
        "planner": planner_name,
        "speed_mps": speed_mps,
        "mu": course.spec.friction,
        "delta_m": course.deviation_m,
        "faults": [f.spec for f in faults],
        **result.metrics(),
        "path_taken": result.path_taken,
        "replans": result.replans,
        "mean_speed_mps": round(result.mean_speed_mps, 4),
    }
    decisions = result.info.get("decisions")
    out["time_lost_s"] = time_lost_s(result.traces, result.time_s, TOP_SPEED_MPS, decisions)
    out.update(mu_estimate_metrics(course, result.traces, decisions))
    if decisions is not None:
        out["events"] = decisions["events"]
    return out
