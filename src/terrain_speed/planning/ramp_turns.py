"""The turns around a ramp (beyond the paper): can the vehicle be at a ramp's lower speed
bound and still make the turns just before it and just after it?

After the ramp it must brake from the bound to each turn's speed in the room left, on the
lowest mu of the braking horizon ahead (the envelope's rule). Before it, it speeds up from
each turn to the bound over the ground between the turn and the ramp: the turn is judged on
the lowest mu of that stretch and the speed-up on each point's own deceleration (ice further
back, before any turn, does not count). Turns under eq. 4's epsilon are no turns: on a
straight the bound overrides the flat speed, and straights allow the top speed.
"""

from __future__ import annotations

import math

import numpy as np

from terrain_speed.planning.envelope import braking_envelope, braking_work, turn_angles_rad
from terrain_speed.planning.horizon import mu_and_horizon
from terrain_speed.planning.terrain import PathTerrain
from terrain_speed.planning.turn_speed import TurnSpeeds


def turns_after_clash(
    terrain: PathTerrain, i: int, heading: float, lo_mps: float, what: str, speeds: TurnSpeeds
) -> str:
    """Returns why the turns from point i (past a ramp's end) clash with lo_mps on the ramp
    of heading `heading`, or ""."""
    p, path = speeds.params, terrain.path
    mu, decel, horizon = mu_and_horizon(terrain, i, float(terrain.mu[i]), speeds.models, p)
    usable = math.isfinite(mu) and math.isfinite(decel) and decel > 0.0
    cached = speeds.curve(mu) if usable else None
    if cached is None:
        return f"turn speeds around the {what} not finite"
    grid, curve = cached.grid_rad, cached.speed_mps
    # Above the top speed (a descent's exit) braking back to a turn takes longer.
    horizon = max(horizon, lo_mps**2 / (2.0 * decel) + p.envelope_reach_m)
    idx = np.arange(i, min(len(path), i + 1 + int(horizon / path.spacing_m)))
    theta = turn_angles_rad(path.heading_rad[idx], heading)
    turning = theta >= p.alignment.eps_rad
    if not turning.any():
        return ""
    theta = theta[turning]
    curve = np.where(grid < p.alignment.eps_rad, p.top_speed_mps, curve)
    room = path.s_m[idx[turning]] - path.s_m[i]
    allowed, kb = braking_envelope(np.interp(theta, grid, curve), room, decel, p.envelope_reach_m)
    return _turn_clash(what, lo_mps, allowed, theta[kb], room[kb], "after")


def turns_before_clash(
    terrain: PathTerrain, i: int, heading: float, lo_mps: float, what: str, speeds: TurnSpeeds
) -> str:
    """Returns why the turns before point i (a ramp's start) clash with lo_mps, or ""."""
    p, path = speeds.params, terrain.path
    j = max(0, i - 1)
    mu, decel, horizon = mu_and_horizon(terrain, j, float(terrain.mu[j]), speeds.models, p, True)
    if not (math.isfinite(mu) and math.isfinite(decel) and decel > 0.0):
        return f"turn speeds around the {what} not finite"
    idx = np.arange(i - 1, max(0, i - 1 - int(horizon / path.spacing_m)) - 1, -1)
    theta = turn_angles_rad(path.heading_rad[idx], heading)
    turning = theta >= p.alignment.eps_rad
    if not turning.any():
        return ""
    room = path.s_m[i] - path.s_m[idx]
    ground = np.minimum.accumulate(terrain.mu[idx])  # from each point on to the ramp
    speed = np.full(idx.size, np.inf)
    for m in np.unique(ground[turning]).tolist():
        cached = speeds.curve(m)
        if cached is None:
            return f"turn speeds around the {what} not finite"
        grid = cached.grid_rad
        curve = np.where(grid < p.alignment.eps_rad, p.top_speed_mps, cached.speed_mps)
        at = turning & (ground == m)
        speed[at] = np.interp(theta[at], grid, curve)
    work = braking_work(room, terrain.decel_mps2[idx], p.envelope_reach_m)
    allowed_sq = np.where(turning, speed * speed + 2.0 * work, np.inf)
    kb = int(np.argmin(allowed_sq))
    return _turn_clash(what, lo_mps, math.sqrt(allowed_sq[kb]), theta[kb], room[kb], "before")


def _turn_clash(
    what: str, lo_mps: float, allowed_mps: float, theta: float, room_m: float, side: str
) -> str:
    """Returns why a turn that allows `allowed_mps` at the ramp clashes with lo_mps, or ""."""
    if allowed_mps >= lo_mps:
        return ""
    return (
        f"{what} needs {lo_mps:.2f} m/s but a {math.degrees(theta):.0f} deg "
        f"turn {room_m:.1f} m {side} it allows {allowed_mps:.2f} m/s there"
    )
