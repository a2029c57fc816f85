"""Random draws of a course's parts: frictions, turns, the main path, detours, zone shapes.

Each draw takes the generator `rng` and the ranges `p` (`course_profiles.CourseGenParams`);
a draw that breaks a constraint raises `course_elements.Reject` and the course is drawn again.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString, Polygon

from terrain_speed.studies.course_elements import Reject
from terrain_speed.studies.course_profiles import CourseGenParams


def log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """Returns a draw from [lo, hi) uniform in log space."""
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def draw_mu(rng: np.random.Generator, p: CourseGenParams) -> float:
    """Returns a floor or zone friction (a few below the trained range)."""
    if rng.random() < p.low_mu_share:
        return round(log_uniform(rng, 0.004, 0.009), 4)
    return round(log_uniform(rng, *p.mu_range), 4)


def _draw_turn(rng: np.random.Generator, p: CourseGenParams) -> float:
    if rng.random() < p.sharp_turn_share:
        mag = rng.uniform(math.radians(120.0), p.turn_max_rad)
    else:
        mag = rng.uniform(0.0, math.radians(120.0))
    return float(mag if rng.random() < 0.5 else -mag)


def turn_angles(pts: np.ndarray) -> np.ndarray:
    """Returns the turn at each interior vertex of a polyline (rad, magnitude)."""
    d = np.diff(pts, axis=0)
    h = np.arctan2(d[:, 1], d[:, 0])
    return np.abs((np.diff(h) + math.pi) % (2 * math.pi) - math.pi)


def check_polyline(pts: np.ndarray, p: CourseGenParams, min_segment_m: float) -> None:
    """Rejects a path with a short segment, too much length, too sharp a turn or a crossing."""
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if seg.min() < min_segment_m or seg.sum() > p.max_path_length_m:
        raise Reject("segment too short or path too long")
    if len(pts) > 2 and turn_angles(pts).max() > p.turn_max_rad:
        raise Reject("turn too sharp")
    if not LineString(pts).is_simple:
        raise Reject("path crosses itself")


def main_path(rng: np.random.Generator, p: CourseGenParams) -> np.ndarray:
    """Returns the main path's waypoints: straights joined by turns, from the origin."""
    n = int(rng.integers(p.segments[0], p.segments[1] + 1))
    heading = rng.uniform(-math.pi, math.pi)
    pts = [np.zeros(2)]
    for k in range(n):
        if k > 0:
            heading += _draw_turn(rng, p)
        length = rng.uniform(*p.segment_length_m)
        pts.append(pts[-1] + length * np.array([math.cos(heading), math.sin(heading)]))
    return np.round(np.asarray(pts), 3)


def alternative_path(
    rng: np.random.Generator, main: np.ndarray, delta_m: float, p: CourseGenParams
) -> np.ndarray:
    """Returns a detour from the main path's start to its goal through 1-3 offset points."""
    start, goal = main[0], main[-1]
    chord = goal - start
    span = float(np.linalg.norm(chord))
    if span < 3.0:
        raise Reject("start and goal too close for a detour")
    u = chord / span
    n = np.array([-u[1], u[0]])
    k = int(rng.integers(1, 4))
    ts = np.sort(rng.uniform(-0.15, 1.15, size=k))
    side = 1.0 if rng.random() < 0.5 else -1.0
    # Offset from the chord at least two corridors plus a margin, so a detour is a real choice.
    offsets = side * rng.uniform(2.0 * delta_m + 1.5, 2.0 * delta_m + 12.0, size=k)
    mids = [start + t * chord + o * n for t, o in zip(ts, offsets, strict=True)]
    pts = np.round(np.asarray([start, *mids, goal]), 3)
    if LineString(pts).hausdorff_distance(LineString(main)) < 2.0 * delta_m + 1.0:
        raise Reject("detour too close to the main path")
    return pts


def zone_polygon(rng: np.random.Generator, centre: np.ndarray, p: CourseGenParams) -> Polygon:
    """Returns a friction zone's shape around `centre`: a rotated rectangle or a star."""
    size = rng.uniform(*p.zone_size_m)
    kind = rng.random()
    if kind < 0.5:  # a rotated rectangle
        w, h = size, rng.uniform(0.3, 1.0) * size
        a = rng.uniform(0.0, math.pi)
        c, s = math.cos(a), math.sin(a)
        corners = [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]
        return Polygon([(centre[0] + c * x - s * y, centre[1] + s * x + c * y) for x, y in corners])
    # A star-shaped polygon: vertices at sorted angles, random radii (convex or not).
    m = int(rng.integers(3, 9))
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, size=m))
    radii = rng.uniform(0.3, 0.5, size=m) * size if kind < 0.8 else np.full(m, 0.5 * size)
    return Polygon(
        np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])
    )
