"""Speed policies to compare against: constant speed and curvature-regulated pure pursuit.

Every policy steers with the same pure pursuit (section V-A); they differ only in the linear
speed they command.
"""

from __future__ import annotations

import math

from terrain_speed.course import Course
from terrain_speed.geometry import ResampledPath
from terrain_speed.pursuit import PursuitParams, yaw_rate_radps
from terrain_speed.sim import Observation


class ConstantSpeed:
    """Pure pursuit along the highest-priority (shortest) path at one commanded speed."""

    def __init__(self, speed_mps: float, pursuit: PursuitParams | None = None):
        self.speed_mps = speed_mps
        self.pursuit = pursuit or PursuitParams()
        self.active_path = 0
        self.halted: str | None = None
        self._paths: list[ResampledPath] = []

    def reset(self, course: Course, paths: list[ResampledPath]) -> None:
        """Starts on the shortest path."""
        self._paths = paths
        self.active_path = course.by_priority()[0]
        self.halted = None

    def __call__(self, obs: Observation) -> tuple[float, float]:
        """Returns (constant speed, pure-pursuit yaw rate)."""
        path = self._paths[self.active_path]
        w = yaw_rate_radps(path, obs.path_index, obs.x_m, obs.y_m, obs.yaw_rad, self.pursuit)
        return self.speed_mps, w


def curvature_at(path: ResampledPath, index: int, lookahead_m: float) -> float:
    """Returns the curvature (1/m) of the arc from the path point `index` to the point
    `lookahead_m` ahead, as Nav2's Regulated Pure Pursuit computes it: 2 y / L^2 with y the
    lateral offset of the look-ahead point in the frame of the path heading at `index`."""
    j = min(len(path) - 1, index + max(1, round(lookahead_m / path.spacing_m)))
    dx = path.xs[j] - path.xs[index]
    dy = path.ys[j] - path.ys[index]
    h = float(path.heading_rad[index])
    lateral = -math.sin(h) * dx + math.cos(h) * dy
    d2 = dx * dx + dy * dy
    return 0.0 if d2 <= 1e-12 else 2.0 * lateral / d2
