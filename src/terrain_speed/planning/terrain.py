"""The terrain along each path as the planner's sensors report it, sensed once at reset.

Per resampled point of a path: the friction on the centre line and under either track, the
lowest of the three (what the tyres meet), the braking deceleration there, the friction its
turn is judged on (`corner_friction`), and the ramps with their lowest friction. The planner
reads friction only through `course.friction_at`, so noisy sensors (`studies.faults`) reach
it; the readings are taken in the same order for every path, phase by phase.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any, NamedTuple, TypeVar

import numpy as np

from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.settings import VEHICLE_HALF_LENGTH_M, VEHICLE_TRACK_M, PlannerParams
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath

T = TypeVar("T")
SPLIT_MU_RATIO = 2.0  # one track on this many times the other's friction: split mu


@dataclasses.dataclass(frozen=True)
class RampAhead:
    """A ramp of one path as the planner sees it: where it lies along the path and its mu."""

    index: int  # position in the path's ramp list
    s_start_m: float  # arc length where the ramp starts
    s_end_m: float  # arc length where it ends (start + run)
    length_m: float  # along the slope
    angle_rad: float  # + climbs, - descends
    mu: float  # lowest friction on the ramp
    heading_rad: float = math.nan  # direction of the path on the ramp (x-y plane)

    def describe(self) -> str:
        """Returns '(L m at +a rad, mu=m)', the ramp as events and refusals name it."""
        return f"({self.length_m:g} m at {self.angle_rad:+.2f} rad, mu={self.mu:g})"


@dataclasses.dataclass(frozen=True)
class PathTerrain:
    """One path's sensed terrain, per resampled point (arrays are (n,))."""

    path: ResampledPath
    mu: np.ndarray  # on the centre line
    ramps: list[RampAhead]
    tracks: tuple[np.ndarray, np.ndarray]  # under the left and the right track
    under: np.ndarray  # the lowest of centre line and tracks
    footprint_points: int  # half the vehicle's length, in points
    decel_mps2: np.ndarray  # the envelope's deceleration per point (`point_decels`)
    decel_ok: bool  # every deceleration is finite and positive
    turn_mu: np.ndarray  # the friction each point's turn is judged on
    decel_run_end: np.ndarray  # where each run of equal decelerations ends
    turn_mu_run_end: np.ndarray  # ... and of equal turn mus
    bends: Bends | None  # per point, if arcs are used
    surface: np.ndarray  # the map surface under each centre-line point (0: the floor)
    # Per kind, the last answer that depends on the terrain and a point alone (the reach,
    # the envelope's horizon): the vehicle stays near one point for several ticks.
    memo: dict[str, tuple[Any, Any]] = dataclasses.field(
        default_factory=dict, init=False, compare=False, repr=False
    )

    def memoised(self, kind: str, key: Any, compute: Callable[[], T]) -> T:
        """Returns `compute()`, computed anew only when `key` is not the last one of `kind`
        (`compute` must depend on this terrain and `key` alone)."""
        last = self.memo.get(kind)
        if last is not None and last[0] == key:
            return last[1]  # type: ignore[no-any-return]
        out = compute()
        self.memo[kind] = (key, out)
        return out

    def mu_under(self, i: int) -> float:
        """Returns the lowest centre-line mu within the vehicle's half length of point i."""
        r = self.footprint_points
        return float(self.mu[max(0, i - r) : i + r + 1].min())


def track_friction(
    course: CourseMap, x_m: np.ndarray, y_m: np.ndarray, heading_rad: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the friction under the left and the right track (half the effective track
    either side of the points, across `heading_rad`)."""
    half = 0.5 * VEHICLE_TRACK_M
    nx, ny = -np.sin(heading_rad) * half, np.cos(heading_rad) * half
    return course.friction_at(x_m + nx, y_m + ny), course.friction_at(x_m - nx, y_m - ny)


def split_mu_at(course: CourseMap, x_m: float, y_m: float, yaw_rad: float) -> bool:
    """Returns whether the friction under the two tracks differs by `SPLIT_MU_RATIO`."""
    left, right = track_friction(course, np.array(x_m), np.array(y_m), np.array(yaw_rad))
    return bool(max(left, right) >= SPLIT_MU_RATIO * min(left, right))


def window_min(values: np.ndarray, before: int, after: int) -> np.ndarray:
    """Returns, at every index i, the least of values[i - before : i + after + 1] (clipped)."""
    if len(values) == 0:
        return values
    padded = np.concatenate((np.full(before, values[0]), values, np.full(after, values[-1])))
    return np.lib.stride_tricks.sliding_window_view(padded, before + after + 1).min(axis=1)


def run_ends(values: np.ndarray) -> np.ndarray:
    """Returns, at every index, the last index of the run of equal values holding it."""
    n = len(values)
    change = np.flatnonzero(values[1:] != values[:-1])  # a run ends at each of these
    ends = np.append(change, n - 1)
    return ends[np.searchsorted(ends, np.arange(n))]


ARC_RADIUS_MIN_M = 0.5  # the arc trials' tightest bend: a tighter one is a sharp corner


class Bends(NamedTuple):
    """Per point of a path: the radius of its bend over the next points (inf where it runs
    straight), the bend's side (+1 left, -1 right, 0 straight), and where the arc from it
    ends (the first point on from which the path bends tighter than `min_radius_m` or
    to the other side)."""

    radius_m: np.ndarray
    side: np.ndarray
    arc_end: np.ndarray


def bends(path: ResampledPath, min_radius_m: float, window: int = 2) -> Bends:
    """Returns the bends of a path over `window` points, and the arcs no tighter than
    `min_radius_m`."""
    h = np.unwrap(path.heading_rad)
    n = len(h)
    ahead = np.minimum(np.arange(n) + window, n - 1)
    turn = h[ahead] - h
    run = path.s_m[ahead] - path.s_m
    straight = np.abs(turn) < 1e-3  # under a milliradian per window: straight (rounding)
    radius = np.where(straight, np.inf, run / np.where(straight, 1.0, np.abs(turn)))
    side = np.where(straight, 0.0, np.sign(turn))
    return Bends(radius, side, _arc_ends(radius, side, min_radius_m))


def _arc_ends(radius: np.ndarray, side: np.ndarray, min_radius_m: float) -> np.ndarray:
    """Returns, per point i, the first point j >= i at which the arc from i ends: j's bend
    is tighter than `min_radius_m`, or the path from i to j has bent both ways (n if none)."""
    n = len(radius)
    idx = np.arange(n)

    def next_at(mask: np.ndarray) -> np.ndarray:  # the first j >= i where mask holds
        at = np.where(mask, idx, n)
        return np.minimum.accumulate(at[::-1])[::-1]

    left, right = next_at(side > 0), next_at(side < 0)
    return np.minimum(next_at(radius < min_radius_m), np.maximum(left, right))


def sense_ramps(course: CourseMap, k: int, path: ResampledPath, mu: np.ndarray) -> list[RampAhead]:
    """Returns the ramps of path k with the lowest centre-line mu on each."""
    out = []
    for j, r in enumerate(course.paths[k].ramps):
        s0, s1 = r.at_m, r.at_m + r.run_m
        on = (path.s_m >= s0 - 1e-9) & (path.s_m <= s1 + 1e-9)
        mu_r = float(mu[on].min()) if on.any() else float(mu[0])
        heading = float(path.heading_rad[min(len(path) - 1, int(np.argmax(on)))])
        out.append(RampAhead(j, s0, s1, r.length_m, r.angle_rad, mu_r, heading))
    return out


def point_decels(
    under: np.ndarray, footprint_points: int, models: SpeedModels, params: PlannerParams
) -> np.ndarray:
    """Returns the envelope's deceleration at every point of a path: the safety factor times
    the measured one on the lowest mu under the vehicle's footprint there."""
    r = footprint_points
    low = window_min(under, r, r)
    rate = {
        m: params.braking.safety_factor * float(models.braking_decel_mps2(m))
        for m in np.unique(low).tolist()
    }
    return np.array([rate[m] for m in low.tolist()])


CornerMus = Callable[[CourseMap, np.ndarray, ResampledPath], np.ndarray]


def sense_paths(
    course: CourseMap,
    paths: list[ResampledPath],
    models: SpeedModels,
    params: PlannerParams,
    turn_mus: CornerMus,
) -> list[PathTerrain]:
    """Returns every path's terrain; `turn_mus(course, under, path)` gives the friction each
    point's turn is judged on. Readings go phase by phase over all paths (centre lines, then
    tracks, then corners), so a noisy sensor is read in one order whatever the rules."""
    mus = [course.friction_at(p.points_m[:, 0], p.points_m[:, 1]) for p in paths]
    ramps = [sense_ramps(course, k, p, mus[k]) for k, p in enumerate(paths)]
    footprint = max(1, math.ceil(VEHICLE_HALF_LENGTH_M / paths[0].spacing_m))
    tracks = [
        track_friction(course, p.points_m[:, 0], p.points_m[:, 1], p.heading_rad) for p in paths
    ]
    under = [np.minimum(m, np.minimum(lt, rt)) for m, (lt, rt) in zip(mus, tracks, strict=True)]
    decels = [point_decels(u, footprint, models, params) for u in under]
    turn = [turn_mus(course, u, p) for u, p in zip(under, paths, strict=True)]
    out = []
    for k, path in enumerate(paths):
        out.append(
            PathTerrain(
                path=path,
                mu=mus[k],
                ramps=ramps[k],
                tracks=tracks[k],
                under=under[k],
                footprint_points=footprint,
                decel_mps2=decels[k],
                decel_ok=bool(np.all(np.isfinite(decels[k]) & (decels[k] > 0.0))),
                turn_mu=turn[k],
                decel_run_end=run_ends(decels[k]),
                turn_mu_run_end=run_ends(turn[k]),
                bends=bends(path, ARC_RADIUS_MIN_M) if params.envelope.arc_speed else None,
                surface=course.surface_at(path.points_m[:, 0], path.points_m[:, 1]),
            )
        )
    return out
