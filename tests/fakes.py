"""Test doubles and builders shared by the planner's tests (pytest puts tests/ on the path).

`SpeedModels` stand-ins from textbook physics (`AnalyticModels` and its variants, each
changing one answer), the course builders, and an `Observation` builder for driving the
planner tick by tick without MuJoCo.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedPrediction
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.studies.faults import FaultyObservation
from terrain_speed.world.course import Course, build_course, parse_course
from terrain_speed.world.geometry import ResampledPath

G_MPS2 = 9.81
STRAIGHT = [{"name": "s", "waypoints": [[0, 0], [30, 0]]}]  # one 30 m path along x


# --- speed models --------------------------------------------------------------------------
class AnalyticModels:
    """A `SpeedModels` stand-in for tests, from textbook physics (not fitted to any run).

    Flat: the vehicle may cut or overshoot a corner of deflection theta by delta, so it can
    follow an arc of radius R = delta cos(theta/2) / (1 - cos(theta/2)); it takes a quarter
    of the friction limit, v = sqrt(mu g R / 4), within [0.2, 2] m/s. Ramps: a climb is
    traversable when mu exceeds tan(angle) by 10 % (traction, no run-up needed: minimum
    0.2 m/s), at most 1.5 m/s when steeper than 0.5 rad (a stand-in for the measured
    flips of fast steep climbs); a descent always is, at most 0.5 m/s when steeper than
    0.5 rad. Look-ahead: the paper's Table I. Braking: friction-limited, a = g min(mu, 0.85)
    (the motors cap it on grip).
    """

    def __init__(self, lookahead_scale: float = 1.0, infeasible_below_delta_m: float = 0.0):
        self.lookahead_scale = lookahead_scale
        # Turns of 45 deg or more at a delta below this have no safe speed (flat_feasible 0).
        self.infeasible_below_delta_m = infeasible_below_delta_m

    def lookahead_m(self, mu: float) -> float:
        table = 2.5 if mu >= 0.2 else 5.0 if mu >= 0.04 else 10.0 if mu >= 0.009 else 15.0
        return table * self.lookahead_scale

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        c = math.cos(min(abs(turn_rad), 3.0) / 2.0)
        if c >= 1.0 - 1e-9:
            return SpeedPrediction(2.0, 2.0, 0.0)
        r = delta_m * c / (1.0 - c)
        v = min(2.0, max(0.2, math.sqrt(0.25 * mu * G_MPS2 * r)))
        return SpeedPrediction(v, v, 0.0)

    def flat_feasible(self, mu: float, turn_rad: float, delta_m: float) -> float:
        sharp = abs(turn_rad) >= math.radians(45.0)
        return 0.0 if sharp and delta_m < self.infeasible_below_delta_m else 1.0

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        return 1.0 if angle_rad < 0 or mu >= 1.1 * math.tan(angle_rad) else 0.0

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        v = 0.5 if abs(angle_rad) > 0.5 else 2.0
        return SpeedPrediction(v, v, 0.0)

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(0.2, 0.2, 0.0)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        v = 1.5 if abs(angle_rad) > 0.5 else 2.0
        return SpeedPrediction(v, v, 0.0)

    def braking_decel_mps2(self, mu: float) -> float:
        return G_MPS2 * min(mu, 0.85)


class SimpleModels(AnalyticModels):
    """`AnalyticModels` on the flat, but every ramp traversable, with a climb band
    [uphill_min_mps, 2] and descents at most 2 m/s: ramps that only the planner's own checks
    (energy floor, turns around a climb, reach) can refuse.

    Kept apart from `AnalyticModels`: its traversability (mu > 1.1 tan a) and its steep-ramp
    caps would refuse or bound the ramps these tests need judged by the planner alone."""

    def __init__(self, uphill_min_mps: float = 0.2):
        super().__init__()
        self.uphill_min_mps = uphill_min_mps

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        return 1.0

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        return SpeedPrediction(2.0, 2.0, 0.0)

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(self.uphill_min_mps, self.uphill_min_mps, 0.0)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(2.0, 2.0, 0.0)


class ArcModels(AnalyticModels):
    """With an arc table that vouches for `arc_mps` on every bend of radius R >= 1 m (a
    stand-in for the arc trials' table; nan tighter)."""

    def __init__(self, arc_mps: float = 1.97):
        super().__init__()
        self.arc_mps = arc_mps

    def arc_max_speed_many(
        self, turn_rads: np.ndarray, mus: np.ndarray, radii_m: np.ndarray, delta_m: float
    ) -> np.ndarray:
        r = np.asarray(radii_m, dtype=float)
        return np.where(r >= 1.0, self.arc_mps, np.nan)


class NarrowBandModels(AnalyticModels):
    """Climbs need at least 1.5 m/s but flip above 1.0 m/s: an empty safe band."""

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.5, 1.5, 0.0)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.0, 1.0, 0.0)


class BrokenModels(AnalyticModels):
    """Returns a fixed flat value (NaN, inf, or faster than the vehicle)."""

    def __init__(self, flat_value: float):
        super().__init__()
        self.flat_value = flat_value

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        return SpeedPrediction(self.flat_value, self.flat_value, 0.1)


class SparseIceModels(AnalyticModels):
    """AnalyticModels as if trained down to mu 0.009 only: below it the flat speed is the
    edge's x sqrt(mu / 0.009), floored at 0.2 m/s and not vouched for where it falls under."""

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        if mu >= 0.009:
            return super().flat_max_speed(mu, turn_rad, delta_m)
        v = super().flat_max_speed(0.009, turn_rad, delta_m).value_mps * math.sqrt(mu / 0.009)
        return SpeedPrediction(max(v, 0.2), v, 0.0, False, "mu below trained", v >= 0.2)


class FastClimbModels(AnalyticModels):
    """Every climb needs at least 1.8 m/s (and may be taken up to 2.0)."""

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.8, 1.8, 0.0)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(2.0, 2.0, 0.0)


class SlowDescentModels(AnalyticModels):
    """Every descent is taken at 0.5 m/s at most."""

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        return SpeedPrediction(0.5, 0.5, 0.0)


class FlakyRampModels(AnalyticModels):
    """Ramps traversable the first `yes` times asked (the route estimate at reset), then not
    (a verdict that changed by the first tick)."""

    def __init__(self, yes: int):
        super().__init__()
        self.yes = yes

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        self.yes -= 1
        return 1.0 if self.yes >= 0 else 0.0


class OneQueryAtATime:
    """Wraps models, hiding their batched flat queries (`*_many`)."""

    def __init__(self, models: Any):
        self.models = models

    def __getattr__(self, name: str) -> Any:
        if name.endswith("_many"):
            raise AttributeError(name)
        return getattr(self.models, name)


# --- courses -------------------------------------------------------------------------------
# The paper's routing (the shortest path first): tests of replanning start on that path.
SHORTEST_FIRST = params_with(["routing.cost=distance"])


def course_of(
    paths: list[dict], mu: float = 1.0, delta: float = 1.0, walls: bool = False
) -> Course:
    """Returns a course of the given paths on one friction."""
    return build_course(
        parse_course(
            {"name": "t", "friction": mu, "deviation_m": delta, "walls": walls, "paths": paths}
        )
    )


def zoned_course_of(
    waypoints: list[list[float]],
    zone: list[list[float]],
    floor_mu: float = 1.0,
    zone_mu: float = 0.02,
    delta: float = 1.0,
) -> Course:
    """Returns an open course of one path on `floor_mu` with one zone of `zone_mu`."""
    spec = {
        "name": "zoned",
        "friction": floor_mu,
        "deviation_m": delta,
        "walls": False,
        "paths": [{"name": "p", "waypoints": waypoints}],
        "zones": [{"friction": zone_mu, "polygon": zone}],
    }
    return build_course(parse_course(spec))


def reset_planner(planner: AdaptivePlanner, course: Course) -> list[ResampledPath]:
    """Resets `planner` on what `course` tells the robot (`robot_map`), as the loop would,
    and returns the resampled paths."""
    paths = [ResampledPath.from_waypoints(p.waypoints_m, 0.1) for p in course.paths]
    planner.reset(course.robot_map(), paths)
    return paths


# --- driving without MuJoCo ----------------------------------------------------------------
def observation(
    x: float,
    y: float,
    yaw: float,
    path: ResampledPath,
    t: float = 0.0,
    v: float = 0.0,
    pose_age_s: float | None = None,
) -> Observation:
    """Returns what the planner sees at (x, y, yaw) at speed v (its nearest point on `path`;
    point 0 for a non-finite position); with `pose_age_s`, a pose that old."""
    i = path.nearest_index(x, y) if math.isfinite(x) and math.isfinite(y) else 0
    if pose_age_s is None:
        return Observation(t, x, y, 0.0, yaw, v, i, 0.0)
    return FaultyObservation(t, x, y, 0.0, yaw, v, i, 0.0, pose_age_s=pose_age_s)


def command_at(
    planner: AdaptivePlanner, path: ResampledPath, x: float, yaw: float, v: float
) -> float:
    """Returns the speed the planner commands at (x, 0) heading `yaw` at speed v."""
    speed, _ = planner(observation(x, 0.0, yaw, path, v=v))
    return speed


def envelope_at(
    course: Course, x: float, friction: str, corner_rule: str = "patch_distance"
) -> float:
    """Returns the command at (x, 0) heading along x at 2 m/s, under way at 2 m/s, with the
    analytic models and the given envelope friction and corner rule."""
    params = params_with([f"envelope_friction={friction}", f"corner_rule={corner_rule}"])
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = reset_planner(planner, course)
    planner.rolling_start(2.0)
    return command_at(planner, path, x, 0.0, 2.0)
