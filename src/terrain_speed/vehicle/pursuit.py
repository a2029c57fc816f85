"""Pure-pursuit path following, section V-A of the paper (eq. 1 and 2)."""

from __future__ import annotations

import dataclasses
import math

from terrain_speed.artifacts import setting, validate_settings
from terrain_speed.world.geometry import ResampledPath, wrap_angle


@dataclasses.dataclass(frozen=True)
class PursuitParams:
    """Settings of the pure-pursuit follower."""

    spacing_m: float = setting(0.1, lo=0.0, lo_open=True)
    """Waypoints are resampled at this spacing."""
    horizon_m: float = setting(1.0, lo=0.0, lo_open=True)
    """n-bar of eq. (1) = horizon_m / spacing_m points ahead."""
    gain: float = setting(2.0, lo=0.0, lo_open=True)
    """Eq. (2) has gain 1; a higher gain tracks tighter on grippy ground."""
    max_yaw_rate_radps: float = setting(4.0, lo=0.0, lo_open=True)
    """The Jackal's yaw-rate limit."""

    def __post_init__(self) -> None:
        validate_settings(self)

    @property
    def horizon_points(self) -> int:
        """Returns n-bar, the intermediate goal's offset in path points."""
        return max(1, round(self.horizon_m / self.spacing_m))


def intermediate_goal_index(
    path: ResampledPath, nearest: int, x_m: float, y_m: float, params: PursuitParams
) -> int:
    """Returns the intermediate goal: i + n-bar (eq. 1), moved further along the path until
    it is at least `horizon_m` from the vehicle.

    The second condition matters only where the path folds back on itself (a turn sharper
    than ~120 degrees): there point i + n-bar can lie right beside the vehicle, and steering
    at a point that close spins the vehicle on the spot instead of taking the turn.
    """
    last = len(path) - 1
    g = min(nearest + params.horizon_points, last)
    xs, ys = path.xs, path.ys
    h2 = params.horizon_m * params.horizon_m
    while g < last and (xs[g] - x_m) ** 2 + (ys[g] - y_m) ** 2 < h2:
        g += 1
    return g


def yaw_rate_radps(
    path: ResampledPath,
    nearest: int,
    x_m: float,
    y_m: float,
    yaw_rad: float,
    params: PursuitParams,
) -> float:
    """Returns the commanded yaw rate omega = gain * wrap(phi_r - phi_x), eq. (2), clipped."""
    g = intermediate_goal_index(path, nearest, x_m, y_m, params)
    return goal_yaw_rate_radps(path, g, x_m, y_m, yaw_rad, params)


def goal_yaw_rate_radps(
    path: ResampledPath, goal: int, x_m: float, y_m: float, yaw_rad: float, params: PursuitParams
) -> float:
    """Returns eq. (2)'s yaw rate towards the intermediate goal `goal`, clipped."""
    g = goal
    phi_r = math.atan2(path.ys[g] - y_m, path.xs[g] - x_m)
    w = params.gain * wrap_angle(phi_r - yaw_rad)
    lim = params.max_yaw_rate_radps
    return lim if w > lim else (-lim if w < -lim else w)
