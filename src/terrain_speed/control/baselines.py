"""Speed policies to compare against: constant speed and curvature-regulated pure pursuit.

Every policy steers with the same pure pursuit (section V-A); they differ only in the linear
speed they command.
"""

from __future__ import annotations

import dataclasses
import math

from terrain_speed.control.controller import Observation
from terrain_speed.vehicle.pursuit import PursuitParams, yaw_rate_radps
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath


class ConstantSpeed:
    """Pure pursuit along the highest-priority (shortest) path, or the path named
    `path_name`, at one commanded speed."""

    def __init__(
        self, speed_mps: float, pursuit: PursuitParams | None = None, path_name: str | None = None
    ):
        self.speed_mps = speed_mps
        self.pursuit = pursuit or PursuitParams()
        self.path_name = path_name
        self.active_path = 0
        self.halted: str | None = None
        self._paths: list[ResampledPath] = []

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Starts on the shortest path (or the named one)."""
        self._paths = paths
        names = [p.name for p in course.paths]
        if self.path_name is not None and self.path_name not in names:
            raise ValueError(f"no path named {self.path_name!r} (paths: {', '.join(names)})")
        self.active_path = (
            names.index(self.path_name) if self.path_name is not None else course.by_priority()[0]
        )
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


@dataclasses.dataclass(frozen=True)
class CurvatureParams:
    """Nav2 Regulated Pure Pursuit's curvature regulation, with Nav2's defaults."""

    max_speed_mps: float = 2.0  # v_max: the Jackal's top speed (Nav2 default 0.5)
    min_radius_m: float = 0.9  # regulated_linear_scaling_min_radius
    min_speed_mps: float = 0.25  # regulated_linear_scaling_min_speed
    lookahead_m: float = 0.6  # lookahead_dist: the fixed carrot distance


def regulated_speed_mps(curvature_1pm: float, params: CurvatureParams) -> float:
    """Returns Nav2's curvature-regulated speed v_max * min(1, r / r_min), r = 1/|k|,
    never below the minimum regulated speed (nor above v_max)."""
    k = abs(curvature_1pm)
    if not math.isfinite(k):
        return params.min_speed_mps
    if k * params.min_radius_m <= 1.0:  # r >= r_min (a straight has k = 0, r = inf)
        return params.max_speed_mps
    v = params.max_speed_mps / (k * params.min_radius_m)
    return max(params.min_speed_mps, min(params.max_speed_mps, v))


class CurvatureRegulated:
    """Pure pursuit along the shortest path at Nav2's curvature-regulated speed."""

    def __init__(self, params: CurvatureParams | None = None, pursuit: PursuitParams | None = None):
        self.params = params or CurvatureParams()
        self.pursuit = pursuit or PursuitParams()
        self.active_path = 0
        self.halted: str | None = None
        self._paths: list[ResampledPath] = []

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Starts on the shortest path."""
        self._paths = paths
        self.active_path = course.by_priority()[0]
        self.halted = None

    def __call__(self, obs: Observation) -> tuple[float, float]:
        """Returns (regulated speed, pure-pursuit yaw rate)."""
        path = self._paths[self.active_path]
        k = curvature_at(path, obs.path_index, self.params.lookahead_m)
        v = regulated_speed_mps(k, self.params)
        w = yaw_rate_radps(path, obs.path_index, obs.x_m, obs.y_m, obs.yaw_rad, self.pursuit)
        return v, w
