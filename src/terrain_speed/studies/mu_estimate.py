"""How well a run knew the ground: the planning mu against the ground's mu under the vehicle.

Per tick, the decision trace's `mu_surface` (the friction the surface under the vehicle was
planned with) is compared with the ground's friction at the recorded pose, which only the
study sees. `mu_estimate_error` is the absolute error's median and worst over the ticks the
planner recorded a belief; `mu_overestimate_m` the metres driven while the planning mu was
above the ground's (the stretches the planner believed it had more grip than it had);
`mu_overestimate_entry` the last time the vehicle came onto ground more slippery than planned
(onto another surface, or from a planning mu that held), and what the ground's mu can do from
the speed it came in with: stop in v^2 / (2 mu g), turn no tighter than v^2 / (mu g).
Those two against the room left (delta, the turn ahead) say in physical terms why a run that
met a surface more slippery than planned could, or could not, keep within delta.
`mu_bound_after_m` is, per stretch of one ground mu >= `FELT_MIN_MU` the vehicle drove
`FELT_AFTER_M` or more, the estimate's lower bound once it had driven that far on it: whether
how soon the belief comes within a factor 2 of the ground (None: the surface carried no bound).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.settings import EstimatorSettings
from terrain_speed.studies.time_lost import distances_m
from terrain_speed.world.course import Course

OVERESTIMATE_TOLERANCE = 1e-6  # equal up to rounding is no over-estimate
FELT_AFTER_M = 5.0  # metres on a surface after which its bound is judged
FELT_MIN_MU = 0.05  # on ice a factor 2 is under the sensors' noise: such stretches are not judged
FELT_FACTOR = 2.0  # the bound is "near" the ground's mu within this factor either way


def mu_estimate_metrics(
    course: Course, traces: Mapping[str, np.ndarray], decisions: Mapping[str, Any] | None
) -> dict[str, Any]:
    """Returns {"mu_estimate_error": {"median", "worst"}, "mu_overestimate_m",
    "mu_overestimate_entry"} (None where the run recorded no decisions: a baseline; the
    entry None where the planning mu never rose above the ground's). With the estimator off
    the planning mu is the map's under the vehicle (an unknown surface at
    `estimator.unknown_mu`)."""
    empty = {
        "mu_estimate_error": None,
        "mu_overestimate_m": None,
        "mu_overestimate_entry": None,
        "mu_bound_after_m": None,
    }
    if decisions is None or "mu_surface" not in decisions:
        return empty
    n = min(len(traces.get("time_s", ())), len(decisions["mu_surface"]))
    if n == 0:
        return empty
    x = np.asarray(traces["x_m"][:n], dtype=float)
    y = np.asarray(traces["y_m"][:n], dtype=float)
    planned = np.asarray(decisions["mu_surface"][:n], dtype=float)
    if not np.isfinite(planned).any():  # the estimator off: the map as told, unknown as ice
        told = np.asarray(course.robot_map().friction_at(x, y), dtype=float)
        planned = np.where(np.isnan(told), EstimatorSettings().unknown_mu, told)
    known = np.isfinite(planned)
    ground = np.asarray(course.friction_at(x, y), dtype=float)
    error = np.abs(planned - ground)[known]
    over = known & (planned > ground + OVERESTIMATE_TOLERANCE)
    driven = distances_m(traces)[:n]
    entry = None
    came_onto = over & ~np.concatenate(([False], over[:-1]))
    came_onto[1:] |= over[1:] & (ground[1:] != ground[:-1])
    if came_onto.any():
        k = int(np.flatnonzero(came_onto)[-1])
        v, mu = abs(float(traces["speed_mps"][k])), float(ground[k])
        entry = {
            "at_m": round(float(np.sum(driven[:k])), 2),
            "speed_mps": round(v, 3),
            "mu_ground": round(mu, 4),
            "mu_planned": round(float(planned[k]), 4),
            "stop_m": round(v * v / (2.0 * mu * GRAVITY_MPS2), 2),
            "turn_radius_m": round(v * v / (mu * GRAVITY_MPS2), 2),
        }
    return {
        "mu_estimate_error": {
            "median": round(float(np.median(error)), 4),
            "worst": round(float(np.max(error)), 4),
        },
        "mu_overestimate_m": round(float(np.sum(driven[over])), 3),
        "mu_overestimate_entry": entry,
        "mu_bound_after_m": bounds_after(ground, decisions, driven, n),
    }


def bounds_after(
    ground: np.ndarray, decisions: Mapping[str, Any], driven: np.ndarray, n: int
) -> list[dict[str, Any]] | None:
    """Returns, per stretch of one ground mu >= `FELT_MIN_MU` driven `FELT_AFTER_M` or more,
    {at_m (where the stretch began), mu_ground, mu_bound and source (the belief's, that far
    in), near (the bound within `FELT_FACTOR` of the ground)}; None without the estimator."""
    if "mu_bound" not in decisions:
        return None
    bound = np.asarray(decisions["mu_bound"][:n], dtype=float)
    if not np.isfinite(bound).any():
        return None
    source = list(decisions.get("mu_source", [""] * n))[:n]
    edges = np.flatnonzero(ground[1:] != ground[:-1]) + 1
    out: list[dict[str, Any]] = []
    for a, b in zip(np.append(0, edges), np.append(edges, n), strict=True):
        mu = float(ground[a])
        far = np.flatnonzero(np.cumsum(driven[a:b]) >= FELT_AFTER_M)
        if mu < FELT_MIN_MU or far.size == 0:
            continue
        k = a + int(far[0])
        felt = float(bound[k])
        out.append(
            {
                "at_m": round(float(np.sum(driven[:a])), 2),
                "mu_ground": round(mu, 4),
                "mu_bound": round(felt, 4) if math.isfinite(felt) else None,
                "source": source[k],
                "near": bool(mu / FELT_FACTOR <= felt <= mu * FELT_FACTOR),
            }
        )
    return out
