"""A built course: a validated course file with its geometry and terrain queries.

A course is a set of alternative paths from one start to one goal over a floor of friction
`friction`, with optional friction zones, ramps on straight stretches of each path, and walls
on the boundary of the union of the paths' deviation corridors. The file format is
`course_schema`; each path's geometry is `course_path.CoursePath`; the raised ground its ramps
build is `ground`.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import shapely

from terrain_speed.world.course_map import CourseMap, by_priority
from terrain_speed.world.course_path import CoursePath, course_path
from terrain_speed.world.course_schema import (
    MU_MAX,
    MU_MIN,
    RAMP_ANGLE_MAX_RAD,
    UNKNOWN,
    CourseError,
    CourseSpec,
    load_course_spec,
    parse_course,
)
from terrain_speed.world.friction_map import FrictionMap
from terrain_speed.world.ground import ground_problems

# The names other modules have always imported from here.
__all__ = [
    "MU_MAX",
    "MU_MIN",
    "RAMP_ANGLE_MAX_RAD",
    "Course",
    "CourseError",
    "CoursePath",
    "CourseSpec",
    "build_course",
    "load_course",
    "load_course_spec",
    "parse_course",
]


@dataclasses.dataclass(frozen=True)
class Course:
    """A validated course with its geometry: paths, friction map, elevation, corridors."""

    spec: CourseSpec
    paths: tuple[CoursePath, ...]  # in file order; `by_priority` ranks them

    @property
    def name(self) -> str:
        """Returns the course's name."""
        return self.spec.name

    @property
    def deviation_m(self) -> float:
        """Returns delta: how far the vehicle may stray from its path (m)."""
        return self.spec.deviation_m

    @property
    def start_m(self) -> np.ndarray:
        """Returns the common start (x, y) of every path."""
        return self.paths[0].waypoints_m[0]

    @property
    def goal_m(self) -> np.ndarray:
        """Returns the common goal (x, y) of every path."""
        return self.paths[0].waypoints_m[-1]

    def by_priority(self) -> list[int]:
        """Returns path indices, shortest first (the paper's cost: distance)."""
        return by_priority(self.paths)

    def robot_map(self) -> CourseMap:
        """Returns what a controller is told: the paths, delta, walls and the file's `map`
        section (absent: the ground's friction itself)."""
        friction = FrictionMap.robot_of(self.spec)
        return CourseMap(self.name, self.paths, self.deviation_m, self.spec.walls, friction)

    def corridor(self) -> shapely.Geometry:
        """Returns the union of every path's delta-corridor (where the vehicle may be)."""
        return shapely.union_all([p.line().buffer(self.deviation_m) for p in self.paths])

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the ground's mu at the given points (the physics'; later zones lie on top
        of earlier ones)."""
        return FrictionMap.ground_of(self.spec).friction_at(x_m, y_m)

    def max_elevation_m(self) -> float:
        """Returns the highest ground on any path."""
        return max(float(p.elevation.z_m.max()) for p in self.paths)

    def with_overrides(
        self, friction: float | None = None, deviation_m: float | None = None
    ) -> Course:
        """Returns this course with the floor friction (all surfaces) or delta replaced."""
        data = self.spec.model_dump()
        if friction is not None:
            data["friction"] = friction
            for zone in data["zones"]:
                zone["friction"] = friction
            if data.get("map") is not None:  # what the robot knows follows; unknowns stay
                for surface in [data["map"], *data["map"]["zones"]]:
                    if surface["friction"] != UNKNOWN:
                        surface["friction"] = friction
        if deviation_m is not None:
            data["deviation_m"] = deviation_m
        source = f"{self.name} (overridden)"
        return build_course(parse_course(data, source=source), source=source)


def build_course(spec: CourseSpec, source: str = "<course>") -> Course:
    """Returns the course geometry for a validated spec, or raises CourseError where the
    ground it builds contradicts a path's height profile."""
    paths = tuple(course_path(p, spec.start_elevation_m) for p in spec.paths)
    course = Course(spec=spec, paths=paths)
    problems = ground_problems(course.paths, course.deviation_m)
    if problems:
        raise CourseError([f"{source}: {p}" for p in problems])
    return course


def load_course(path: str | Path) -> Course:
    """Returns the course in a YAML file, validated, with its geometry."""
    return build_course(load_course_spec(path), source=str(path))
