"""The course file format: the YAML schema (a public contract) and its validation.

A course is a set of alternative paths from one start to one goal over a floor of friction
`friction`, with optional friction zones, ramps on straight stretches of each path, and walls
on the boundary of the union of the paths' deviation corridors.

Format (extend it, never break it)::

    name: example
    friction: 0.5            # mu outside any zone (0.001 <= mu <= 1.5)
    deviation_m: 1.0         # delta: how far the vehicle may stray from its path
    walls: true              # walls on the boundary of the union of all paths' corridors
    start_elevation_m: 0.0   # optional: ground height at the start (for descents first)
    paths:
      - name: direct
        waypoints: [[0, 0], [20, 0], [20, 15]]
        ramps: [{at_m: 6.0, length_m: 3.0, angle_rad: 0.4}]
    zones:
      - {friction: 0.05, polygon: [[2, -3], [10, -3], [10, 3], [2, 3]]}
    map:                     # optional: what the robot is told (absent: the ground itself)
      friction: 0.5          # or: unknown
      zones:                 # surfaces the robot can see; friction may be unknown
        - {friction: unknown, polygon: [[2, -3], [10, -3], [10, 3], [2, 3]]}

`at_m` is the arc length (in the x-y plane) where the ramp starts; `length_m` is measured
along the slope, so a ramp covers `length_m * cos(angle_rad)` of the path and rises
`length_m * sin(angle_rad)`. Zones listed later lie on top of earlier ones. `friction` and
`zones` are the ground the physics simulates; `map` is the robot's prior, which may miss a
zone, misstate a friction or leave it `unknown` (`friction_map.FrictionMap`).

The geometry built from a valid file (paths, elevation, raised ground) is `course.Course`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pydantic
import shapely
import yaml
from pydantic import BaseModel, ConfigDict, Field, Strict, field_validator, model_validator
from shapely.geometry import Polygon

from terrain_speed.artifacts import ProblemError
from terrain_speed.world.geometry import segment_lengths

MU_MIN = 0.001
MU_MAX = 1.5
RAMP_ANGLE_MAX_RAD = 1.0  # steeper than ~57 degrees is a wall, not a ramp
# The vehicle must be straight on a ramp: its footprint keeps this far from segment ends.
RAMP_VERTEX_CLEARANCE_M = 0.5
ENDPOINT_TOLERANCE_M = 1e-3

Point = tuple[float, float]
# Numbers must be numbers and flags must be booleans: YAML's `true`, `"yes"` or `"1.0"` where a
# number or flag belongs is a mistake to report, not to coerce (ints are fine as floats).
Num = Annotated[float, Strict()]
Flag = Annotated[bool, Strict()]
XY = tuple[Num, Num]
Friction = Annotated[float, Strict(), Field(ge=MU_MIN, le=MU_MAX, allow_inf_nan=False)]


class CourseError(ProblemError, ValueError):
    """A course file that cannot be used; `problems` holds one line per problem."""


class RampSpec(BaseModel):
    """A ramp on a straight stretch of a path: + climbs, - descends."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    at_m: Num = Field(ge=0.0, allow_inf_nan=False)
    length_m: Num = Field(gt=0.0, le=50.0, allow_inf_nan=False)
    angle_rad: Num = Field(ge=-RAMP_ANGLE_MAX_RAD, le=RAMP_ANGLE_MAX_RAD, allow_inf_nan=False)

    @field_validator("angle_rad")
    @classmethod
    def _nonzero(cls, v: float) -> float:
        if v == 0.0:
            raise ValueError("a ramp needs a nonzero angle (+ climbs, - descends)")
        return v

    @property
    def run_m(self) -> float:
        """Returns the horizontal length the ramp covers along the path."""
        return self.length_m * math.cos(self.angle_rad)

    @property
    def rise_m(self) -> float:
        """Returns the signed height change over the ramp."""
        return self.length_m * math.sin(self.angle_rad)


class PathSpec(BaseModel):
    """One alternative path: waypoints in metres and its ramps."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(min_length=1)
    waypoints: list[XY] = Field(min_length=2)
    ramps: list[RampSpec] = Field(default_factory=list)

    @field_validator("waypoints")
    @classmethod
    def _distinct(cls, pts: list[Point]) -> list[Point]:
        for i, (p, q) in enumerate(zip(pts[:-1], pts[1:], strict=True)):
            if not all(math.isfinite(c) for c in (*p, *q)):
                raise ValueError("waypoints must be finite numbers")
            if math.hypot(q[0] - p[0], q[1] - p[1]) < 1e-6:
                raise ValueError(f"waypoints {i} and {i + 1} repeat the same point {list(p)}")
        return pts


class ZoneSpec(BaseModel):
    """A patch of other friction: a simple polygon in the x-y plane."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    friction: Friction
    polygon: list[XY] = Field(min_length=3)

    @field_validator("polygon")
    @classmethod
    def _valid_polygon(cls, pts: list[Point]) -> list[Point]:
        if not all(math.isfinite(c) for p in pts for c in p):
            raise ValueError("polygon vertices must be finite numbers")
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 1e-9:
            reason = shapely.is_valid_reason(poly)
            raise ValueError(f"not a valid simple polygon with area ({reason})")
        return pts


UNKNOWN = "unknown"  # a map friction the robot is not told
MapFriction = Friction | Literal["unknown"]


class MapZoneSpec(ZoneSpec):
    """A surface on the robot's map: a polygon whose friction may be `unknown`."""

    friction: MapFriction  # type: ignore[assignment]


class MapSpec(BaseModel):
    """The robot's friction map: a floor and surfaces (polygons), each mu or `unknown`."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    friction: MapFriction
    zones: list[MapZoneSpec] = Field(default_factory=list)


class CourseSpec(BaseModel):
    """A course file as validated data (the public YAML contract)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field(min_length=1)
    friction: Friction
    deviation_m: Num = Field(gt=0.0, le=20.0, allow_inf_nan=False)
    walls: Flag = True
    start_elevation_m: Num = Field(default=0.0, ge=0.0, le=20.0, allow_inf_nan=False)
    paths: list[PathSpec] = Field(min_length=1)
    zones: list[ZoneSpec] = Field(default_factory=list)
    map: MapSpec | None = None

    @model_validator(mode="after")
    def _geometry(self) -> CourseSpec:
        problems: list[str] = []
        start, goal = self.paths[0].waypoints[0], self.paths[0].waypoints[-1]
        names: set[str] = set()
        for k, path in enumerate(self.paths):
            if path.name in names:
                problems.append(f"paths.{k}.name: duplicate path name {path.name!r}")
            names.add(path.name)
            if _dist(path.waypoints[0], start) > ENDPOINT_TOLERANCE_M:
                problems.append(
                    f"paths.{k}.waypoints: starts at {list(path.waypoints[0])}, "
                    f"not at the common start {list(start)}"
                )
            if _dist(path.waypoints[-1], goal) > ENDPOINT_TOLERANCE_M:
                problems.append(
                    f"paths.{k}.waypoints: ends at {list(path.waypoints[-1])}, "
                    f"not at the common goal {list(goal)}"
                )
            problems += _ramp_problems(path, k, self.start_elevation_m)
        if problems:
            raise ValueError("; ".join(problems))
        return self


def _dist(p: Point, q: Point) -> float:
    return math.hypot(q[0] - p[0], q[1] - p[1])


def _ramp_problems(path: PathSpec, k: int, start_elevation_m: float) -> list[str]:
    problems = []
    seg_ends = np.concatenate([[0.0], np.cumsum(segment_lengths(path.waypoints))])
    previous_end = -math.inf
    elevation = start_elevation_m
    for j, ramp in enumerate(sorted(path.ramps, key=lambda r: r.at_m)):
        where = f"paths.{k}.ramps.{j}"
        s0, s1 = ramp.at_m, ramp.at_m + ramp.run_m
        if s1 > seg_ends[-1]:
            problems.append(
                f"{where}: runs to {s1:.2f} m, past the end of the path ({seg_ends[-1]:.2f} m)"
            )
            continue
        seg = int(np.searchsorted(seg_ends, s0, side="right") - 1)
        lo, hi = seg_ends[seg], seg_ends[min(seg + 1, len(seg_ends) - 1)]
        if s0 < lo + RAMP_VERTEX_CLEARANCE_M * (seg > 0) or s1 > hi - RAMP_VERTEX_CLEARANCE_M * (
            seg + 1 < len(seg_ends) - 1
        ):
            problems.append(
                f"{where}: spans {s0:.2f}-{s1:.2f} m, which crosses or comes within "
                f"{RAMP_VERTEX_CLEARANCE_M} m of a turn (segment {lo:.2f}-{hi:.2f} m)"
            )
        if s0 < previous_end:
            problems.append(f"{where}: overlaps the ramp before it")
        previous_end = s1
        elevation += ramp.rise_m
        if elevation < -1e-9:
            problems.append(
                f"{where}: takes the ground to {elevation:.2f} m, below 0 "
                f"(raise start_elevation_m or climb first)"
            )
    return problems


def _format_loc(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc) if loc else "(file)"


def parse_course(data: Any, source: str = "<course>") -> CourseSpec:
    """Returns a validated course from parsed YAML, or raises CourseError (one line a problem)."""
    try:
        return CourseSpec.model_validate(data)
    except pydantic.ValidationError as err:
        problems = []
        for e in err.errors():
            msg = e["msg"].removeprefix("Value error, ")
            for part in msg.split("; "):
                if e["loc"]:
                    problems.append(f"{source}: {_format_loc(e['loc'])}: {part}")
                else:  # a whole-course check: the message starts with its own field path
                    problems.append(f"{source}: {part}")
        raise CourseError(problems) from None


def load_course_spec(path: str | Path) -> CourseSpec:
    """Returns the validated course in a YAML file, or raises CourseError."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise CourseError([f"{path}: (file): no such file"]) from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as err:
        raise CourseError([f"{path}: (file): cannot read ({type(err).__name__})"]) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "(file)"
        raise CourseError(
            [f"{path}: {where}: not valid YAML ({getattr(err, 'problem', err)})"]
        ) from None
    if not isinstance(data, dict):
        raise CourseError(
            [f"{path}: (file): expected a mapping of course fields, got {type(data).__name__}"]
        )
    return parse_course(data, source=str(path))
