"""Turns no trial vouches for at any speed (beyond the paper): refused like an untraversable
ramp, at sensing range, so the planner replans early.

Two cases. Below the trained mu the flat speed is extrapolated and floored at the slowest
trained speed: a turn whose extrapolated speed is below that floor is unvouched, and so is
one where `flat_feasible` says no tested speed kept it within delta (narrow corridors: pure
pursuit cuts a 90 degree corner by ~0.43 m at 0.2 m/s). And on split mu (one track on
`SPLIT_MU_RATIO` times the other's mu, the low one below the trained mu) a skid-steer runs at
its grippy side's wheel speed and hardly turns: no flat trial had split mu.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.horizon import braking_decel_mps2
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import SPLIT_MU_RATIO, PathTerrain
from terrain_speed.planning.turn_speed import TurnSpeeds
from terrain_speed.world.geometry import wrap_angle


@dataclasses.dataclass(frozen=True)
class UnvouchedStretch:
    """Where on a path the flat network's answer has no trial behind it: from s_start_m to
    s_end_m the vehicle would ask it."""

    s_start_m: float
    s_end_m: float
    label: str  # "turn at s=12.3 m"
    detail: str  # the turn, the window it was measured over, and mu
    note: str  # which input lay outside the data, and how


def _creep_window_m(decel: float, params: PlannerParams) -> float:
    """Returns the distance a vehicle creeping at the slowest speed answers for: the
    envelope's reach plus its braking distance."""
    return params.envelope_reach_m + params.alignment.creep_mps**2 / (2.0 * decel)


def _extend_or_add(
    stretches: list[UnvouchedStretch], j: int, last: int, s_j: float, new: UnvouchedStretch
) -> None:
    """Extends the last stretch to s_j if point j follows its last point, else adds `new`."""
    if j == last + 1 and stretches:
        stretches[-1] = dataclasses.replace(stretches[-1], s_end_m=s_j)
    else:
        stretches.append(new)


def _candidates(
    terrain: PathTerrain, speeds: TurnSpeeds, models: SpeedModels, params: PlannerParams
) -> tuple[np.ndarray, dict[float, bool]]:
    """Returns the points a little before a mu where some turn can be unvouched (the
    cumulative turn curve says whether any can; on most courses none can), and that probe."""
    path, mus = terrain.path, terrain.mu
    n = len(path)
    probe = speeds.every_turn_vouched(mus)
    low = np.flatnonzero(~np.array([probe.get(float(m), True) for m in mus]))
    if low.size == 0:
        return low, probe
    decel_low = braking_decel_mps2(models, params, mus[low].min())
    reach_max = _creep_window_m(max(decel_low, 1e-9), params)
    ahead = np.searchsorted(low, np.arange(n))  # the next low point at or after each point
    near = ahead < low.size
    near[near] &= low[ahead[near]] - np.arange(n)[near] <= reach_max / path.spacing_m + 1
    return np.flatnonzero(near), probe


def _window(
    terrain: PathTerrain, j: int, models: SpeedModels, params: PlannerParams
) -> tuple[float, float]:
    """Returns (lowest mu, the creep's window) from point j: the window grows as a lower mu
    within it is found."""
    mus, spacing, n = terrain.mu, terrain.path.spacing_m, len(terrain.mu)
    mu, window = float(mus[j]), math.nan
    for _ in range(4):
        decel = braking_decel_mps2(models, params, mu)
        if not (math.isfinite(decel) and decel > 0.0):
            break
        window = _creep_window_m(decel, params)
        e = min(n, j + 1 + int(window / spacing))
        mu_window = float(mus[j:e].min())
        if mu_window >= mu:
            break
        mu = mu_window
    return mu, window


def sense_unvouched(
    terrain: PathTerrain, speeds: TurnSpeeds, models: SpeedModels, params: PlannerParams
) -> list[UnvouchedStretch]:
    """Returns the stretches of a path that lead into a turn no trial vouches for at any
    speed, in order along the path.

    The turn at a point is the largest heading change within the creep's window (the
    envelope's reach plus its braking distance at the lowest mu there), not within Table I's
    look-ahead: below the trained mu that is 102 m, and the heading changes over 102 m of a
    winding path are not one turn."""
    path = terrain.path
    n = len(path)
    stretches: list[UnvouchedStretch] = []
    near, probe = _candidates(terrain, speeds, models, params)
    last = -2
    for j in near.tolist():
        mu, window = _window(terrain, j, models, params)
        if not (math.isfinite(mu) and math.isfinite(window) and mu > 0.0) or probe.get(mu, True):
            continue  # a point the runtime falls back on, or one no turn is unvouched at
        e = min(n, j + 1 + int(window / path.spacing_m))
        theta = float(np.max(np.abs(wrap_angle(path.heading_rad[j:e] - path.heading_rad[j]))))
        cached = speeds.curve(mu)
        if cached is None:
            continue
        grid, vouched = cached.grid_rad, cached.vouched
        if vouched[min(len(grid) - 1, int(np.searchsorted(grid, theta)))]:
            continue
        s_j = float(path.s_m[j])
        if not (j == last + 1 and stretches):
            first = int(np.argmin(vouched))  # the gentlest unvouched turn on the grid
            if cached.feasible[first] < params.turn_speed.feasible_probability:
                note = (
                    f"flat_feasible p={cached.feasible[first]:.2f}: no tested speed kept "
                    f"a {math.degrees(grid[first]):.0f} deg turn within "
                    f"{speeds.delta_m:.2f} m on mu {mu:g}"
                )
            else:
                note = speeds.predict(mu, theta).note
            detail = f"({math.degrees(theta):.0f} deg within {window:.1f} m, mu={mu:g})"
            new = UnvouchedStretch(s_j, s_j, f"turn at s={s_j:.1f} m", detail, note)
            stretches.append(new)
        else:
            stretches[-1] = dataclasses.replace(stretches[-1], s_end_m=s_j)
        last = j
    return stretches


def sense_split_turns(
    terrain: PathTerrain, speeds: TurnSpeeds, models: SpeedModels, params: PlannerParams
) -> list[UnvouchedStretch]:
    """Returns the stretches of a path where the vehicle would turn (more than eq. 4's
    epsilon of heading change within the creep's window either side) with one track on
    friction below the trained range and the other on at least twice as much."""
    path = terrain.path
    n = len(path)
    h = path.heading_rad
    left, right = terrain.tracks
    lo, hi = np.minimum(left, right), np.maximum(left, right)
    split = np.flatnonzero(hi >= SPLIT_MU_RATIO * lo)
    if split.size == 0:
        return []
    vouched = speeds.hairpin_vouched(lo[split])
    stretches: list[UnvouchedStretch] = []
    last = -2
    for j in split.tolist():
        mu = float(lo[j])
        if vouched.get(mu, True):
            continue
        decel = braking_decel_mps2(models, params, mu)
        if not (math.isfinite(decel) and decel > 0.0):
            continue
        w = int(_creep_window_m(decel, params) / path.spacing_m)
        a, e = max(0, j - w), min(n, j + w + 1)
        theta = float(np.max(np.abs(wrap_angle(h[a:e] - h[a]))))
        if theta < params.alignment.eps_rad:
            continue
        s_j = float(path.s_m[j])
        new = UnvouchedStretch(
            float(path.s_m[a]),
            s_j,
            f"split-mu turn at s={s_j:.1f} m",
            f"({math.degrees(theta):.0f} deg, tracks on mu {mu:g} and {float(hi[j]):g})",
            "no trial had split mu; below the trained mu on one track",
        )
        _extend_or_add(stretches, j, last, s_j, new)
        last = j
    return stretches


def first_refused(
    stretches: list[UnvouchedStretch], s_m: float, sensing_m: float
) -> UnvouchedStretch | None:
    """Returns the first stretch (sorted along the path) not yet passed at s_m and within
    sensing range of it, or None."""
    for stretch in stretches:
        if stretch.s_end_m < s_m:
            continue
        if stretch.s_start_m - s_m > sensing_m:
            return None
        return stretch
    return None
