"""What a controller is told about a course: its paths, its corridor and its friction map.

The ground's own friction is the physics'; a controller never sees it. It gets a `CourseMap`
(from `Course.robot_map`), whose friction is the course file's `map` section when it has one,
and the ground's otherwise (a perfect map).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from terrain_speed.world.course_path import CoursePath
from terrain_speed.world.friction_map import FrictionMap


def by_priority(paths: tuple[CoursePath, ...]) -> list[int]:
    """Returns path indices, shortest first (the paper's cost: distance)."""
    return sorted(range(len(paths)), key=lambda i: (paths[i].length_m, i))


@dataclasses.dataclass(frozen=True)
class CourseMap:
    """A course as the robot knows it: paths with their ramps, delta, walls, friction map."""

    name: str
    paths: tuple[CoursePath, ...]
    deviation_m: float  # delta: how far the vehicle may stray from its path
    walls: bool  # walls stand at delta from the paths
    friction: FrictionMap

    def by_priority(self) -> list[int]:
        """Returns path indices, shortest first (the paper's cost: distance)."""
        return by_priority(self.paths)

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the map's mu at the given points (nan where it says unknown)."""
        return self.friction.friction_at(x_m, y_m)

    def surface_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the map surface holding each point (0: the floor)."""
        return self.friction.surface_at(x_m, y_m)

    def with_friction(self, friction: FrictionMap) -> CourseMap:
        """Returns this map with another friction map (a sensor's or a fault's)."""
        return dataclasses.replace(self, friction=friction)
