"""Course files: the YAML schema (a public contract), validation, and derived geometry.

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

`at_m` is the arc length (in the x-y plane) where the ramp starts; `length_m` is measured
along the slope, so a ramp covers `length_m * cos(angle_rad)` of the path and rises
`length_m * sin(angle_rad)`. Zones listed later lie on top of earlier ones.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import pydantic
import shapely
import yaml
from pydantic import BaseModel, ConfigDict, Field, Strict, field_validator, model_validator
from shapely.geometry import LineString, Polygon

from terrain_speed.artifacts import ProblemError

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
    seg_ends = np.concatenate([[0.0], np.cumsum(_segment_lengths(path.waypoints))])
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


def _segment_lengths(waypoints: list[Point]) -> np.ndarray:
    pts = np.asarray(waypoints, dtype=float)
    return np.linalg.norm(np.diff(pts, axis=0), axis=1)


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
        return float(_segment_lengths(self.waypoints_m.tolist()).sum())

    def line(self) -> LineString:
        """Returns the path as a shapely LineString."""
        return LineString(self.waypoints_m)


@dataclasses.dataclass(frozen=True)
class Course:
    """A validated course with its geometry: paths, friction map, elevation, corridors."""

    spec: CourseSpec
    paths: tuple[CoursePath, ...]  # in file order; `by_priority` ranks them

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def deviation_m(self) -> float:
        return self.spec.deviation_m

    @property
    def start_m(self) -> np.ndarray:
        return self.paths[0].waypoints_m[0]

    @property
    def goal_m(self) -> np.ndarray:
        return self.paths[0].waypoints_m[-1]

    def by_priority(self) -> list[int]:
        """Returns path indices, shortest first (the paper's cost: distance)."""
        return sorted(range(len(self.paths)), key=lambda i: (self.paths[i].length_m, i))

    def corridor(self) -> shapely.Geometry:
        """Returns the union of every path's delta-corridor (where the vehicle may be)."""
        return shapely.union_all([p.line().buffer(self.deviation_m) for p in self.paths])

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns mu at the given points (later zones lie on top of earlier ones)."""
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        mu = np.full(np.broadcast(x, y).shape, self.spec.friction)
        for zone in self.spec.zones:
            inside = shapely.contains_xy(Polygon(zone.polygon), x, y)
            mu = np.where(inside, zone.friction, mu)
        return mu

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
        if deviation_m is not None:
            data["deviation_m"] = deviation_m
        source = f"{self.name} (overridden)"
        return build_course(parse_course(data, source=source), source=source)


def elevation_profile(path: PathSpec, start_elevation_m: float) -> ElevationProfile:
    """Returns the ground height along `path`: flat stretches joined by its ramps."""
    total = float(_segment_lengths(path.waypoints).sum())
    s, z = [0.0], [start_elevation_m]
    for ramp in sorted(path.ramps, key=lambda r: r.at_m):
        s += [ramp.at_m, ramp.at_m + ramp.run_m]
        z += [z[-1], z[-1] + ramp.rise_m]
    s.append(total)
    z.append(z[-1])
    return ElevationProfile(np.asarray(s), np.asarray(z))


@dataclasses.dataclass(frozen=True)
class GroundPiece:
    """A convex patch of raised ground (a ramp, a plateau strip or a plateau's turn).

    Its top is the plane z = z_m + slope . (p - origin_m) over the convex `footprint_m`; the
    scene extrudes it down below the floor. Pieces may overlap only where they agree.
    """

    name: str
    path: int  # index of the path whose ramp or plateau this is
    footprint_m: np.ndarray  # (M, 2) convex polygon, counter-clockwise
    origin_m: np.ndarray  # (2,)
    z_m: float
    slope: np.ndarray  # (2,) dz/dx, dz/dy

    def height_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the top's height at the given points (inside the footprint or not)."""
        return (
            self.z_m
            + self.slope[0] * (x_m - self.origin_m[0])
            + self.slope[1] * (y_m - self.origin_m[1])
        )


def _segment_frame(path: CoursePath, s_m: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Returns the point at arc length s, its segment's unit direction and the segment index."""
    wp = path.waypoints_m
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    ends = np.concatenate([[0.0], np.cumsum(seg)])
    i = int(np.clip(np.searchsorted(ends, s_m, side="right") - 1, 0, len(seg) - 1))
    u = (wp[i + 1] - wp[i]) / seg[i]
    return wp[i] + (s_m - ends[i]) * u, u, i


def _strip(a: np.ndarray, b: np.ndarray, half_w: float) -> np.ndarray:
    """Returns the CCW rectangle of half-width `half_w` around the segment a-b."""
    u = (b - a) / np.linalg.norm(b - a)
    n = np.array([-u[1], u[0]])
    return np.array([a - half_w * n, b - half_w * n, b + half_w * n, a + half_w * n])


def _raised_stretches(path: CoursePath) -> list[tuple[float, float, float]]:
    """Returns (s_start, s_end, height) of every flat stretch above the floor."""
    s, z = path.elevation.s_m, path.elevation.z_m
    return [
        (float(s[a]), float(s[a + 1]), float(z[a]))
        for a in range(len(s) - 1)
        if abs(z[a + 1] - z[a]) < 1e-12 and z[a] > 1e-9 and s[a + 1] > s[a]
    ]


def ground_pieces(course: Course, arc_points: int = 6) -> list[GroundPiece]:
    """Returns the raised ground of every path: its ramps and the plateaus between them.

    Ramps and plateau strips are as wide as the delta-corridor; at a turn inside a plateau the
    outer side gets a circular sector (of `arc_points` points), so the plateau never reaches
    back over the path before or after the turn. At the start or goal a plateau reaches delta
    beyond the point.
    """
    half_w = course.deviation_m
    flat = np.zeros(2)
    out: list[GroundPiece] = []
    for k, path in enumerate(course.paths):
        for j, ramp in enumerate(path.ramps):
            p0, u, _ = _segment_frame(path, ramp.at_m)
            p1 = p0 + ramp.run_m * u
            z0 = float(path.elevation.at(ramp.at_m))
            slope = u * math.tan(ramp.angle_rad)
            out.append(GroundPiece(f"ramp_{k}_{j}", k, _strip(p0, p1, half_w), p0, z0, slope))
        wp = path.waypoints_m
        seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(seg)])
        total = float(ends[-1])
        for j, (sa, sb, h) in enumerate(_raised_stretches(path)):
            for i in range(len(seg)):
                lo, hi = max(sa, ends[i]), min(sb, ends[i + 1])
                if hi <= lo:
                    continue
                u = (wp[i + 1] - wp[i]) / seg[i]
                a = wp[i] + (lo - ends[i]) * u - (half_w if lo <= 1e-9 else 0.0) * u
                b = wp[i] + (hi - ends[i]) * u + (half_w if hi >= total - 1e-9 else 0.0) * u
                out.append(GroundPiece(f"raised_{k}_{j}_{i}", k, _strip(a, b, half_w), a, h, flat))
                # An interior vertex: fill the outer side of the turn. (Not the goal: a plateau
                # to the goal ends at the segment sum, which may exceed the cumulative sum by
                # an ulp on a path of many short segments.)
                if i + 1 < len(seg) and sa < ends[i + 1] < sb:
                    v, u2 = wp[i + 1], (wp[i + 2] - wp[i + 1]) / seg[i + 1]
                    left = u[0] * u2[1] - u[1] * u2[0] > 0  # a left turn: the outer side is right
                    n1 = np.array([u[1], -u[0]]) if left else np.array([-u[1], u[0]])
                    n2 = np.array([u2[1], -u2[0]]) if left else np.array([-u2[1], u2[0]])
                    a1, a2 = math.atan2(n1[1], n1[0]), math.atan2(n2[1], n2[0])
                    sweep = (a2 - a1 + math.pi) % (2 * math.pi) - math.pi
                    arc = [
                        v + half_w * np.array([math.cos(a1 + t * sweep), math.sin(a1 + t * sweep)])
                        for t in np.linspace(0.0, 1.0, arc_points)
                    ]
                    poly = np.array([v, *arc]) if sweep > 0 else np.array([v, *arc[::-1]])
                    if abs(sweep) > 1e-6:
                        out.append(GroundPiece(f"joint_{k}_{j}_{i}", k, poly, v, h, flat))
    return out


def ground_height_m(pieces: list[GroundPiece], x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Returns the height of the built ground at the points: the highest piece over each, or 0."""
    z = np.zeros(np.broadcast(x_m, y_m).shape)
    for piece in pieces:
        inside = shapely.contains_xy(Polygon(piece.footprint_m).buffer(1e-9), x_m, y_m)
        z = np.where(inside, np.maximum(z, piece.height_at(x_m, y_m)), z)
    return z


# Where the vehicle's wheels run: the path and a tyre's track either side of it.
_WHEEL_OFFSETS_M = (-0.21, 0.0, 0.21)
_GROUND_TOLERANCE_M = 0.01


def ground_problems(course: Course, spacing_m: float = 0.1) -> list[str]:
    """Returns one line per place where the built ground disagrees with a path's profile:
    a ramp or plateau of one path (or a ramp too close to a sharp turn of its own path)
    raising the ground under stretches where a path expects other heights."""
    pieces = ground_pieces(course)
    if not pieces:
        return []
    problems = []
    for k, path in enumerate(course.paths):
        wp = path.waypoints_m
        seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(seg)])
        s = np.arange(0.0, float(ends[-1]), spacing_m)
        i = np.clip(np.searchsorted(ends, s, side="right") - 1, 0, len(seg) - 1)
        u = (wp[i + 1] - wp[i]) / seg[i, None]
        n = np.stack([-u[:, 1], u[:, 0]], axis=1)
        base = wp[i] + (s - ends[i])[:, None] * u
        expected = path.elevation.at(s)
        bad = np.zeros(len(s), dtype=bool)
        for off in _WHEEL_OFFSETS_M:
            p = base + off * n
            bad |= (
                np.abs(ground_height_m(pieces, p[:, 0], p[:, 1]) - expected) > _GROUND_TOLERANCE_M
            )
        if bad.any():
            first = int(np.argmax(bad))
            last = first + int(np.argmin(bad[first:])) if not bad[first:].all() else len(s)
            problems.append(
                f"paths.{k}: from {s[first]:.1f} m to {s[min(last, len(s) - 1)]:.1f} m the ground "
                f"built for the course's ramps and plateaus does not match this path's height "
                f"profile (a ramp or plateau overlaps it: keep ramps further from turns and "
                f"other paths, or give shared stretches the same ramps)"
            )
    return problems


def build_course(spec: CourseSpec, source: str = "<course>") -> Course:
    """Returns the course geometry for a validated spec, or raises CourseError where the
    ground it builds contradicts a path's height profile."""
    paths = tuple(
        CoursePath(
            name=p.name,
            waypoints_m=np.asarray(p.waypoints, dtype=float),
            ramps=tuple(sorted(p.ramps, key=lambda r: r.at_m)),
            elevation=elevation_profile(p, spec.start_elevation_m),
        )
        for p in spec.paths
    )
    course = Course(spec=spec, paths=paths)
    problems = ground_problems(course)
    if problems:
        raise CourseError([f"{source}: {p}" for p in problems])
    return course


def load_course(path: str | Path) -> Course:
    """Returns the course in a YAML file, validated, with its geometry."""
    return build_course(load_course_spec(path), source=str(path))
