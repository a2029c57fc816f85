"""A course as ROS 2 markers (the log's `/terrain`) and its paths as 3-D points (`/plan`).

The ground the physics has (not the robot's map): the floor and friction zones as triangle
lists coloured by mu, each ramp and plateau's top face at its height, the walls as boxes,
each path's centre line and delta corridor (line strips on the ground), and a label per
surface. Everything in frame `odom`, which is the course's own x-y frame, z up.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import shapely
from shapely.geometry import Polygon

from terrain_speed.reporting.ros_messages import (
    MARKER_CUBE,
    MARKER_LINE_STRIP,
    MARKER_TRIANGLE_LIST,
    Msg,
    marker,
    pose,
    quaternion,
)
from terrain_speed.sim.scene import WALL_THICKNESS_M, wall_geometry
from terrain_speed.world.course import Course, CoursePath
from terrain_speed.world.ground import GroundPiece, ground_height_m, ground_pieces

MARKER_TEXT = 9  # TEXT_VIEW_FACING
FLOOR_MARGIN_M = 2.0  # the floor drawn this far beyond every corridor
LINE_WIDTH_M = 0.04
LIFT_M = 0.01  # markers drawn this far above the surface they lie on (no z-fighting)
PATH_COLOURS = ((0.1, 0.6, 1.0, 1.0), (1.0, 0.5, 0.1, 1.0), (0.6, 0.3, 0.9, 1.0),
                (0.2, 0.8, 0.3, 1.0))  # fmt: skip
WALL_RGBA = (0.6, 0.6, 0.65, 0.5)


def mu_rgba(mu: float, alpha: float = 0.9) -> tuple[float, float, float, float]:
    """Returns a colour from icy blue (mu 0.001) to earthy brown (mu 1), log-scaled."""
    t = min(1.0, max(0.0, math.log10(max(mu, 1e-3)) / 3.0 + 1.0))
    return (0.55 + 0.2 * t, 0.8 - 0.35 * t, 1.0 - 0.7 * t, alpha)


def path_points(path: CoursePath, step_m: float = 0.25) -> np.ndarray:
    """Returns (N, 3) points along a path about `step_m` apart, z the ground along it."""
    wp = path.waypoints_m
    ends = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(wp, axis=0), axis=1))])
    s = np.unique(np.concatenate([np.arange(0.0, ends[-1], step_m), ends]))
    xy = np.column_stack([np.interp(s, ends, wp[:, 0]), np.interp(s, ends, wp[:, 1])])
    return np.column_stack([xy, path.elevation.at(s)])


def _triangles(region: shapely.Geometry) -> list[tuple[float, float]]:
    """Returns the corners of a triangulation of `region`, three per triangle."""
    out: list[tuple[float, float]] = []
    for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(region)):
        coords = np.asarray(tri.exterior.coords)[:3]
        if Polygon(coords).area > 1e-9:
            out += [(float(x), float(y)) for x, y in coords]
    return out


def _surfaces(course: Course) -> Iterator[tuple[str, float, shapely.Geometry]]:
    """Yields (name, mu, visible region) of each zone (later zones on top), then the floor."""
    covered = shapely.Polygon()
    zones = course.spec.zones
    for idx in reversed(range(len(zones))):
        poly = Polygon(zones[idx].polygon)
        visible = poly.difference(covered)
        covered = covered.union(poly)
        if not visible.is_empty:
            yield f"zones.{idx}", zones[idx].friction, visible
    x0, y0, x1, y1 = course.corridor().bounds
    m = FLOOR_MARGIN_M
    floor = shapely.box(x0 - m, y0 - m, x1 + m, y1 + m).difference(covered)
    yield "floor", course.spec.friction, floor


def _label(marker_id: int, text: str, at: tuple[float, float, float]) -> Msg:
    msg = marker("labels", marker_id, MARKER_TEXT, (1.0, 1.0, 1.0, 1.0), scale=(0, 0, 0.3),
                 where=pose(at, quaternion(1.0, 0.0, 0.0, 0.0)))  # fmt: skip
    msg["text"] = text
    return msg


def friction_markers(course: Course) -> list[Msg]:
    """Returns the floor and every zone, one triangle list each, with a label of its mu."""
    out = []
    for i, (name, mu, region) in enumerate(_surfaces(course)):
        pts = [(x, y, 0.0) for x, y in _triangles(region)]
        out.append(marker("friction", i, MARKER_TRIANGLE_LIST, mu_rgba(mu), pts))
        c = region.representative_point()
        out.append(_label(i, f"{name}: mu {mu:g}", (c.x, c.y, 0.3)))
    return out


def _piece_triangles(piece: GroundPiece) -> list[tuple[float, float, float]]:
    """Returns a fan of triangles over a convex piece's top face, lifted a little."""
    fp = piece.footprint_m
    z = piece.height_at(fp[:, 0], fp[:, 1]) + LIFT_M
    corners = [(float(x), float(y), float(h)) for (x, y), h in zip(fp, z, strict=True)]
    return [p for k in range(1, len(corners) - 1) for p in (corners[0], corners[k], corners[k + 1])]


def ground_markers(course: Course, pieces: list[GroundPiece]) -> list[Msg]:
    """Returns the top face of every ramp (namespace `ramps`) and plateau (`plateaus`)."""
    out = []
    for i, piece in enumerate(pieces):
        c = piece.footprint_m.mean(axis=0)
        mu = float(course.friction_at(c[0], c[1]))
        ns = "ramps" if piece.name.startswith("ramp_") else "plateaus"
        out.append(marker(ns, i, MARKER_TRIANGLE_LIST, mu_rgba(mu), _piece_triangles(piece)))
    return out


def wall_markers(course: Course) -> list[Msg]:
    """Returns the walls as the scene builds them: a box per segment of the corridor's edge."""
    if not course.spec.walls:
        return []
    out = []
    for i, (x, y, yaw, length, height) in enumerate(wall_geometry(course)):
        where = pose((x, y, 0.5 * height),
                     quaternion(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)))  # fmt: skip
        size = (length, WALL_THICKNESS_M, height)
        out.append(marker("walls", i, MARKER_CUBE, WALL_RGBA, scale=size, where=where))
    return out


def _on_ground(xy: np.ndarray, pieces: list[GroundPiece], lift_m: float) -> list[list[float]]:
    z = ground_height_m(pieces, xy[:, 0], xy[:, 1]) + lift_m
    return np.column_stack([xy, z]).tolist()


def path_markers(course: Course, pieces: list[GroundPiece]) -> list[Msg]:
    """Returns each path's centre line (`paths`) and delta-corridor outline (`corridor`)."""
    out = []
    for k, path in enumerate(course.paths):
        rgba = PATH_COLOURS[k % len(PATH_COLOURS)]
        centre = path_points(path)
        centre[:, 2] += 2 * LIFT_M
        width = (LINE_WIDTH_M, 0.0, 0.0)
        out.append(marker("paths", k, MARKER_LINE_STRIP, rgba, centre.tolist(), width))
        ring = path.line().buffer(course.deviation_m).exterior.segmentize(0.25)
        edge = _on_ground(np.asarray(ring.coords), pieces, 2 * LIFT_M)
        faint = (*rgba[:3], 0.6)
        out.append(marker("corridor", k, MARKER_LINE_STRIP, faint, edge, width))
        start = centre[0]
        out.append(_label(100 + k, path.name, (start[0], start[1], 0.6 + 0.3 * k)))
    return out


def terrain_markers(course: Course) -> list[Msg]:
    """Returns every marker of the course (the log's `/terrain` MarkerArray)."""
    pieces = ground_pieces(course.paths, course.deviation_m)
    return (
        friction_markers(course)
        + ground_markers(course, pieces)
        + wall_markers(course)
        + path_markers(course, pieces)
    )
