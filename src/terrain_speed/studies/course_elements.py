"""The ground a drawn course would build, as elements the random-course generator checks.

A drawn path becomes a sequence of elements (`path_elements`): a rectangle `deviation_m`
either side of each straight piece between ramp ends and turns (flat or sloped), and a disc
of radius `deviation_m` at each turn. The generator rejects a draw whose elements overlap at
different heights (`check_heights`) and keeps only friction zones that cover each raised
element wholly or not at all (`keeps_friction_uniform`). Ramps are course-file data here:
`{"at_m", "length_m", "angle_rad"}` dicts.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

Z_TOL_M = 1e-6  # heights closer than this are the same height


class Reject(Exception):
    """A draw that breaks a constraint; the generator draws again."""


@dataclasses.dataclass(frozen=True)
class Element:
    """A piece of ground the scene builds (or floor the vehicle drives on), for overlap checks."""

    path: int
    order: int  # position along its path: consecutive pieces meet by design
    shape: shapely.Geometry
    z_lo_m: float
    z_hi_m: float
    sloped: bool


def segment_ends(pts: np.ndarray) -> np.ndarray:
    """Returns the arc length at each vertex of the polyline `pts` (N, 2) -> (N,)."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def _elevation_knots(
    pts: np.ndarray, ramps: list[dict[str, float]], start_z_m: float
) -> tuple[list[float], list[float]]:
    s, z = [0.0], [start_z_m]
    for r in ramps:
        s += [r["at_m"], r["at_m"] + r["length_m"] * math.cos(r["angle_rad"])]
        z += [z[-1], z[-1] + r["length_m"] * math.sin(r["angle_rad"])]
    s.append(float(segment_ends(pts)[-1]))
    z.append(z[-1])
    return s, z


def _rect(a: np.ndarray, b: np.ndarray, half_width_m: float) -> Polygon:
    u = (b - a) / np.linalg.norm(b - a)
    n = np.array([-u[1], u[0]]) * half_width_m
    return Polygon([a - n, b - n, b + n, a + n])


def path_elements(
    k: int, pts: np.ndarray, ramps: list[dict[str, float]], delta_m: float, start_z_m: float
) -> list[Element]:
    """Returns the ground pieces of path `k` in order: straight pieces and vertex discs."""
    ends = segment_ends(pts)
    total = float(ends[-1])
    ks, kz = _elevation_knots(pts, ramps, start_z_m)
    cuts = sorted(set(ks) | set(ends.tolist()))
    out: list[Element] = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b - a < 1e-9:
            continue
        i = int(np.clip(np.searchsorted(ends, 0.5 * (a + b), side="right") - 1, 0, len(pts) - 2))
        u = (pts[i + 1] - pts[i]) / (ends[i + 1] - ends[i])
        pa = pts[i] + (a - ends[i]) * u - (delta_m * u if a <= 1e-9 else 0.0)
        pb = pts[i] + (b - ends[i]) * u + (delta_m * u if b >= total - 1e-9 else 0.0)
        za, zb = float(np.interp(a, ks, kz)), float(np.interp(b, ks, kz))
        out.append(
            Element(k, len(out), _rect(pa, pb, delta_m), min(za, zb), max(za, zb), abs(zb - za) > 0)
        )
        if 0 < i + 1 < len(pts) - 1 and abs(b - ends[i + 1]) < 1e-9:
            zv = float(np.interp(b, ks, kz))
            disc = Point(pts[i + 1]).buffer(delta_m, quad_segs=16)
            out.append(Element(k, len(out), disc, zv, zv, False))
    return out


def check_heights(pieces: list[Element]) -> None:
    """Rejects ground pieces that overlap at different heights (unless they meet by design)."""
    tree = shapely.STRtree([e.shape for e in pieces])
    for i, j in zip(*tree.query([e.shape for e in pieces], predicate="intersects"), strict=True):
        if j <= i:
            continue
        e, f = pieces[i], pieces[j]
        if e.path == f.path and abs(e.order - f.order) == 1:
            continue
        same = not e.sloped and not f.sloped and abs(e.z_lo_m - f.z_lo_m) < Z_TOL_M
        if not same and e.shape.intersection(f.shape).area > 1e-6:
            raise Reject("ground pieces overlap at different heights")


def keeps_friction_uniform(zone: Polygon, pieces: list[Element]) -> bool:
    """Returns True if `zone` covers each ramp or raised piece wholly or not at all.

    Later zones lie on top, so a zone that passes this keeps every such piece uniform.
    Slivers under 1 cm (rounded coordinates) are ignored: no wheel sees them.
    """
    grown = zone.buffer(0.01, join_style="mitre")
    for e in pieces:
        if e.z_hi_m <= Z_TOL_M:
            continue  # floor pieces take the friction map point by point
        if zone.intersects(e.shape.buffer(-0.01)) and not grown.covers(e.shape):
            return False
    return True
