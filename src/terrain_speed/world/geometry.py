"""Polyline geometry: segment lengths, arcs, and a path resampled at a fixed spacing with
fast local nearest-point queries.

The control loop asks "where am I along the path and how far off it" every tick, so the
queries search a small window around the last answer in plain Python floats (no numpy call
overhead) and fall back to a global search only when the window loses track.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


def segment_lengths(waypoints: np.ndarray | list[tuple[float, float]]) -> np.ndarray:
    """Returns the lengths of a polyline's segments, (N, 2) points -> (N - 1,) metres."""
    pts = np.asarray(waypoints, dtype=float)
    return np.linalg.norm(np.diff(pts, axis=0), axis=1)


def arc_points(
    start_m: np.ndarray, direction: np.ndarray, turn_rad: float, radius_m: float, step_m: float
) -> np.ndarray:
    """Returns points at most `step_m` apart along the arc of `radius_m` that leaves
    `start_m` along the unit vector `direction` and turns by `turn_rad` (+ left), both ends
    included."""
    start_m = np.asarray(start_m, dtype=float)
    centre = start_m + radius_m * np.sign(turn_rad) * np.array([-direction[1], direction[0]])
    first = math.atan2(*(start_m - centre)[::-1])
    n = max(2, math.ceil(radius_m * abs(turn_rad) / step_m))
    return np.array(
        [
            centre + radius_m * np.array([math.cos(phi), math.sin(phi)])
            for phi in np.linspace(first, first + turn_rad, n + 1)
        ]
    )


def wrap_angle(angle_rad: float) -> float:
    """Returns `angle_rad` wrapped into [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclasses.dataclass(frozen=True)
class ResampledPath:
    """A polyline resampled every `spacing_m`; keeps every original vertex."""

    points_m: np.ndarray  # (N, 2)
    s_m: np.ndarray  # (N,) arc length of each point
    heading_rad: np.ndarray  # (N,) direction of the segment leaving each point
    spacing_m: float
    # Plain-Python copies for the per-tick loop (indexing numpy scalars is slow).
    xs: tuple[float, ...] = dataclasses.field(repr=False, default=())
    ys: tuple[float, ...] = dataclasses.field(repr=False, default=())

    @staticmethod
    def from_waypoints(waypoints_m: np.ndarray, spacing_m: float = 0.1) -> ResampledPath:
        """Returns the polyline through `waypoints_m` resampled at about `spacing_m`."""
        wp = np.asarray(waypoints_m, dtype=float)
        pts = [wp[0]]
        for a, b in zip(wp[:-1], wp[1:], strict=True):
            n = max(1, math.ceil(float(np.linalg.norm(b - a)) / spacing_m))
            t = np.linspace(0.0, 1.0, n + 1)[1:, None]
            pts.extend(a + t * (b - a))
        points = np.asarray(pts)
        d = np.diff(points, axis=0)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(d, axis=1))])
        heading = np.arctan2(d[:, 1], d[:, 0])
        heading = np.concatenate([heading, heading[-1:]])
        return ResampledPath(
            points_m=points,
            s_m=s,
            heading_rad=heading,
            spacing_m=spacing_m,
            xs=tuple(points[:, 0].tolist()),
            ys=tuple(points[:, 1].tolist()),
        )

    @property
    def length_m(self) -> float:
        """Returns the path length."""
        return float(self.s_m[-1])

    def __len__(self) -> int:
        return len(self.xs)

    def nearest_index(
        self, x_m: float, y_m: float, hint: int = -1, ahead: int = 30, behind: int = 5
    ) -> int:
        """Returns the index of the path point nearest (x, y).

        With `hint` >= 0 (the last answer), searches `behind` points back and `ahead` points
        forward of it: progress along the path is mostly forward, and a long forward window
        lets the answer follow the vehicle onto the far leg of a hairpin turn, whose points
        lie close to the near leg's. It widens to the whole path only if the best point lies
        on the window's edge (the vehicle left the window).
        """
        xs, ys = self.xs, self.ys
        n = len(xs)
        if hint >= 0:
            lo, hi = max(0, hint - behind), min(n, hint + ahead + 1)
        else:
            lo, hi = 0, n
        best, best_d2 = lo, math.inf
        for i in range(lo, hi):
            dx, dy = xs[i] - x_m, ys[i] - y_m
            d2 = dx * dx + dy * dy
            if d2 < best_d2:
                best, best_d2 = i, d2
        if hint >= 0 and ((best == lo and lo > 0) or (best == hi - 1 and hi < n)):
            return self.nearest_index(x_m, y_m, hint=-1)
        return best

    def walk(self, x_m: float, y_m: float, hint: int) -> int:
        """Returns the local minimum of the distance to (x, y) reached by stepping from `hint`
        to whichever neighbour is closer (2-3 distance evaluations per control tick)."""
        if hint < 0:
            return self.nearest_index(x_m, y_m)
        xs, ys = self.xs, self.ys
        last = len(xs) - 1
        i = hint
        d_i = (xs[i] - x_m) ** 2 + (ys[i] - y_m) ** 2
        while i < last:
            d_next = (xs[i + 1] - x_m) ** 2 + (ys[i + 1] - y_m) ** 2
            if d_next >= d_i:
                break
            i, d_i = i + 1, d_next
        if i == hint:
            while i > 0:
                d_prev = (xs[i - 1] - x_m) ** 2 + (ys[i - 1] - y_m) ** 2
                if d_prev >= d_i:
                    break
                i, d_i = i - 1, d_prev
        return i

    def distance_m(self, x_m: float, y_m: float, index: int) -> float:
        """Returns the distance from (x, y) to the polyline near point `index`."""
        xs, ys = self.xs, self.ys
        best = math.inf
        for j in (index - 1, index):
            if j < 0 or j + 1 >= len(xs):
                continue
            ax, ay, bx, by = xs[j], ys[j], xs[j + 1], ys[j + 1]
            vx, vy = bx - ax, by - ay
            seg2 = vx * vx + vy * vy
            t = ((x_m - ax) * vx + (y_m - ay) * vy) / seg2 if seg2 > 0 else 0.0
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            dx, dy = ax + t * vx - x_m, ay + t * vy - y_m
            best = min(best, math.sqrt(dx * dx + dy * dy))
        if best == math.inf:  # a one-point window: distance to that point
            best = math.hypot(xs[index] - x_m, ys[index] - y_m)
        return best
