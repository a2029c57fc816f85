"""Which friction a turn is judged on: the corner rules (beyond the paper).

A flat trial vouches for a turn on one mu wherever the vehicle may go while taking it. So
at a corner the turn is judged on the lowest mu within the corridor about it ("disc"), or,
where that lower mu lies clear of the path the vehicle turns along, at the floor's speed for
the narrower corridor short of it ("patch_distance", `patch_relief`). And a vehicle leaving
a corner meets the friction ahead before it has settled: each point's turn also counts the
lowest mu within that mu's Table I look-ahead past it (`turn_mus`).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.settings import VEHICLE_HALF_LENGTH_M, VEHICLE_TRACK_M, PlannerParams
from terrain_speed.planning.turn_speed import TurnSpeeds
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath

MU_TOL = 1e-6  # frictions that agree to this share are one surface
# From the vehicle's centre to its outermost tyre edge: half the effective track out, half
# the wheelbase plus a wheel radius along (how far a yawed vehicle's tyres reach sideways).
VEHICLE_WHEEL_REACH_M = math.hypot(0.5 * VEHICLE_TRACK_M, VEHICLE_HALF_LENGTH_M)
CORNER_RING_M = 0.2  # the corner rule's sampling: rings this far apart
MIN_CORRIDOR_M = 0.05  # the narrowest delta the flat data have
_OFF_HEADING_RAD = 0.1  # the relief holds for turns up to 3 steps of this sharper


def _disc_offsets(reach_m: float) -> tuple[list[float], list[float]]:
    """Returns the offsets of a disc of radius `reach_m` sampled on rings 0.2 m apart."""
    ox, oy = [0.0], [0.0]
    for r in np.linspace(0.0, reach_m, max(1, math.ceil(reach_m / CORNER_RING_M)) + 1)[1:]:
        a = np.linspace(
            0.0, 2.0 * math.pi, max(8, math.ceil(2.0 * math.pi * r / CORNER_RING_M)), False
        )
        ox.extend(r * np.cos(a))
        oy.extend(r * np.sin(a))
    return ox, oy


def corner_mus(
    course: CourseMap,
    mus: np.ndarray,
    path: ResampledPath,
    params: PlannerParams,
    speeds: TurnSpeeds,
) -> np.ndarray:
    """Returns `mus` lowered, at the points of a corner (the heading changes by more than
    eq. 4's epsilon within a pursuit horizon either side), to the lowest mu within the
    corridor (plus half a track) of the point; with the "patch_distance" rule a corner whose
    lower mu lies clear of a narrower corridor is judged on `patch_relief`'s mu instead."""
    w = max(1, round(params.pursuit.horizon_m / path.spacing_m))
    h = np.unwrap(path.heading_rad)
    ahead = h[np.minimum(np.arange(len(h)) + w, len(h) - 1)]
    behind = h[np.maximum(np.arange(len(h)) - w, 0)]
    corner = np.flatnonzero(np.abs(ahead - behind) > params.alignment.eps_rad)
    if corner.size == 0:
        return mus
    reach = speeds.delta_m + 0.5 * VEHICLE_TRACK_M
    out = mus.copy()
    ox, oy = _disc_offsets(reach)
    x = path.points_m[corner, 0][:, None] + np.asarray(ox)[None, :]
    y = path.points_m[corner, 1][:, None] + np.asarray(oy)[None, :]
    disc = course.friction_at(x.ravel(), y.ravel()).reshape(x.shape)
    around = disc.min(axis=1)
    out[corner] = np.minimum(out[corner], around)
    if params.corners.rule == "patch_distance":
        turn = np.abs(ahead - behind)
        exit_pts = math.ceil(reach / path.spacing_m)
        for block in np.split(np.arange(corner.size), np.flatnonzero(np.diff(corner) > 1) + 1):
            pts = corner[block]
            # The path where the vehicle turns and leaves the turn: from the corner's first
            # point to delta past its last (the stretch before it is passed).
            line = shapely.LineString(path.points_m[pts[0] : pts[-1] + exit_pts + 1])
            relief = patch_relief(
                float(mus[pts].min()),
                disc[block],
                x[block],
                y[block],
                line,
                float(turn[pts].max()),
                speeds,
            )
            if relief is not None:
                out[pts] = np.minimum(mus[pts], np.maximum(around[block], relief))
    return out


def patch_relief(
    floor_mu: float,
    disc: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    line: shapely.LineString,
    turn_rad: float,
    speeds: TurnSpeeds,
) -> float | None:
    """Returns the mu a corner may be judged on instead of the lowest within delta of it,
    or None (the disc rule stands).

    The flat trials vouch that at their speed for (mu, theta, d) the vehicle keeps within d
    of the path. A corner whose lower mu lies at least d from where the vehicle turns and
    leaves the turn (less the wheels' reach and the ring spacing) may so be taken at the
    floor's speed for the corridor d: the vehicle never reaches the patch. The answer is the
    highest mu between patch and floor whose turn speed over the whole corridor is no faster
    than that, at the corner's angle and up to 0.3 rad sharper (met off-heading), so the
    envelope keeps one curve per mu."""
    low = disc < floor_mu * (1.0 - MU_TOL)
    if not low.any():
        return None
    patch_mu = float(disc[low].min())
    gap = float(shapely.distance(shapely.points(x[low], y[low]), line).min())
    room = min(gap - VEHICLE_WHEEL_REACH_M - CORNER_RING_M, speeds.delta_m)
    if room < MIN_CORRIDOR_M:
        return None
    thetas = [min(math.pi, turn_rad + _OFF_HEADING_RAD * n) for n in range(4)]
    stays = [speeds.flat_speed(floor_mu, t, room) for t in thetas]
    if any(v is None for v in stays):
        return None  # no trial vouches for the narrow corridor
    limit = [float(v) for v in stays if v is not None]

    def within(mu: float) -> bool:
        return all(
            (v := speeds.flat_speed(mu, t, speeds.delta_m, vouched_only=False)) is not None
            and v <= cap
            for t, cap in zip(thetas, limit, strict=True)
        )

    if not limit[0] > (speeds.flat_speed(patch_mu, turn_rad, speeds.delta_m, False) or 0.0):
        return None
    lo, hi = patch_mu, floor_mu
    for _ in range(10):  # bisection in log mu
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if within(mid) else (lo, mid)
    if not lo > patch_mu:
        return None
    scale = 10.0 ** (2 - math.floor(math.log10(lo)))  # three significant digits, down
    return max(patch_mu, math.floor(lo * scale) / scale)


def turn_mus(mus: np.ndarray, s_m: np.ndarray, models: SpeedModels) -> np.ndarray:
    """Returns, per point of a path, the lowest mu met from the point up to that mu's
    Table I look-ahead past it (the distance the paper gives a vehicle to react to a
    friction). The planner then takes the running minimum from the vehicle on."""
    out = mus.copy()
    for m in np.unique(mus).tolist():
        reach = float(models.lookahead_m(m))
        at = np.flatnonzero(mus == m)
        # The next point on this mu at or after each point, and whether it is within reach.
        nxt = np.searchsorted(at, np.arange(len(mus)))
        has = nxt < len(at)
        near = np.zeros(len(mus), dtype=bool)
        near[has] = s_m[at[nxt[has]]] - s_m[has] <= reach
        out[near] = np.minimum(out[near], m)
    return out
