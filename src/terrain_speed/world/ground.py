"""The raised ground a course builds: ramps and plateaus as convex pieces, and its checks.

Every path's ramps and the plateaus between them become convex pieces of raised ground as
wide as the delta-corridor (`ground_pieces`); the scene extrudes each into a ground mesh.
`ground_problems` checks that the ground built for all paths together gives each path the
height profile its own ramps promise.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import Polygon

from terrain_speed.world.course_path import CoursePath

# Where the vehicle's wheels run: the path and a tyre's track either side of it.
_WHEEL_OFFSETS_M = (-0.21, 0.0, 0.21)
_GROUND_TOLERANCE_M = 0.01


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


def _segment_ends(wp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the segment lengths (N - 1,) and the arc length at each waypoint (N,)."""
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    return seg, np.concatenate([[0.0], np.cumsum(seg)])


def _segment_frame(path: CoursePath, s_m: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Returns the point at arc length s, its segment's unit direction and the segment index."""
    wp = path.waypoints_m
    seg, ends = _segment_ends(wp)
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


def _ramp_pieces(k: int, path: CoursePath, half_w: float) -> list[GroundPiece]:
    """Returns the sloped pieces of path `k`, one per ramp."""
    out = []
    for j, ramp in enumerate(path.ramps):
        p0, u, _ = _segment_frame(path, ramp.at_m)
        p1 = p0 + ramp.run_m * u
        z0 = float(path.elevation.at(ramp.at_m))
        slope = u * math.tan(ramp.angle_rad)
        out.append(GroundPiece(f"ramp_{k}_{j}", k, _strip(p0, p1, half_w), p0, z0, slope))
    return out


def _turn_fill(
    v: np.ndarray, u: np.ndarray, u2: np.ndarray, half_w: float, arc_points: int
) -> np.ndarray | None:
    """Returns the sector that fills the outer side of a turn at `v` from direction `u` to
    `u2` (radius `half_w`, `arc_points` points on its arc), or None at a straight vertex."""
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
    return poly if abs(sweep) > 1e-6 else None


def _plateau_pieces(k: int, path: CoursePath, half_w: float, arc_points: int) -> list[GroundPiece]:
    """Returns the flat raised pieces of path `k`: a strip per segment of each raised
    stretch, and a sector at each turn inside one."""
    flat = np.zeros(2)
    wp = path.waypoints_m
    seg, ends = _segment_ends(wp)
    total = float(ends[-1])
    out: list[GroundPiece] = []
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
                poly = _turn_fill(v, u, u2, half_w, arc_points)
                if poly is not None:
                    out.append(GroundPiece(f"joint_{k}_{j}_{i}", k, poly, v, h, flat))
    return out


def ground_pieces(
    paths: Sequence[CoursePath], half_width_m: float, arc_points: int = 6
) -> list[GroundPiece]:
    """Returns the raised ground of every path: its ramps and the plateaus between them.

    Ramps and plateau strips are as wide as the delta-corridor (`half_width_m` either side);
    at a turn inside a plateau the outer side gets a circular sector (of `arc_points` points),
    so the plateau never reaches back over the path before or after the turn. At the start or
    goal a plateau reaches delta beyond the point.
    """
    out: list[GroundPiece] = []
    for k, path in enumerate(paths):
        out += _ramp_pieces(k, path, half_width_m)
        out += _plateau_pieces(k, path, half_width_m, arc_points)
    return out


def ground_height_m(pieces: list[GroundPiece], x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Returns the height of the built ground at the points: the highest piece over each, or 0."""
    z = np.zeros(np.broadcast(x_m, y_m).shape)
    for piece in pieces:
        inside = shapely.contains_xy(Polygon(piece.footprint_m).buffer(1e-9), x_m, y_m)
        z = np.where(inside, np.maximum(z, piece.height_at(x_m, y_m)), z)
    return z


def _mismatch(
    path: CoursePath, pieces: list[GroundPiece], spacing_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the arc lengths sampled along `path` and where under its wheels the built
    ground differs from its height profile (a boolean per sample)."""
    wp = path.waypoints_m
    seg, ends = _segment_ends(wp)
    s = np.arange(0.0, float(ends[-1]), spacing_m)
    i = np.clip(np.searchsorted(ends, s, side="right") - 1, 0, len(seg) - 1)
    u = (wp[i + 1] - wp[i]) / seg[i, None]
    n = np.stack([-u[:, 1], u[:, 0]], axis=1)
    base = wp[i] + (s - ends[i])[:, None] * u
    expected = path.elevation.at(s)
    bad = np.zeros(len(s), dtype=bool)
    for off in _WHEEL_OFFSETS_M:
        p = base + off * n
        bad |= np.abs(ground_height_m(pieces, p[:, 0], p[:, 1]) - expected) > _GROUND_TOLERANCE_M
    return s, bad


def ground_problems(
    paths: Sequence[CoursePath], half_width_m: float, spacing_m: float = 0.1
) -> list[str]:
    """Returns one line per place where the built ground disagrees with a path's profile:
    a ramp or plateau of one path (or a ramp too close to a sharp turn of its own path)
    raising the ground under stretches where a path expects other heights."""
    pieces = ground_pieces(paths, half_width_m)
    if not pieces:
        return []
    problems = []
    for k, path in enumerate(paths):
        s, bad = _mismatch(path, pieces, spacing_m)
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
