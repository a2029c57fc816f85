"""Runs one golden case as `terrain-speed run --json` would, and digests what it did."""

from __future__ import annotations

import hashlib
import math
from typing import Any

import numpy as np

from golden.cases import Case
from terrain_speed.control.baselines import ConstantSpeed, CurvatureRegulated
from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.faults import apply_faults, parse_faults
from terrain_speed.world.course import load_course

CHUNK_TICKS = 500  # a trace column is digested in chunks this long, to locate a change
_MODELS: list[LearnedSpeedModels] = []


def _models() -> LearnedSpeedModels:
    if not _MODELS:
        _MODELS.append(LearnedSpeedModels.load())
    return _MODELS[0]


def run(case: Case) -> tuple[dict[str, Any], dict[str, Any]]:
    """Returns (the run's --json summary without wall time, its traces by column)."""
    course = load_course(case.path)
    sim = Simulation(course)
    planner: Any = None
    if case.planner == "adaptive":
        planner = controller = AdaptivePlanner(_models(), params_with(list(case.params)))
    elif case.planner == "constant":
        assert case.speed_mps is not None
        controller = ConstantSpeed(case.speed_mps)
    else:
        controller = CurvatureRegulated()
    faults = parse_faults(list(case.faults))
    if faults:
        controller = apply_faults(sim, controller, faults, case.seed)
    result = sim.run(controller)
    summary: dict[str, Any] = {
        "course": course.name,
        "planner": case.planner,
        "speed_mps": case.speed_mps,
        "mu": course.spec.friction,
        "delta_m": course.deviation_m,
        "faults": [f.spec for f in faults],
        **result.metrics(),
        "path_taken": result.path_taken,
        "replans": result.replans,
        "mean_speed_mps": round(result.mean_speed_mps, 4),
    }
    summary.pop("wall_time_s")
    traces: dict[str, Any] = {f"sim.{k}": v for k, v in result.traces.items()}
    if planner is None:
        return summary, traces
    decisions = planner.decision_trace()
    summary["events"] = decisions["events"]
    for k, v in decisions.items():
        if k not in ("events", "ramp_judgements"):
            traces[f"decision.{k}"] = v
    summary["ramp_judgements"] = _plain(decisions["ramp_judgements"])
    return summary, traces


def _plain(obj: Any) -> Any:
    """Returns obj with floats as repr strings (exact, and NaN/inf survive JSON)."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)
    return obj


def column_bytes(values: Any) -> bytes:
    """Returns a column's canonical bytes: float64 or int64 little-endian, or joined text."""
    if isinstance(values, list):
        return "\x1f".join(str(v) for v in values).encode()
    arr = np.asarray(values)
    if arr.dtype == bool:
        return arr.astype(np.uint8).tobytes()
    if np.issubdtype(arr.dtype, np.integer):
        return arr.astype("<i8").tobytes()
    return arr.astype("<f8").tobytes()


def digest(traces: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Returns, per column, its length and the sha256 of each chunk of CHUNK_TICKS ticks."""
    out: dict[str, dict[str, Any]] = {}
    for name, values in sorted(traces.items()):
        n = len(values)
        chunks = [
            hashlib.sha256(column_bytes(values[a : a + CHUNK_TICKS])).hexdigest()[:16]
            for a in range(0, n, CHUNK_TICKS)
        ]
        out[name] = {"ticks": n, "chunks": chunks}
    return out
