"""The environment's observation: what the planner senses, as one flat vector.

Friction comes from the robot's map (`Course.robot_map`), never from the ground: each path's
map friction under the tyres (the lowest of the centre line and both tracks, as the planner's
`terrain.PathTerrain.under`) and its ramps (`terrain.sense_ramps`) are read once per episode.
Each tick then reads the vehicle's state, a preview of the path ahead (heading relative to
the vehicle's and map mu, every `preview_spacing_m`) and the next ramps.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from gymnasium import spaces

from terrain_speed.planning.terrain import RampAhead, sense_ramps, track_friction
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.course_schema import MU_MAX, RAMP_ANGLE_MAX_RAD
from terrain_speed.world.geometry import ResampledPath, wrap_angle

UNKNOWN_MU = -1.0  # where the map says the friction is unknown
RAMP_LENGTH_MAX_M = 50.0  # the course format's longest ramp
_INF = math.inf

# The fixed head of the vector: (name, low, high, unit, description).
HEAD = (
    ("speed_mps", -_INF, _INF, "m/s", "forward speed along the body x axis"),
    ("cmd_speed_mps", -_INF, _INF, "m/s", "speed commanded over the last tick (after limits)"),
    ("deviation_m", 0.0, _INF, "m", "distance to the followed path"),
    ("heading_error_rad", -math.pi, math.pi, "rad", "vehicle yaw minus the path's heading"),
    ("delta_m", 0.0, _INF, "m", "allowed deviation delta of the course"),
    ("walls", 0.0, 1.0, "-", "1 when walls stand at delta from the paths"),
    ("remaining_m", 0.0, _INF, "m", "path length left to the goal"),
    ("mu_here", UNKNOWN_MU, MU_MAX, "-", "map mu under the tyres at the nearest path point"),
)
# One entry per ramp ahead: (name, low, high, unit, description).
RAMP_FIELDS = (
    ("present", 0.0, 1.0, "-", "1 for a ramp, 0 for padding (then every entry is 0)"),
    ("distance_m", 0.0, _INF, "m", "path length to its start (0 once on it)"),
    ("length_m", 0.0, RAMP_LENGTH_MAX_M, "m", "its length along the slope"),
    ("angle_rad", -RAMP_ANGLE_MAX_RAD, RAMP_ANGLE_MAX_RAD, "rad", "its slope: + climbs"),
    ("mu", UNKNOWN_MU, MU_MAX, "-", "the lowest map mu on its centre line"),
)


@dataclasses.dataclass(frozen=True)
class ObservationLayout:
    """The vector's size and order: the head, the preview, then the ramps ahead."""

    preview_points: int = 10  # N path points previewed ...
    preview_spacing_m: float = 0.5  # ... this far apart, from one spacing ahead
    ramps_ahead: int = 2  # K ramps described (padded with zeros)

    def __post_init__(self) -> None:
        if self.preview_points < 1 or self.ramps_ahead < 0 or not self.preview_spacing_m > 0:
            raise ValueError(
                f"observation layout: preview_points >= 1, ramps_ahead >= 0 and "
                f"preview_spacing_m > 0 (got {self.preview_points}, {self.ramps_ahead}, "
                f"{self.preview_spacing_m})"
            )

    def fields(self) -> list[tuple[str, float, float, str, str]]:
        """Returns every entry in order: (name, low, high, unit, description)."""
        out = list(HEAD)
        n, ds = self.preview_points, self.preview_spacing_m
        for i in range(1, n + 1):
            out.append((f"preview_heading_rad_{i}", -math.pi, math.pi, "rad",
                        f"path heading {i * ds:g} m ahead minus the vehicle's yaw"))  # fmt: skip
        for i in range(1, n + 1):
            out.append((f"preview_mu_{i}", UNKNOWN_MU, MU_MAX, "-",
                        f"map mu under the tyres {i * ds:g} m ahead"))  # fmt: skip
        for j in range(1, self.ramps_ahead + 1):
            out += [(f"ramp{j}_{name}", lo, hi, unit, f"ramp {j} ahead: {what}")
                    for name, lo, hi, unit, what in RAMP_FIELDS]  # fmt: skip
        return out

    def names(self) -> list[str]:
        """Returns the entries' names in order."""
        return [f[0] for f in self.fields()]

    def space(self) -> spaces.Box:
        """Returns the observation space (float64, bounds per entry)."""
        fields = self.fields()
        low = np.array([f[1] for f in fields], dtype=np.float64)
        high = np.array([f[2] for f in fields], dtype=np.float64)
        return spaces.Box(low, high, dtype=np.float64)


@dataclasses.dataclass(frozen=True)
class PathSense:
    """One path as the map tells it, per resampled point."""

    path: ResampledPath
    mu_under: np.ndarray  # (n,) lowest map mu of centre line and tracks (UNKNOWN_MU: unknown)
    ramps: list[RampAhead]


def sense_course(course: CourseMap, paths: list[ResampledPath]) -> list[PathSense]:
    """Returns every path's map friction and ramps, read from the robot's map."""
    out = []
    for k, p in enumerate(paths):
        x, y = p.points_m[:, 0], p.points_m[:, 1]
        centre = course.friction_at(x, y)
        left, right = track_friction(course, x, y, p.heading_rad)
        under = np.minimum(centre, np.minimum(left, right))  # nan where any is unknown
        under = np.where(np.isnan(under), UNKNOWN_MU, np.minimum(under, MU_MAX))
        ramps = sense_ramps(course, k, p, np.where(np.isnan(centre), UNKNOWN_MU, centre))
        out.append(PathSense(p, under, ramps))
    return out


@dataclasses.dataclass(frozen=True)
class VehicleState:
    """The vehicle at one tick, as the observation needs it."""

    yaw_rad: float
    speed_mps: float
    cmd_speed_mps: float
    deviation_m: float
    path_index: int  # nearest point of the followed path


def observation_vector(
    layout: ObservationLayout, sensed: PathSense, course: CourseMap, state: VehicleState
) -> np.ndarray:
    """Returns the observation (`layout`'s order) of `state` on the path `sensed`."""
    path, i = sensed.path, state.path_index
    last = len(path) - 1
    s_here = float(path.s_m[i])
    head = [
        state.speed_mps,
        state.cmd_speed_mps,
        state.deviation_m,
        wrap_angle(state.yaw_rad - float(path.heading_rad[i])),
        course.deviation_m,
        1.0 if course.walls else 0.0,
        max(0.0, path.length_m - s_here),
        float(sensed.mu_under[i]),
    ]
    step = layout.preview_spacing_m / path.spacing_m
    ahead = [min(last, i + round(k * step)) for k in range(1, layout.preview_points + 1)]
    headings = [wrap_angle(float(path.heading_rad[j]) - state.yaw_rad) for j in ahead]
    mus = [float(sensed.mu_under[j]) for j in ahead]
    ramps: list[float] = []
    for r in [r for r in sensed.ramps if r.s_end_m > s_here][: layout.ramps_ahead]:
        ramps += [1.0, max(0.0, r.s_start_m - s_here), r.length_m, r.angle_rad, r.mu]
    ramps += [0.0] * (len(RAMP_FIELDS) * layout.ramps_ahead - len(ramps))
    return np.array(head + headings + mus + ramps, dtype=np.float64)
