"""Random ramps on a drawn path's straights, and corners rounded around them.

Ramps are course-file data: `{"at_m", "length_m", "angle_rad"}` dicts in path order. Each
keeps `deviation_m + 0.5` m from every turn (the scene joins raised ground at a vertex with a
disc of radius `deviation_m`, which would otherwise cover the end of the ramp) and the path
stays between the floor and `max_elevation_m`.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString

from terrain_speed.studies.course_elements import (
    Z_TOL_M,
    Element,
    Reject,
    check_heights,
    path_elements,
    segment_ends,
)
from terrain_speed.studies.course_profiles import CourseGenParams
from terrain_speed.world.course_schema import RAMP_ANGLE_MAX_RAD
from terrain_speed.world.geometry import arc_points

Ramp = dict[str, float]


def _return_ramp(
    rng: np.random.Generator, rise_m: float, room_m: float, p: CourseGenParams
) -> tuple[float, float] | None:
    """Returns (length, signed angle) of one ramp that climbs `rise_m` (- descends) within
    `room_m` of path, steep enough to fit, or None where no angle in range fits."""
    if room_m <= 0.0:
        return None
    steepest = p.ramp_angle_rad[1]
    flattest = max(p.ramp_angle_rad[0], math.atan(abs(rise_m) / room_m))
    if flattest > steepest:
        return None
    angle = rng.uniform(flattest, steepest)
    length = abs(rise_m) / math.sin(angle)
    return length, math.copysign(angle, rise_m)


def _free_ramp(
    rng: np.random.Generator, z_m: float, p: CourseGenParams
) -> tuple[float, float] | None:
    """Returns (length, signed angle) of a ramp drawn from the ranges, up or down from height
    `z_m` as the floor and `max_elevation_m` allow, or None where neither way fits."""
    length = round(rng.uniform(*p.ramp_length_m), 3)
    angle = round(rng.uniform(*p.ramp_angle_rad), 3)
    rise = length * math.sin(angle)
    can_up = z_m + rise <= p.max_elevation_m
    can_down = z_m - rise >= 0.0
    if not (can_up or can_down):
        return None
    if not can_up or (can_down and rng.random() < 0.5):
        angle = -angle
    return length, angle


def _ramp_start(
    rng: np.random.Generator, pos_m: float, hi_m: float, run_m: float, away: bool
) -> float | None:
    """Returns where a ramp of horizontal length `run_m` starts after `pos_m` so that it ends
    by `hi_m` (as early as it can when it heads back to the start height), or None."""
    at = round(pos_m + rng.uniform(0.3, 2.0), 3)
    if at + run_m > hi_m:
        if away:
            at = round(pos_m + 0.3, 3)
        if at + run_m > hi_m:
            return None
    return at


def _fill_straight(
    rng: np.random.Generator,
    lo_m: float,
    hi_m: float,
    z_m: float,
    start_z_m: float,
    p: CourseGenParams,
    ramps: list[Ramp],
) -> float:
    """Appends ramps between arc lengths `lo_m` and `hi_m` of a straight to `ramps` and
    returns the height after them; away from the start height, most ramps head back to it."""
    pos = lo_m
    while pos < hi_m and rng.random() < p.ramp_chance:
        away = abs(z_m - start_z_m) > Z_TOL_M
        if away and rng.random() < 0.85:
            shape = _return_ramp(rng, start_z_m - z_m, hi_m - pos - 0.3, p)
        else:
            shape = _free_ramp(rng, z_m, p)
        if shape is None:
            break
        length, angle = shape
        if length > 50.0 or abs(angle) > RAMP_ANGLE_MAX_RAD:
            break
        run = length * math.cos(angle)
        at = _ramp_start(rng, pos, hi_m, run, away)
        if at is None:
            break
        ramps.append({"at_m": float(at), "length_m": float(length), "angle_rad": float(angle)})
        z_m += length * math.sin(angle)
        pos = at + run + rng.uniform(0.5, 4.0)  # a flat top or gap before the next ramp
    return z_m


def _back_at_start(ramps: list[Ramp], start_z_m: float) -> int:
    """Returns how many of `ramps` end, the last of them, back at the start height."""
    z, count = start_z_m, 0
    for n, r in enumerate(ramps, start=1):
        z += r["length_m"] * math.sin(r["angle_rad"])
        if abs(z - start_z_m) <= Z_TOL_M:
            count = n
    return count


def ramps_for(
    rng: np.random.Generator,
    pts: np.ndarray,
    delta_m: float,
    start_z_m: float,
    must_return: bool,
    p: CourseGenParams,
) -> list[Ramp]:
    """Returns ramps on the straights of `pts` (up and down, back to the start height if asked)."""
    ends = segment_ends(pts)
    nseg = len(pts) - 1
    clearance = delta_m + 0.5  # see the module docstring: the vertex disc has radius delta
    ramps: list[Ramp] = []
    z = start_z_m
    for i in range(nseg):
        lo = ends[i] + (p.run_up_m if i == 0 else clearance)
        hi = ends[i + 1] - (p.run_out_m if i == nseg - 1 else clearance)
        z = _fill_straight(rng, lo, hi, z, start_z_m, p, ramps)
    if must_return and abs(z - start_z_m) > Z_TOL_M:
        ramps = ramps[: _back_at_start(ramps, start_z_m)]  # drop the unfinished climb or descent
    return ramps


def with_ramps(
    rng: np.random.Generator,
    k: int,
    pts: np.ndarray,
    earlier: list[Element],
    delta_m: float,
    start_z_m: float,
    must_return: bool,
    p: CourseGenParams,
) -> tuple[list[Ramp], list[Element]]:
    """Returns ramps for path `k` that clash with no earlier ground (none if every draw does)."""
    ramps: list[Ramp] = []
    own = path_elements(k, pts, ramps, delta_m, start_z_m)
    check_heights(earlier + own)  # the bare path must fit, or the path is no good
    for _attempt in range(p.ramp_redraws):
        draw = ramps_for(rng, pts, delta_m, start_z_m, must_return, p)
        candidate = path_elements(k, pts, draw, delta_m, start_z_m)
        try:
            check_heights(earlier + candidate)
        except Reject:
            continue
        ramps, own = draw, candidate
        if draw:
            break
    return ramps, own


def rounded(
    rng: np.random.Generator,
    pts: np.ndarray,
    ramps: list[Ramp],
    delta_m: float,
    p: CourseGenParams,
) -> tuple[np.ndarray, list[Ramp]]:
    """Returns the polyline with each corner rounded by an arc and its ramps moved along.

    The arc's tangent length r tan(theta / 2) takes at most half of each straight and keeps
    `delta_m + 0.5` m from the ramps on it (the module docstring's clearance, now from the
    arc's ends, with 1 cm to spare for the rounding); a corner with less room than 5 cm stays
    sharp. The arcs are shorter than the corners they replace, so each ramp's `at_m` is its
    start point measured along the rounded path (it lies on a straight the arcs keep).
    """
    ends = segment_ends(pts)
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
    new = np.round(np.asarray(out), 3)
    new = new[np.concatenate([[True], np.linalg.norm(np.diff(new, axis=0), axis=1) > 1e-3])]
    old_line, new_line = LineString(pts), LineString(new)
    moved = [
        {**r, "at_m": round(float(new_line.project(old_line.interpolate(r["at_m"]))), 4)}
        for r in ramps
    ]
    return new, moved
