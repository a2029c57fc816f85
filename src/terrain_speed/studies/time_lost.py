"""Where a run's time goes: the seconds each active bound cost against the top speed.

Tick k lasts dt and the vehicle drives d_k metres in it (from its recorded poses); at the top
speed those metres take d_k / v_top, so the tick loses dt - d_k / v_top, and that loss goes
to the bound that set the tick's command (the decision trace's `bound`; "constant" for a
controller without one). The losses sum to the run's time minus its top-speed time, the
distance driven over the top speed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

CONSTANT = "constant"  # the bound of a controller without a decision trace


def distances_m(traces: Mapping[str, np.ndarray]) -> np.ndarray:
    """Returns the distance driven in each recorded tick (the pose step to the next tick; the
    last tick at its measured speed)."""
    x, y = np.asarray(traces["x_m"], dtype=float), np.asarray(traces["y_m"], dtype=float)
    if len(x) == 0:
        return np.zeros(0)
    step = np.hypot(np.diff(x), np.diff(y))
    t = np.asarray(traces["time_s"], dtype=float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    last = abs(float(traces["speed_mps"][-1])) * dt
    return np.append(step, last)


def time_lost_s(
    traces: Mapping[str, np.ndarray],
    run_time_s: float,
    top_speed_mps: float,
    decisions: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Returns {"by_bound": {bound: s}, "total_s", "distance_m", "top_speed_time_s"}:
    the seconds each bound cost against `top_speed_mps` (summing to the total)."""
    n = len(traces.get("time_s", ()))
    if n == 0:
        return {"by_bound": {}, "total_s": 0.0, "distance_m": 0.0, "top_speed_time_s": 0.0}
    d = distances_m(traces)
    ticks = np.diff(np.append(np.asarray(traces["time_s"], dtype=float), run_time_s))
    loss = ticks - d / top_speed_mps
    bounds = list(decisions["bound"][:n]) if decisions is not None else [CONSTANT] * n
    by: dict[str, float] = {}
    for bound, lost in zip(bounds, loss.tolist(), strict=True):
        by[bound] = by.get(bound, 0.0) + lost
    total = float(np.sum(loss))
    return {
        "by_bound": {k: round(v, 3) for k, v in sorted(by.items(), key=lambda kv: -kv[1])},
        "total_s": round(total, 3),
        "distance_m": round(float(np.sum(d)), 3),
        "top_speed_time_s": round(float(np.sum(d)) / top_speed_mps, 3),
    }


def add_up(runs: list[Mapping[str, Any]]) -> dict[str, float]:
    """Returns the per-bound seconds summed over runs' `time_lost_s` (campaign summaries)."""
    total: dict[str, float] = {}
    for run in runs:
        for bound, lost in run.get("by_bound", {}).items():
            if math.isfinite(lost):
                total[bound] = total.get(bound, 0.0) + lost
    return {k: round(v, 3) for k, v in sorted(total.items(), key=lambda kv: -kv[1])}
