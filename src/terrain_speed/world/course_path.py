"""One path of a built course: its waypoints, its ramps and the ground height along it."""

from __future__ import annotations

import dataclasses

import numpy as np
from shapely.geometry import LineString

from terrain_speed.world.course_schema import PathSpec, RampSpec
from terrain_speed.world.geometry import segment_lengths


@dataclasses.dataclass(frozen=True)
class ElevationProfile:
    """Ground height along a path as a piecewise-linear function of arc length."""

    s_m: np.ndarray  # (K,) knot arc lengths, increasing
    z_m: np.ndarray  # (K,) heights at the knots

    def at(self, s_m: float | np.ndarray) -> np.ndarray:
        """Returns the ground height at arc length(s) `s_m`."""
        return np.interp(s_m, self.s_m, self.z_m)


@dataclasses.dataclass(frozen=True)
class CoursePath:
    """A path with its derived geometry."""

    name: str
    waypoints_m: np.ndarray  # (N, 2)
    ramps: tuple[RampSpec, ...]  # sorted by at_m
    elevation: ElevationProfile

    @property
    def length_m(self) -> float:
        """Returns the path length in the x-y plane."""
        return float(segment_lengths(self.waypoints_m.tolist()).sum())

    def line(self) -> LineString:
        """Returns the path as a shapely LineString."""
        return LineString(self.waypoints_m)


def elevation_profile(path: PathSpec, start_elevation_m: float) -> ElevationProfile:
    """Returns the ground height along `path`: flat stretches joined by its ramps."""
    total = float(segment_lengths(path.waypoints).sum())
    s, z = [0.0], [start_elevation_m]
    for ramp in sorted(path.ramps, key=lambda r: r.at_m):
        s += [ramp.at_m, ramp.at_m + ramp.run_m]
        z += [z[-1], z[-1] + ramp.rise_m]
    s.append(total)
    z.append(z[-1])
    return ElevationProfile(np.asarray(s), np.asarray(z))


def course_path(path: PathSpec, start_elevation_m: float) -> CoursePath:
    """Returns the geometry of a validated path of a course that starts at `start_elevation_m`."""
    return CoursePath(
        name=path.name,
        waypoints_m=np.asarray(path.waypoints, dtype=float),
        ramps=tuple(sorted(path.ramps, key=lambda r: r.at_m)),
        elevation=elevation_profile(path, start_elevation_m),
    )
