"""Random course files for safety campaigns: turns, straights, ramps, friction zones, walls.

Courses are drawn from the whole space the course format allows, bounded by what the vehicle
can physically attempt: turns up to 172 degrees (past the 165 degrees the paper trained on),
ramps from 0.1 to 0.9 rad and 0.5 to 4.5 m (past the paper's 0.4-0.6 rad and 0.5-3 m grid,
section V-C-1), so some climbs are too steep or too slippery to cross at any speed and some
descents flip the vehicle at any speed, and friction from 0.009 to 1.0 (a few down to 0.004)
on the floor and in zones. A course is valid when `course.load_course` accepts it and its
geometry is consistent:

- ramps keep `deviation_m + 0.5` m from every turn: the scene joins raised ground at a vertex
  with a disc of radius `deviation_m`, which would otherwise cover the end of the ramp;
- no ground element (ramp, raised or floor stretch, `deviation_m` either side of a path)
  overlaps another at a different height, so alternatives never cut through each other's ramps;
- every path ends at the start height when there are alternatives (they share the goal);
- friction is uniform over each ramp and raised stretch, because the scene gives such a geom
  the friction at its centre (`scene._add_ramps`), and the sensed map must match the physics.

Each course `i` of a seed is drawn from its own generator `default_rng([seed, i])`, so course 7
is the same file whatever `n` is.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import yaml
from shapely.geometry import LineString, Point, Polygon

from terrain_speed.artifacts import write_atomic
from terrain_speed.world.course import (
    MU_MAX,
    MU_MIN,
    RAMP_ANGLE_MAX_RAD,
    CourseError,
    parse_course,
)
from terrain_speed.world.geometry import arc_points

MANIFEST_NAME = "manifest.json"
_Z_TOL_M = 1e-6


@dataclasses.dataclass(frozen=True)
class CourseGenParams:
    """Ranges random courses are drawn from (lengths in metres, angles in radians)."""

    segments: tuple[int, int] = (2, 6)  # straight segments of the main path
    segment_length_m: tuple[float, float] = (3.0, 14.0)
    turn_max_rad: float = math.radians(172.0)
    sharp_turn_share: float = 0.1  # turns drawn from 120-172 degrees (else 0-120)
    mu_range: tuple[float, float] = (0.009, 1.0)  # log-uniform
    low_mu_share: float = 0.04  # floors/zones drawn from [0.004, 0.009): below the trained range
    walls_share: float = 0.5
    deviation_walls_m: tuple[float, float] = (0.6, 2.0)  # the paper's walls stand at 1 m
    deviation_open_m: tuple[float, float] = (0.5, 4.0)
    raised_start_share: float = 0.15  # courses that start on raised ground (descents first)
    ramp_chance: float = 0.6  # chance of a ramp at each free stretch of a segment
    ramp_redraws: int = 8  # tries at a path's ramps before it goes without
    ramp_length_m: tuple[float, float] = (0.5, 4.5)  # along the slope
    ramp_angle_rad: tuple[float, float] = (0.1, 0.9)
    max_elevation_m: float = 2.5
    run_up_m: float = 1.5  # flat ground before a ramp on the first segment
    run_out_m: float = 1.0  # flat ground after a ramp on the last segment
    alternatives: tuple[int, int] = (0, 2)
    zones: tuple[int, int] = (0, 4)
    ramp_surface_share: float = 0.4  # ramps given their own surface (a zone over the ramp)
    ramp_surface_mu: tuple[float, float] = (0.05, 1.0)  # log-uniform
    zone_size_m: tuple[float, float] = (1.5, 12.0)
    max_path_length_m: float = 90.0
    max_tries: int = 400
    # Corners rounded by arcs of a radius drawn from this range (0, 0: sharp corners), sampled
    # every `arc_step_m`: the dense, smooth waypoints a path planner hands a controller.
    corner_radius_m: tuple[float, float] = (0.0, 0.0)
    arc_step_m: float = 0.2


# Named parameter sets for `terrain-speed courses random --profile`. "wide" reaches further
# into what the course format allows (to find failures the default draw does not): mu from
# 0.004 (10 % of surfaces below the trained 0.009), ramps 0.15-8 m at 0.05-1.0 rad, corridors
# of 0.3-6 m, a quarter of the turns sharp, up to 7 zones of 0.8-15 m.
PROFILES: dict[str, CourseGenParams] = {
    "default": CourseGenParams(),
    "wide": CourseGenParams(
        segments=(2, 7),
        mu_range=(0.004, 1.0),
        low_mu_share=0.1,
        sharp_turn_share=0.25,
        deviation_walls_m=(0.5, 3.0),
        deviation_open_m=(0.3, 6.0),
        raised_start_share=0.3,
        ramp_chance=0.7,
        ramp_length_m=(0.15, 8.0),
        ramp_angle_rad=(0.05, RAMP_ANGLE_MAX_RAD),
        max_elevation_m=4.0,
        zones=(0, 7),
        ramp_surface_share=0.5,
        ramp_surface_mu=(0.02, 1.0),
        zone_size_m=(0.8, 15.0),
    ),
    # "full" spans every range the course format allows, the trained or not: mu 0.001-1.5
    # (5 % of surfaces in 0.004-0.009), corridors of 0.4-8 m walled and 0.2-20 m open, straights
    # up to 60 m, ramps 0.15-50 m at 0.05-1.0 rad up to 20 m high, up to 10 zones of 0.5-30 m,
    # paths up to 300 m. Most of it lies outside what any trial drove.
    "full": CourseGenParams(
        segments=(2, 8),
        segment_length_m=(3.0, 60.0),
        mu_range=(MU_MIN, MU_MAX),
        low_mu_share=0.05,
        sharp_turn_share=0.3,
        deviation_walls_m=(0.4, 8.0),
        deviation_open_m=(0.2, 20.0),
        raised_start_share=0.3,
        ramp_chance=0.7,
        ramp_length_m=(0.15, 50.0),
        ramp_angle_rad=(0.05, RAMP_ANGLE_MAX_RAD),
        max_elevation_m=20.0,
        zones=(0, 10),
        ramp_surface_share=0.5,
        ramp_surface_mu=(0.01, MU_MAX),
        zone_size_m=(0.5, 30.0),
        max_path_length_m=300.0,
    ),
    # "smooth" is the default draw with every corner rounded by an arc of 0.5-8 m radius
    # (as far as the straights and the ramps' clearance allow), waypoints every 0.2 m on it.
    "smooth": CourseGenParams(corner_radius_m=(0.5, 8.0)),
}


class _Reject(Exception):
    """A draw that breaks a constraint; the generator draws again."""


@dataclasses.dataclass(frozen=True)
class _Element:
    """A piece of ground the scene builds (or floor the vehicle drives on), for overlap checks."""

    path: int
    order: int  # position along its path: consecutive pieces meet by design
    shape: shapely.Geometry
    z_lo_m: float
    z_hi_m: float
    sloped: bool


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _draw_mu(rng: np.random.Generator, p: CourseGenParams) -> float:
    if rng.random() < p.low_mu_share:
        return round(_log_uniform(rng, 0.004, 0.009), 4)
    return round(_log_uniform(rng, *p.mu_range), 4)


def _draw_turn(rng: np.random.Generator, p: CourseGenParams) -> float:
    if rng.random() < p.sharp_turn_share:
        mag = rng.uniform(math.radians(120.0), p.turn_max_rad)
    else:
        mag = rng.uniform(0.0, math.radians(120.0))
    return float(mag if rng.random() < 0.5 else -mag)


def _turn_angles(pts: np.ndarray) -> np.ndarray:
    d = np.diff(pts, axis=0)
    h = np.arctan2(d[:, 1], d[:, 0])
    return np.abs((np.diff(h) + math.pi) % (2 * math.pi) - math.pi)


def _check_polyline(pts: np.ndarray, p: CourseGenParams, min_segment_m: float) -> None:
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if seg.min() < min_segment_m or seg.sum() > p.max_path_length_m:
        raise _Reject("segment too short or path too long")
    if len(pts) > 2 and _turn_angles(pts).max() > p.turn_max_rad:
        raise _Reject("turn too sharp")
    if not LineString(pts).is_simple:
        raise _Reject("path crosses itself")


def _main_path(rng: np.random.Generator, p: CourseGenParams) -> np.ndarray:
    n = int(rng.integers(p.segments[0], p.segments[1] + 1))
    heading = rng.uniform(-math.pi, math.pi)
    pts = [np.zeros(2)]
    for k in range(n):
        if k > 0:
            heading += _draw_turn(rng, p)
        length = rng.uniform(*p.segment_length_m)
        pts.append(pts[-1] + length * np.array([math.cos(heading), math.sin(heading)]))
    return np.round(np.asarray(pts), 3)


def _alternative_path(
    rng: np.random.Generator, main: np.ndarray, delta_m: float, p: CourseGenParams
) -> np.ndarray:
    """Returns a detour from the main path's start to its goal through 1-3 offset points."""
    start, goal = main[0], main[-1]
    chord = goal - start
    span = float(np.linalg.norm(chord))
    if span < 3.0:
        raise _Reject("start and goal too close for a detour")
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
        raise _Reject("detour too close to the main path")
    return pts


def _segment_ends(pts: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def _ramps_for(
    rng: np.random.Generator,
    pts: np.ndarray,
    delta_m: float,
    start_z_m: float,
    must_return: bool,
    p: CourseGenParams,
) -> list[dict[str, float]]:
    """Returns ramps on the straights of `pts` (up and down, back to the start height if asked)."""
    ends = _segment_ends(pts)
    nseg = len(pts) - 1
    clearance = delta_m + 0.5  # see the module docstring: the vertex disc has radius delta
    ramps: list[dict[str, float]] = []
    z = start_z_m
    base_count = 0  # ramps placed up to the last time the path was back at the start height
    for i in range(nseg):
        lo = ends[i] + (p.run_up_m if i == 0 else clearance)
        hi = ends[i + 1] - (p.run_out_m if i == nseg - 1 else clearance)
        pos = lo
        while pos < hi and rng.random() < p.ramp_chance:
            away = abs(z - start_z_m) > _Z_TOL_M
            if away and rng.random() < 0.85:
                # Head back to the start height with one ramp, steep enough to fit the room.
                rise = start_z_m - z
                room = hi - pos - 0.3
                if room <= 0.0:
                    break
                steepest = p.ramp_angle_rad[1]
                flattest = max(p.ramp_angle_rad[0], math.atan(abs(rise) / room))
                if flattest > steepest:
                    break
                angle = rng.uniform(flattest, steepest)
                length = abs(rise) / math.sin(angle)
                angle = math.copysign(angle, rise)
            else:
                length = round(rng.uniform(*p.ramp_length_m), 3)
                angle = round(rng.uniform(*p.ramp_angle_rad), 3)
                rise = length * math.sin(angle)
                can_up = z + rise <= p.max_elevation_m
                can_down = z - rise >= 0.0
                if not (can_up or can_down):
                    break
                if not can_up or (can_down and rng.random() < 0.5):
                    angle = -angle
            if length > 50.0 or abs(angle) > RAMP_ANGLE_MAX_RAD:
                break
            run = length * math.cos(angle)
            at = round(pos + rng.uniform(0.3, 2.0), 3)
            if at + run > hi:
                if away:
                    at = round(pos + 0.3, 3)
                if at + run > hi:
                    break
            ramps.append({"at_m": float(at), "length_m": float(length), "angle_rad": float(angle)})
            z += length * math.sin(angle)
            if abs(z - start_z_m) <= _Z_TOL_M:
                base_count = len(ramps)
            pos = at + run + rng.uniform(0.5, 4.0)  # a flat top or gap before the next ramp
    if must_return and abs(z - start_z_m) > _Z_TOL_M:
        ramps = ramps[:base_count]  # drop the unfinished climb or descent
    return ramps


def _elevation_knots(
    pts: np.ndarray, ramps: list[dict[str, float]], start_z_m: float
) -> tuple[list[float], list[float]]:
    s, z = [0.0], [start_z_m]
    for r in ramps:
        s += [r["at_m"], r["at_m"] + r["length_m"] * math.cos(r["angle_rad"])]
        z += [z[-1], z[-1] + r["length_m"] * math.sin(r["angle_rad"])]
    s.append(float(_segment_ends(pts)[-1]))
    z.append(z[-1])
    return s, z


def _rect(a: np.ndarray, b: np.ndarray, half_width_m: float) -> Polygon:
    u = (b - a) / np.linalg.norm(b - a)
    n = np.array([-u[1], u[0]]) * half_width_m
    return Polygon([a - n, b - n, b + n, a + n])


def _elements(
    k: int, pts: np.ndarray, ramps: list[dict[str, float]], delta_m: float, start_z_m: float
) -> list[_Element]:
    """Returns the ground pieces of path `k` in order: straight pieces and vertex discs."""
    ends = _segment_ends(pts)
    total = float(ends[-1])
    ks, kz = _elevation_knots(pts, ramps, start_z_m)
    cuts = sorted(set(ks) | set(ends.tolist()))
    out: list[_Element] = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b - a < 1e-9:
            continue
        i = int(np.clip(np.searchsorted(ends, 0.5 * (a + b), side="right") - 1, 0, len(pts) - 2))
        u = (pts[i + 1] - pts[i]) / (ends[i + 1] - ends[i])
        pa = pts[i] + (a - ends[i]) * u - (delta_m * u if a <= 1e-9 else 0.0)
        pb = pts[i] + (b - ends[i]) * u + (delta_m * u if b >= total - 1e-9 else 0.0)
        za, zb = float(np.interp(a, ks, kz)), float(np.interp(b, ks, kz))
        out.append(
            _Element(
                k, len(out), _rect(pa, pb, delta_m), min(za, zb), max(za, zb), abs(zb - za) > 0
            )
        )
        if 0 < i + 1 < len(pts) - 1 and abs(b - ends[i + 1]) < 1e-9:
            zv = float(np.interp(b, ks, kz))
            disc = Point(pts[i + 1]).buffer(delta_m, quad_segs=16)
            out.append(_Element(k, len(out), disc, zv, zv, False))
    return out


def _check_heights(elements: list[_Element]) -> None:
    """Rejects ground pieces that overlap at different heights (unless they meet by design)."""
    tree = shapely.STRtree([e.shape for e in elements])
    for i, j in zip(*tree.query([e.shape for e in elements], predicate="intersects"), strict=True):
        if j <= i:
            continue
        e, f = elements[i], elements[j]
        if e.path == f.path and abs(e.order - f.order) == 1:
            continue
        same = not e.sloped and not f.sloped and abs(e.z_lo_m - f.z_lo_m) < _Z_TOL_M
        if not same and e.shape.intersection(f.shape).area > 1e-6:
            raise _Reject("ground pieces overlap at different heights")


def _zone_polygon(rng: np.random.Generator, centre: np.ndarray, p: CourseGenParams) -> Polygon:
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


def _keeps_friction_uniform(zone: Polygon, elements: list[_Element]) -> bool:
    """Returns True if `zone` covers each ramp or raised piece wholly or not at all.

    Later zones lie on top, so a zone that passes this keeps every such piece uniform.
    Slivers under 1 cm (rounded coordinates) are ignored: no wheel sees them.
    """
    grown = zone.buffer(0.01, join_style="mitre")
    for e in elements:
        if e.z_hi_m <= _Z_TOL_M:
            continue  # floor pieces take the friction map point by point
        if zone.intersects(e.shape.buffer(-0.01)) and not grown.covers(e.shape):
            return False
    return True


def _with_ramps(
    rng: np.random.Generator,
    k: int,
    pts: np.ndarray,
    earlier: list[_Element],
    delta_m: float,
    start_z_m: float,
    must_return: bool,
    p: CourseGenParams,
) -> tuple[list[dict[str, float]], list[_Element]]:
    """Returns ramps for path `k` that clash with no earlier ground (none if every draw does)."""
    ramps: list[dict[str, float]] = []
    own = _elements(k, pts, ramps, delta_m, start_z_m)
    _check_heights(earlier + own)  # the bare path must fit, or the path is no good
    for _attempt in range(p.ramp_redraws):
        draw = _ramps_for(rng, pts, delta_m, start_z_m, must_return, p)
        candidate = _elements(k, pts, draw, delta_m, start_z_m)
        try:
            _check_heights(earlier + candidate)
        except _Reject:
            continue
        ramps, own = draw, candidate
        if draw:
            break
    return ramps, own


def _rounded(
    rng: np.random.Generator,
    pts: np.ndarray,
    ramps: list[dict[str, float]],
    delta_m: float,
    p: CourseGenParams,
) -> tuple[np.ndarray, list[dict[str, float]]]:
    """Returns the polyline with each corner rounded by an arc and its ramps moved along.

    The arc's tangent length r tan(theta / 2) takes at most half of each straight and keeps
    `delta_m + 0.5` m from the ramps on it (the module docstring's clearance, now from the
    arc's ends, with 1 cm to spare for the rounding); a corner with less room than 5 cm stays
    sharp. The arcs are shorter than the corners they replace, so each ramp's `at_m` is its
    start point measured along the rounded path (it lies on a straight the arcs keep).
    """
    ends = _segment_ends(pts)
    clearance = delta_m + 0.5 + 0.01
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        u_in = (pts[i] - pts[i - 1]) / (ends[i] - ends[i - 1])
        u_out = (pts[i + 1] - pts[i]) / (ends[i + 1] - ends[i])
        turn = math.atan2(u_in[0] * u_out[1] - u_in[1] * u_out[0], float(u_in @ u_out))
        room = 0.5 * min(ends[i] - ends[i - 1], ends[i + 1] - ends[i])
        for r in ramps:
            s0, s1 = r["at_m"], r["at_m"] + r["length_m"] * math.cos(r["angle_rad"])
            if ends[i - 1] <= s0 and s1 <= ends[i]:
                room = min(room, ends[i] - s1 - clearance)
            elif ends[i] <= s0 and s1 <= ends[i + 1]:
                room = min(room, s0 - ends[i] - clearance)
        radius = rng.uniform(*p.corner_radius_m)
        tangent = min(radius * math.tan(0.5 * abs(turn)), room)
        if abs(turn) < 1e-3 or tangent < 0.05:
            out.append(pts[i])
            continue
        radius = tangent / math.tan(0.5 * abs(turn))
        out.extend(arc_points(pts[i] - tangent * u_in, u_in, turn, radius, p.arc_step_m))
    out.append(pts[-1])
    rounded = np.round(np.asarray(out), 3)
    rounded = rounded[
        np.concatenate([[True], np.linalg.norm(np.diff(rounded, axis=0), axis=1) > 1e-3])
    ]
    old_line, new_line = LineString(pts), LineString(rounded)
    moved = [
        {**r, "at_m": round(float(new_line.project(old_line.interpolate(r["at_m"]))), 4)}
        for r in ramps
    ]
    return rounded, moved


def _draw(rng: np.random.Generator, name: str, p: CourseGenParams) -> dict[str, Any]:
    walls = bool(rng.random() < p.walls_share)
    delta = round(rng.uniform(*(p.deviation_walls_m if walls else p.deviation_open_m)), 2)
    start_z = round(rng.uniform(0.3, 1.5), 2) if rng.random() < p.raised_start_share else 0.0
    n_alternatives = int(rng.integers(p.alternatives[0], p.alternatives[1] + 1))
    must_return = n_alternatives > 0 or rng.random() < 0.7
    main = _main_path(rng, p)
    _check_polyline(main, p, min_segment_m=p.segment_length_m[0])
    ramps, elements = _with_ramps(rng, 0, main, [], delta, start_z, must_return, p)
    polylines = [main]
    paths: list[dict[str, Any]] = [{"name": "main", "waypoints": main.tolist(), "ramps": ramps}]
    for _ in range(n_alternatives):
        k = len(paths)
        for _attempt in range(20):
            try:
                alt = _alternative_path(rng, main, delta, p)
                _check_polyline(alt, p, min_segment_m=2.0)
                ramps, own = _with_ramps(rng, k, alt, elements, delta, start_z, must_return, p)
            except _Reject:
                continue
            polylines.append(alt)
            paths.append({"name": f"detour_{k}", "waypoints": alt.tolist(), "ramps": ramps})
            elements += own
            break
    if start_z > 0.0 and all(not path["ramps"] for path in paths):
        start_z = 0.0  # nothing descends: a raised start would only be a raised floor
        elements = [e for k, pts in enumerate(polylines) for e in _elements(k, pts, [], delta, 0.0)]
    if p.corner_radius_m[1] > 0.0:
        for k, path in enumerate(paths):
            polylines[k], path["ramps"] = _rounded(rng, polylines[k], path["ramps"], delta, p)
            path["waypoints"] = polylines[k].tolist()
        elements = [
            e
            for k, (pts, path) in enumerate(zip(polylines, paths, strict=True))
            for e in _elements(k, pts, path["ramps"], delta, start_z)
        ]
        _check_heights(elements)
    data: dict[str, Any] = {
        "name": name,
        "friction": _draw_mu(rng, p),
        "deviation_m": delta,
        "walls": walls,
        "start_elevation_m": start_z,
        "paths": paths,
        "zones": [],
    }
    for e in elements:
        # Built ramps are often of another material than the ground around them.
        if e.sloped and rng.random() < p.ramp_surface_share:
            # The ramp's rectangle, widened sideways only: its ends meet the ground before and
            # after it edge to edge, so the zone covers the ramp and nothing else raised.
            c0, _, _, c3 = np.asarray(e.shape.exterior.coords)[:4]
            c1, c2 = np.asarray(e.shape.exterior.coords)[1:3]
            side = 0.5 * (c3 - c0)
            grow = side * (0.3 / float(np.linalg.norm(side)))
            vertices = np.round(np.asarray([c0 - grow, c1 - grow, c2 + grow, c3 + grow]), 3)
            if _keeps_friction_uniform(Polygon(vertices), elements):
                mu = round(_log_uniform(rng, *p.ramp_surface_mu), 4)
                data["zones"].append({"friction": mu, "polygon": vertices.tolist()})
    for _ in range(int(rng.integers(p.zones[0], p.zones[1] + 1))):
        for _attempt in range(4):
            pts = polylines[int(rng.integers(len(polylines)))]
            line = LineString(pts)
            c = np.asarray(line.interpolate(rng.uniform(0.0, line.length)).coords[0])
            shape = _zone_polygon(rng, c + rng.uniform(-delta, delta, size=2), p)
            vertices = np.round(np.asarray(shape.exterior.coords)[:-1], 3)
            poly = Polygon(vertices)
            if poly.is_valid and poly.area >= 0.5 and _keeps_friction_uniform(poly, elements):
                data["zones"].append({"friction": _draw_mu(rng, p), "polygon": vertices.tolist()})
                break
    parse_course(data, source=name)  # the format's own validation, as a last word
    return data


def random_course_data(seed: int, index: int, params: CourseGenParams | None = None) -> dict:
    """Returns course `index` of `seed` as course-file data (a dict for YAML)."""
    p = params or CourseGenParams()
    rng = np.random.default_rng([seed, index])
    name = f"random_s{seed}_{index:04d}"
    for _ in range(p.max_tries):
        try:
            return _draw(rng, name, p)
        except (_Reject, CourseError):
            continue
    raise RuntimeError(f"no valid course after {p.max_tries} draws (seed {seed}, index {index})")


def course_yaml(data: dict[str, Any], seed: int, index: int) -> str:
    """Returns the course as YAML text with a provenance comment."""
    header = (
        f"# random course {index} of seed {seed}, terrain_speed.studies.course_gen "
        f"(terrain-speed courses random)\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def generate_courses(
    n: int, seed: int, out_dir: str | Path, params: CourseGenParams | None = None
) -> list[Path]:
    """Writes `n` random course files and a manifest (sha256 of each) into `out_dir`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = params or CourseGenParams()
    files = []
    digests = {}
    for i in range(n):
        text = course_yaml(random_course_data(seed, i, p), seed, i)
        path = out / f"course_{i:04d}.yaml"
        write_atomic(path, text)
        files.append(path)
        digests[path.name] = hashlib.sha256(text.encode()).hexdigest()
    manifest = {
        "generator": "terrain_speed.studies.course_gen",
        "seed": seed,
        "n": n,
        "params": dataclasses.asdict(p),
        "files": digests,
    }
    body = json.dumps(manifest, indent=2, sort_keys=True)
    manifest["sha256"] = hashlib.sha256(body.encode()).hexdigest()
    write_atomic(out / MANIFEST_NAME, json.dumps(manifest, indent=2, sort_keys=True))
    return files


def verify_manifest(course_dir: str | Path) -> list[str]:
    """Returns one problem line per course file whose checksum no longer matches the manifest."""
    d = Path(course_dir)
    path = d / MANIFEST_NAME
    if not path.exists():
        return []
    try:
        manifest = json.loads(path.read_text())
        claimed = manifest.pop("sha256")
        body = json.dumps(manifest, indent=2, sort_keys=True)
    except (json.JSONDecodeError, KeyError, AttributeError):
        return [f"{path}: (file): corrupt manifest (not the JSON the generator writes)"]
    if hashlib.sha256(body.encode()).hexdigest() != claimed:
        return [f"{path}: sha256: checksum mismatch (corrupt or edited manifest)"]
    problems = []
    for name, digest in manifest["files"].items():
        f = d / name
        if f.exists() and hashlib.sha256(f.read_bytes()).hexdigest() != digest:
            problems.append(f"{f}: (file): sha256 differs from {path.name} (corrupt or edited)")
    return problems
