"""The braking envelope (beyond the paper): the speed from which braking still reaches every
turn's speed ahead in time.

Point j ahead (distance s_j, turn speed v_turn of its eq. 3 angle) allows
sqrt(v_turn_j^2 + 2 W_j) now, W_j the braking work per unit mass over the first s_j - margin
metres; the envelope is the least of these over the braking horizon (the current point
included). Where the path from the vehicle to a point bends one way with a radius no tighter
than the arc trials' (an arc, not a sharp corner), the point's turn is taken at the speed the
arc trials kept within delta (`TurnSpeeds.arc_speeds`, `EnvelopeSettings.arc_speed`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain
from terrain_speed.planning.turn_speed import TurnSpeeds
from terrain_speed.world.geometry import wrap_angle

GRAVITY_MPS2 = 9.81


def braking_envelope(
    turn_speed_mps: np.ndarray,
    ahead_m: np.ndarray,
    decel_mps2: float | np.ndarray,
    margin_m: float,
) -> tuple[float, int]:
    """Returns (allowed speed now, index of the binding point).

    `ahead_m` is non-decreasing; `decel_mps2` is one deceleration, or one per point (from
    point k to point k + 1), integrated along the points in closed form.
    """
    work = braking_work(ahead_m, decel_mps2, margin_m)
    allowed_sq = turn_speed_mps * turn_speed_mps + 2.0 * work
    k = int(np.argmin(allowed_sq))
    return math.sqrt(float(allowed_sq[k])), k


def envelope_bound_mps(
    bound_mps: float, ahead_m: float, decel_mps2: float, margin_m: float
) -> float:
    """Returns the speed allowed now by a speed limit `ahead_m` away (braking at decel_mps2)."""
    return math.sqrt(bound_mps * bound_mps + 2.0 * decel_mps2 * max(ahead_m - margin_m, 0.0))


def turn_angles_rad(heading_rad: np.ndarray, yaw_rad: float) -> np.ndarray:
    """Returns eq. 3's turn at each point against the yaw: |path heading - yaw| (the
    "yaw_and_path" reference adds the turn against the path, `_Horizon.path_turn_rad`)."""
    theta = heading_rad - yaw_rad  # a fresh array, worked on in place
    theta += math.pi
    np.remainder(theta, 2.0 * math.pi, out=theta)
    theta -= math.pi
    np.abs(theta, out=theta)
    return theta


class EnvelopeAt(NamedTuple):
    """The envelope at one point: the speed it allows and what bound it."""

    speed_mps: float
    binding: int  # index of the binding point, counted from the vehicle's
    theta_rad: np.ndarray  # every point's turn angle
    mu: float | np.ndarray  # every point's turn mu (one float where it is uniform)


def _turn_speeds(
    theta: np.ndarray, mu_pts: float | np.ndarray, speeds: TurnSpeeds
) -> np.ndarray | None:
    """Returns each point's turn speed from the curve of its mu (None: a broken model)."""
    if isinstance(mu_pts, float):
        cached = speeds.curve(mu_pts)
        if cached is None:
            return None
        return np.interp(theta, cached.grid_rad, cached.speed_mps)
    v_turn = np.empty(len(theta))  # a running minimum: each mu holds one block of points
    edges = [0, *(np.flatnonzero(mu_pts[1:] != mu_pts[:-1]) + 1).tolist(), len(theta)]
    for a, b in zip(edges[:-1], edges[1:], strict=False):
        cached = speeds.curve(float(mu_pts[a]))
        if cached is None:
            return None
        v_turn[a:b] = np.interp(theta[a:b], cached.grid_rad, cached.speed_mps)
    return v_turn


class _Horizon(NamedTuple):
    """The envelope's horizon from one point: all of it but the vehicle's heading, so fixed
    by the terrain and the reach (`PathTerrain.memoised` keeps it per point)."""

    end: int  # one past the horizon's last point
    path_turn_rad: np.ndarray | None  # each point's turn against the path at the first
    mu: float | np.ndarray  # every point's turn mu (one float where it is uniform)
    two_work: np.ndarray  # twice the braking work per unit mass to each point (`braking_work`)
    arc_points: int  # points on the arc from the first (`Bends.arc_end`; 0: none)
    arc_speeds: (
        Callable[[np.ndarray, np.ndarray | slice], np.ndarray] | None
    )  # `TurnSpeeds.arc_query`


def braking_work(
    ahead_m: np.ndarray, decel_mps2: float | np.ndarray, margin_m: float
) -> np.ndarray:
    """Returns the braking work per unit mass over the first ahead - margin metres to each
    point (`braking_envelope`'s)."""
    room = np.maximum(ahead_m - margin_m, 0.0)
    if np.ndim(decel_mps2) == 0:
        return float(decel_mps2) * room  # type: ignore[arg-type]
    decel = np.asarray(decel_mps2, dtype=float)
    along = np.concatenate(([0.0], np.cumsum(decel[:-1] * np.diff(ahead_m))))
    return np.interp(room, ahead_m, along)


def _horizon(
    terrain: PathTerrain,
    i: int,
    reach: tuple[float, float, float],
    speeds: TurnSpeeds,
    params: PlannerParams,
) -> _Horizon | str:
    """Returns the horizon from point i, or why the envelope cannot be had there."""
    mu, decel, horizon_m = reach
    env = params.envelope
    path = terrain.path
    j = min(len(path), i + 1 + int(horizon_m / path.spacing_m))
    heading = path.heading_rad[i:j]
    path_turn = (
        np.abs(wrap_angle(heading - heading[0])) if env.turn_reference == "yaw_and_path" else None
    )
    mu_pts: float | np.ndarray = mu
    decel_pts: float | np.ndarray = decel
    if env.friction == "per_point":
        ahead_decel = terrain.decel_mps2[i:j]
        if not (terrain.decel_ok or np.all(np.isfinite(ahead_decel) & (ahead_decel > 0.0))):
            return "braking deceleration not usable ahead"
        one_decel = terrain.decel_run_end[i] >= j - 1
        decel_pts = float(ahead_decel[0]) if one_decel else ahead_decel
        if terrain.turn_mu_run_end[i] < j - 1:
            mu_pts = np.minimum.accumulate(terrain.turn_mu[i:j])
        else:
            mu_pts = float(terrain.turn_mu[i])
    work = braking_work(path.s_m[i:j] - float(path.s_m[i]), decel_pts, params.envelope_reach_m)
    arc_points, arc_speeds = 0, None
    if terrain.bends is not None:
        arc_points = min(j - i, int(terrain.bends.arc_end[i]) - i)
    if arc_points > 0:
        radius = np.minimum.accumulate(terrain.bends.radius_m[i : i + arc_points])  # type: ignore[union-attr]
        mu_arc = mu_pts if isinstance(mu_pts, float) else mu_pts[:arc_points]
        arc_speeds = speeds.arc_query(mu_arc, radius)
    return _Horizon(j, path_turn, mu_pts, 2.0 * work, arc_points, arc_speeds)


def _arc_speeds(v_turn: np.ndarray, theta: np.ndarray, h: _Horizon) -> np.ndarray:
    """Returns the turn speeds with the arc trials' speed where the path from the first point
    to a point bends one way, never tighter than `ARC_RADIUS_MIN_M` (the arc, `Bends.arc_end`),
    and the trials vouch for a speed there (elsewhere, and where no tested speed kept the arc
    and every slower one within delta, the sharp corner's speed stands)."""
    if h.arc_speeds is None:
        return v_turn
    v_arc = h.arc_speeds(theta[: h.arc_points], slice(None))  # nan at a turn of 0: no bend
    ahead = v_turn[: h.arc_points]  # a view: v_turn is this tick's own array
    np.copyto(ahead, v_arc, where=v_arc > 0.0)  # nan (no trial) and 0 (none kept) fail
    return v_turn


def turn_envelope(
    terrain: PathTerrain,
    i: int,
    yaw_rad: float,
    reach: tuple[float, float, float],
    speeds: TurnSpeeds,
    params: PlannerParams,
) -> EnvelopeAt | str:
    """Returns the envelope at point i for a vehicle heading `yaw_rad`, or why it cannot be
    had (the caller falls back). `reach` is (mu, decel, horizon) of `horizon.mu_and_horizon`
    (the "lowest" friction form brakes at that decel and turns on that mu alone)."""
    h = terrain.memoised(
        "envelope", (i, reach), lambda: _horizon(terrain, i, reach, speeds, params)
    )
    if isinstance(h, str):
        return h
    path = terrain.path
    theta = turn_angles_rad(path.heading_rad[i : h.end], yaw_rad)
    if h.path_turn_rad is not None:
        theta = np.maximum(theta, h.path_turn_rad)
    v_turn = _turn_speeds(theta, h.mu, speeds)
    if v_turn is None:
        return "flat prediction not finite on the turn-speed grid"
    # The arc trials entered their arc lined up with the path: a heading off the path is a
    # turn of its own, not the path's bend.
    if (
        h.arc_points > 0
        and abs(wrap_angle(path.heading_rad[i] - yaw_rad)) <= params.alignment.eps_rad
    ):
        v_turn = _arc_speeds(v_turn, theta, h)
    allowed_sq = v_turn * v_turn
    allowed_sq += h.two_work
    k = int(np.argmin(allowed_sq))
    return EnvelopeAt(math.sqrt(float(allowed_sq[k])), k, theta, h.mu)
