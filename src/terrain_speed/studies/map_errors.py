"""Map errors for random courses: what the robot is told differs from the ground.

Each kind writes a `map` section into a drawn course (the ground itself stays as drawn, so a
course with a map error is the same ground as the course without one, drawn from the same
seed and index):

- `over`: every surface over-estimated, each by its own factor in [1.5, 2.5];
- `unmapped`: low-mu patches (3-10x below the floor, not under the trials' lowest mu) laid
  on the ground at corners, missing from the map (which is the ground without them);
- `unknown`: the map knows the surfaces' extents but not one friction.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
from shapely.geometry import Polygon, box

from terrain_speed.studies.course_draw import turn_angles
from terrain_speed.world.course import build_course
from terrain_speed.world.course_schema import MU_MAX, UNKNOWN, CourseError, parse_course
from terrain_speed.world.ground import ground_pieces

MAP_ERRORS = ("over", "unmapped", "unknown")
OVER_FACTOR = (1.5, 2.5)  # how far the map over-states each surface
PATCH_DIVISOR = (3.0, 10.0)  # an unmapped patch has the floor's mu divided by this
PATCH_SIDE_M = (1.5, 3.0)  # the patch's side (a square on the corner)
PATCH_TURN_MIN_RAD = math.radians(30.0)  # corners sharper than this may get a patch
PATCH_SHARE = 0.5  # the chance a corner gets one
PATCH_MU_MIN = 0.009  # the lowest mu the trials ran on


def _told(data: dict[str, Any]) -> dict[str, Any]:
    """Returns the map that is the ground itself (floor and zones)."""
    zones = [
        {"friction": z["friction"], "polygon": copy.deepcopy(z["polygon"])}
        for z in data.get("zones", [])
    ]
    return {"friction": data["friction"], "zones": zones}


def _over(data: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    told = _told(data)

    def up(mu: float) -> float:
        return round(min(MU_MAX, mu * rng.uniform(*OVER_FACTOR)), 4)

    told["friction"] = up(told["friction"])
    for zone in told["zones"]:
        zone["friction"] = up(zone["friction"])
    return {**data, "map": told}


def _unknown(data: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    told = _told(data)
    told["friction"] = UNKNOWN
    for zone in told["zones"]:
        zone["friction"] = UNKNOWN
    return {**data, "map": told}


def _corners(data: dict[str, Any]) -> list[tuple[float, float]]:
    """Returns the paths' interior waypoints that turn by more than PATCH_TURN_MIN_RAD."""
    out = []
    for path in data["paths"]:
        pts = np.asarray(path["waypoints"], dtype=float)
        if len(pts) > 2:
            sharp = np.flatnonzero(turn_angles(pts) > PATCH_TURN_MIN_RAD) + 1
            out += [(float(pts[i, 0]), float(pts[i, 1])) for i in sharp]
    return out


def _unmapped(data: dict[str, Any], rng: np.random.Generator) -> dict[str, Any]:
    told = _told(data)  # the map: the ground as drawn, without the patches
    course = build_course(parse_course(data))
    raised = [Polygon(p.footprint_m) for p in ground_pieces(course.paths, course.deviation_m)]
    out = copy.deepcopy(data)
    for x, y in _corners(data):
        if rng.random() >= PATCH_SHARE:
            continue
        half = 0.5 * rng.uniform(*PATCH_SIDE_M)
        patch = box(x - half, y - half, x + half, y + half)
        if any(patch.intersects(r) for r in raised):
            continue  # a ramp keeps one friction
        mu = round(data["friction"] / rng.uniform(*PATCH_DIVISOR), 4)
        if mu < PATCH_MU_MIN:
            continue  # below what the trials ran on: no patch on ground already that slippery
        corners = np.round(np.asarray(patch.exterior.coords)[:-1], 3).tolist()
        out["zones"] = [*out.get("zones", []), {"friction": mu, "polygon": corners}]
    return {**out, "map": told}


def with_map_error(data: dict[str, Any], kind: str, rng: np.random.Generator) -> dict[str, Any]:
    """Returns course data `data` with a `map` section of error `kind` (one of MAP_ERRORS);
    raises CourseError if the result does not validate."""
    if kind not in MAP_ERRORS:
        raise ValueError(f"map error {kind!r} is not one of {', '.join(MAP_ERRORS)}")
    made = {"over": _over, "unmapped": _unmapped, "unknown": _unknown}[kind](data, rng)
    parse_course(made, source=str(data.get("name", "course")))
    return made


__all__ = ["MAP_ERRORS", "CourseError", "with_map_error"]
