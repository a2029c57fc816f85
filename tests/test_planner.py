"""The adaptive planner: the math of eqs. (3)-(4) and the decision block, its fallbacks, its
replanning, and closed-loop MuJoCo runs of its proactive behaviour."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planner_helpers import course_of, reset_planner, zoned_course_of

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedPrediction
from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.planning.alignment import alignment_gate, friction_eps_rad
from terrain_speed.planning.envelope import braking_envelope, envelope_bound_mps
from terrain_speed.planning.guards import Runaway
from terrain_speed.planning.ramp_bounds import speed_decision
from terrain_speed.planning.reaction import turn_angle_rad
from terrain_speed.planning.terrain import split_mu_at
from terrain_speed.planning.trace import (
    BOUND_DOWNHILL,
    BOUND_FALLBACK,
    BOUND_HALT,
    BOUND_RUNAWAY,
    BOUND_SWITCH,
    BOUND_UPHILL,
    BOUND_UPHILL_MAX,
)
from terrain_speed.sim.loop import Simulation
from terrain_speed.world.course import Course, build_course, parse_course
from terrain_speed.world.geometry import ResampledPath

G_MPS2 = 9.81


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

    def ramp_traversable(self, length_m: float, angle_rad: float, mu: float) -> float:
        return 1.0 if angle_rad < 0 or mu >= 1.1 * math.tan(angle_rad) else 0.0

    def downhill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        v = 0.5 if abs(angle_rad) > 0.5 else 2.0
        return SpeedPrediction(v, v, 0.0)

    def uphill_min_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(0.2, 0.2, 0.0)

    def uphill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        v = 1.5 if abs(angle_rad) > 0.5 else 2.0
        return SpeedPrediction(v, v, 0.0)

    def braking_decel_mps2(self, mu: float) -> float:
        return G_MPS2 * min(mu, 0.85)


class NarrowBandModels(AnalyticModels):
    """Climbs need at least 1.5 m/s but flip above 1.0 m/s: an empty safe band."""

    def uphill_min_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.5, 1.5, 0.0)

    def uphill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.0, 1.0, 0.0)


class BrokenModels(AnalyticModels):
    """Returns a fixed flat value (NaN, inf, or faster than the vehicle)."""

    def __init__(self, flat_value: float):
        super().__init__()
        self.flat_value = flat_value

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        return SpeedPrediction(self.flat_value, self.flat_value, 0.1)


_course, _reset, _zoned = course_of, reset_planner, zoned_course_of


def _obs(x: float, y: float, yaw: float, path: ResampledPath, t: float = 0.0, v: float = 0.0):
    i = path.nearest_index(x, y) if math.isfinite(x) and math.isfinite(y) else 0
    return Observation(t, x, y, 0.0, yaw, v, i, 0.0)


# --- the math ------------------------------------------------------------------------------
def test_turn_scan_takes_the_largest_angle_up_to_the_lookahead():
    # A sharp turn near, a gentle one far: the sharp one sets theta (eq. 3, Fig. 5).
    heading = np.array([0.0, 0.0, 1.5, 1.5, 0.3, 0.3])
    assert turn_angle_rad(heading, 0.0) == pytest.approx(1.5)
    assert turn_angle_rad(heading[:2], 0.0) == 0.0
    # Wraps: headings either side of +-pi are 0.08 rad apart, not 6.2.
    assert turn_angle_rad(np.array([3.1]), -3.1) == pytest.approx(2 * math.pi - 6.2)
    assert turn_angle_rad(np.array([]), 1.0) == 0.0


def test_alignment_gate_holds_a_faster_speed_and_never_a_slower_one():
    assert alignment_gate(2.0, 1.0, aligned_ticks=3, required_ticks=10) == (1.0, True)
    assert alignment_gate(2.0, 1.0, aligned_ticks=10, required_ticks=10) == (2.0, False)
    assert alignment_gate(0.5, 1.0, aligned_ticks=0, required_ticks=10) == (0.5, False)


def test_speed_decision_block_bounds_and_conflicts():
    assert speed_decision(1.0, []) == (1.0, None, pytest.approx(math.nan, nan_ok=True))
    assert speed_decision(0.3, [(BOUND_UPHILL, 1.2)])[:2] == (1.2, BOUND_UPHILL)
    assert speed_decision(1.8, [(BOUND_UPHILL, 1.2)])[:2] == (1.8, None)  # already above
    assert speed_decision(1.8, [(BOUND_DOWNHILL, 0.6)])[:2] == (0.6, BOUND_DOWNHILL)
    # Uphill min 1.2 (nearest) vs a later downhill max 0.6: the nearer ramp wins.
    assert speed_decision(0.3, [(BOUND_UPHILL, 1.2), (BOUND_DOWNHILL, 0.6)])[0] == 1.2
    assert speed_decision(1.8, [(BOUND_DOWNHILL, 0.6), (BOUND_UPHILL, 1.2)])[0] == 0.6
    # A climb's band [min, max] (beyond the paper): too fast is lowered to the uphill max.
    climb = [(BOUND_UPHILL, 0.3), (BOUND_UPHILL_MAX, 1.5)]
    assert speed_decision(2.0, climb)[:2] == (1.5, BOUND_UPHILL_MAX)
    assert speed_decision(0.1, climb)[:2] == (0.3, BOUND_UPHILL)
    assert speed_decision(1.0, climb)[:2] == (1.0, None)


def test_braking_envelope_is_the_least_speed_that_still_brakes_in_time():
    grid = np.array([0.0, math.pi])
    curve = np.array([2.0, 0.2])  # turn speed falls linearly with theta
    theta = np.array([0.0, 0.0, math.pi / 2, math.pi])
    ahead = np.array([0.0, 1.0, 5.0, 9.0])
    v, k = braking_envelope(np.interp(theta, grid, curve), ahead, decel_mps2=0.1, margin_m=1.0)
    allowed = np.sqrt(np.array([2.0, 2.0, 1.1, 0.2]) ** 2 + 2 * 0.1 * np.array([0, 0, 4, 8]))
    # The sharp far turn binds, not the gentler near one: [2, 2, 1.42, 1.28].
    assert k == int(np.argmin(allowed)) == 3 and v == pytest.approx(allowed.min())
    # Within the margin the turn speed itself holds; the current point counts (ahead 0).
    v_now, k_now = braking_envelope(np.array([0.2, 2.0]), np.array([0.0, 3.0]), 1.0, 1.0)
    assert (v_now, k_now) == (pytest.approx(0.2), 0)
    assert envelope_bound_mps(1.0, 0.5, 2.0, 1.0) == 1.0  # inside the margin: the bound
    assert envelope_bound_mps(1.0, 3.0, 2.0, 1.0) == pytest.approx(math.sqrt(1.0 + 8.0))


def test_braking_envelope_with_a_deceleration_per_point_is_the_backward_pass():
    rng = np.random.default_rng(0)
    for _ in range(20):
        n = int(rng.integers(2, 60))
        ahead = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.5, n - 1)])
        v_turn = rng.uniform(0.1, 2.0, n)
        decel = rng.uniform(0.05, 8.0, n)  # from point k to point k + 1
        # Backward pass: the fastest speed at k that brakes to every later limit in time.
        v_sq = v_turn**2
        for k in range(n - 2, -1, -1):
            v_sq[k] = min(v_sq[k], v_sq[k + 1] + 2.0 * decel[k] * (ahead[k + 1] - ahead[k]))
        v, k_bind = braking_envelope(v_turn, ahead, decel, margin_m=0.0)
        assert v == pytest.approx(math.sqrt(v_sq[0]))
        assert v == pytest.approx(
            math.sqrt(v_turn[k_bind] ** 2 + 2 * (np.sum(decel[:k_bind] * np.diff(ahead)[:k_bind])))
        )
        # One deceleration everywhere: the same as the scalar form, with a margin too.
        for margin in (0.0, 0.7):
            same = braking_envelope(v_turn, ahead, np.full(n, 1.3), margin)
            assert same[0] == pytest.approx(braking_envelope(v_turn, ahead, 1.3, margin)[0])


def _grip_then_ice(corner_x: float, ice_from_x: float):  # type: ignore[no-untyped-def]
    """mu 1 up to `ice_from_x`, mu 0.02 after; a 90 deg corner at `corner_x` (delta 1 m)."""
    ice = [[ice_from_x, -5], [60, -5], [60, 40], [ice_from_x, 40]]
    return _zoned([[0, 0], [corner_x, 0], [corner_x, 30]], ice)


def _envelope_at(  # type: ignore[no-untyped-def]
    course, x: float, friction: str, corner_rule: str = "patch_distance"
) -> float:
    params = params_with([f"envelope_friction={friction}", f"corner_rule={corner_rule}"])
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = _reset(planner, course)
    planner.rolling_start(2.0)
    return _command_at(planner, path, x, 0.0, 2.0)


def test_the_envelope_brakes_on_grip_at_grips_rate_before_ice():
    # A corner on ice 14 m ahead: "lowest" brakes from here at the ice's rate (its
    # envelope allows sqrt(v_turn^2 + 2 a_ice (d - reach)) < 2 m/s), "per_point" brakes on
    # the grip up to the ice at the grip's rate, so it may still drive at the top speed.
    course = _grip_then_ice(corner_x=24.0, ice_from_x=18.0)
    p, models = PlannerParams(), AnalyticModels()
    a_ice = p.braking.safety_factor * models.braking_decel_mps2(0.02)
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.0).value_mps
    lowest = _envelope_at(course, 10.0, "lowest")
    assert lowest == pytest.approx(math.sqrt(v_ice**2 + 2 * a_ice * (14.0 - p.envelope_reach_m)))
    assert lowest < 2.0 == _envelope_at(course, 10.0, "per_point")
    # On the ice both read the same friction and allow the same.
    assert _envelope_at(course, 20.0, "per_point") == pytest.approx(
        _envelope_at(course, 20.0, "lowest")
    )
    # At the ice's edge "per_point" allows no more than braking on ice to the corner.
    edge = _envelope_at(course, 18.0, "per_point")
    assert edge <= math.sqrt(v_ice**2 + 2 * a_ice * (6.0 - p.envelope_reach_m)) + 1e-9


def test_a_track_on_ice_counts_as_the_vehicle_on_ice():
    # Along a zone's edge only the left track is on the ice (the centre line 0.05 m off it):
    # the envelope brakes and turns as if the whole vehicle were on it, not at grip's rate.
    def course(y_min: float):  # type: ignore[no-untyped-def]
        return _zoned([[0, 0], [25, 0], [25, 30]], [[10, y_min], [40, y_min], [40, 40], [10, 40]])

    edge, whole = (
        _envelope_at(course(0.05), 12.0, "per_point"),
        _envelope_at(course(-3), 12.0, "per_point"),
    )
    assert edge == pytest.approx(whole) and edge < 2.0
    assert _envelope_at(course(0.5), 12.0, "per_point") > edge  # both tracks clear of it


def _corner_course(zone):  # type: ignore[no-untyped-def]
    """mu 1, open delta 1.5 m; a 90 deg left corner at (20, 0); one mu 0.02 zone off the path."""
    return _zoned([[0, 0], [20, 0], [20, 20]], zone, delta=1.5)


def test_ice_off_the_path_but_within_delta_of_a_corner_makes_it_a_corner_on_ice():
    # The flat trials vouch for a turn on one mu wherever the vehicle may go taking it.
    models, p = AnalyticModels(), PlannerParams()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.5).value_mps
    outside = [[20.3, -5], [30, -5], [30, -0.3], [20.3, -0.3]]  # 0.3 m off both legs
    far = [[24, -9], [30, -9], [30, -4], [24, -4]]  # beyond delta
    at = 20.0 - p.envelope_reach_m
    assert _envelope_at(_corner_course(outside), at, "per_point") <= v_ice + 1e-9
    assert _envelope_at(_corner_course(far), at, "per_point") > v_ice + 0.3
    # Beside a straight it changes nothing: no turn is taken there.
    beside = [[2, 0.5], [12, 0.5], [12, 1.2], [2, 1.2]]
    assert _envelope_at(_corner_course(beside), 3.0, "per_point") == 2.0


def test_ice_within_delta_but_clear_of_a_narrower_corridor_is_not_met():
    # Ice 1.41 m from the corner (within delta 1.5 m): a vehicle kept within 0.91 m of the
    # path (1.41 m less the tyres' reach and the rings' spacing) never reaches it, and the
    # analytic model allows the top speed on mu 1 in that corridor; "disc" takes the ice.
    models = AnalyticModels()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.5).value_mps
    clear = [[21, -3], [24, -3], [24, -1], [21, -1]]
    at = 20.0 - PlannerParams().envelope_reach_m
    assert _envelope_at(_corner_course(clear), at, "per_point", "disc") <= v_ice + 1e-9
    assert _envelope_at(_corner_course(clear), at, "per_point") == pytest.approx(2.0)
    # 0.71 m from the corner the corridor short of it is 0.21 m: slower than the top speed,
    # still faster than the ice's (0.3 m off both legs it is the ice's: the test above).
    near = [[20.5, -3], [24, -3], [24, -0.5], [20.5, -0.5]]
    assert v_ice + 0.3 < _envelope_at(_corner_course(near), at, "per_point") < 1.5


class _OneQueryAtATime:
    """The shipped models without their batched flat queries (`*_many`)."""

    def __init__(self, models):  # type: ignore[no-untyped-def]
        self.models = models

    def __getattr__(self, name: str):  # type: ignore[no-untyped-def]
        if name.endswith("_many"):
            raise AttributeError(name)
        return getattr(self.models, name)


def test_batched_turn_curves_plan_what_one_query_at_a_time_plans():
    # The planner asks a turn curve's 584 flat queries in one batch where the models offer
    # it (`flat_max_speed_many`); the noise draws are the same, so is every command.
    from terrain_speed.learning.speed_models import LearnedSpeedModels

    course = _corner_course([[20.5, -3], [24, -3], [24, -0.5], [20.5, -0.5]])
    curves, commands = [], []
    for models in (LearnedSpeedModels.load(), _OneQueryAtATime(LearnedSpeedModels.load())):
        planner = AdaptivePlanner(models, PlannerParams())
        (path,) = _reset(planner, course)
        planner.rolling_start(2.0)
        commands.append([_command_at(planner, path, x, 0.0, 2.0) for x in (12.0, 16.0, 19.0)])
        speeds = planner.turn_speeds
        curves.append({mu: speeds.curve(mu) for mu in speeds.cached_mus})
    assert len(curves[0]) > 1 and curves[0].keys() == curves[1].keys()
    for mu, curve in curves[0].items():
        for mine, theirs in zip(curve, curves[1][mu], strict=True):
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
    assert min(commands[0]) < 1.0  # the corner's speed is in play
    np.testing.assert_allclose(commands[0], commands[1], rtol=0, atol=1e-9)
    # Each angle's repeats are its own: on noise-free models the curve is the model's.
    analytic = AnalyticModels()
    planner = AdaptivePlanner(analytic, PlannerParams())
    _reset(planner, course)
    curve = planner.turn_speeds.curve(0.3)
    assert curve is not None
    expected = [analytic.flat_max_speed(0.3, t, planner.delta_flat_m).value_mps for t in curve[0]]
    np.testing.assert_allclose(curve.speed_mps, np.minimum.accumulate(expected), atol=1e-12)


def _bend_course(kind: str):  # type: ignore[no-untyped-def]
    """mu 0.05, open, delta 0.5 m: 20 m straight along x, then a 90 deg left turn (a sharp
    corner, or an arc of 8 m radius in waypoints 0.1 m apart), or a sine of amplitude 2 m and
    wavelength 8 m (bends both ways, down to a radius of 0.8 m)."""
    if kind == "corner":
        pts = [[0.0, 0.0], [20.0, 0.0], [20.0, 15.0]]
    elif kind == "arc":
        a = np.linspace(0.0, math.pi / 2, 126)
        arc = np.c_[20.0 + 8.0 * np.sin(a), 8.0 - 8.0 * np.cos(a)]
        pts = [[0.0, 0.0], *arc.round(4).tolist(), [28.0, 23.0]]
    else:
        x = np.arange(20.0, 44.0, 0.1)
        pts = [[0.0, 0.0], *np.c_[x, 2.0 * np.sin((x - 20.0) * 2 * math.pi / 8)].round(4).tolist()]
    return _course([{"name": "p", "waypoints": pts}], 0.05, 0.5)


@pytest.mark.parametrize(
    ("kind", "at_m", "off_rad", "faster"),
    [("arc", 22.0, 0.0, True), ("arc", 22.0, 0.3, False), ("corner", 19.5, 0.0, False),
     ("sine", 22.0, 0.0, False)],
)  # fmt: skip
def test_arc_speed_takes_an_arc_at_its_friction_limit_and_nothing_else(kind, at_m, off_rad, faster):
    # On the 8 m arc the analytic flat speeds of the turn still to come bind at 1.89 m/s;
    # the arc's friction limit sqrt(mu g R) is 1.98 m/s, so with arc_speed nothing binds
    # below the top speed. A sharp corner, a heading off the path (a turn of its own) and
    # tight bends both ways keep the corner's speed.
    course = _bend_course(kind)
    commands = []
    for arc_speed in (False, True):
        planner = AdaptivePlanner(AnalyticModels(), params_with([f"arc_speed={arc_speed}"]))
        (path,) = _reset(planner, course)
        planner.rolling_start(2.0)
        i = int(np.searchsorted(path.s_m, at_m))
        x, y = path.points_m[i]
        speed, _ = planner(_obs(x, y, float(path.heading_rad[i]) + off_rad, path, v=2.0))
        commands.append(speed)
    assert commands[0] < 1.9
    if faster:
        assert commands[1] == pytest.approx(2.0)
    else:
        assert commands[1] == pytest.approx(commands[0])


@pytest.mark.parametrize(("ice_after_m", "on_ice"), [(0.5, True), (9.5, True), (12.0, False)])
def test_a_corner_on_grip_is_taken_at_the_ices_speed_when_ice_follows_it(ice_after_m, on_ice):
    # Ice within its look-ahead (10 m at mu 0.02 here) after the corner at (10, 0) makes it
    # a corner on ice: the vehicle leaving it meets the ice before it has settled. Ice 12 m
    # after it does not (it still binds, later: its points lie a 90 deg heading change away).
    zone = [[5, ice_after_m], [15, ice_after_m], [15, 40], [5, 40]]
    course = _zoned([[0, 0], [10, 0], [10, 30]], zone)
    p, models = PlannerParams(), AnalyticModels()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.0).value_mps
    planner = AdaptivePlanner(models, p)
    (path,) = _reset(planner, course)
    planner.rolling_start(2.0)
    v = _command_at(planner, path, 10.0 - p.envelope_reach_m, 0.0, 2.0)
    assert (v <= v_ice + 1e-9) is on_ice and v > 0.0, planner.decision_trace()["why"][-1]


# --- fallbacks and limits (no physics needed) -----------------------------------------------
STRAIGHT = [{"name": "s", "waypoints": [[0, 0], [30, 0]]}]


@pytest.mark.parametrize("bad", ["x", "yaw", "speed", "index"])
def test_non_finite_observation_commands_a_stop_and_then_halts(bad):
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = _reset(planner, _course(STRAIGHT))
    ticks = round(planner.params.fallback.halt_s / planner.params.control_dt_s)
    for k in range(ticks):
        o = _obs(1.0, 0.0, 0.0, path, t=0.02 * k, v=1.0)
        if bad == "x":
            o.x_m = math.nan
        elif bad == "yaw":
            o.yaw_rad = math.inf
        elif bad == "speed":
            o.speed_mps = math.nan
        else:
            o.path_index = 10**6
        v, w = planner(o)
        assert v == 0.0 and math.isfinite(w)
    assert planner.halted is not None and "fault" in planner.halted
    trace = planner.decision_trace()
    assert trace["bound"][0] == BOUND_FALLBACK and trace["why"][0]
    assert trace["bound"][-1] in (BOUND_FALLBACK, BOUND_HALT)


def test_a_transient_fault_stops_one_tick_only():
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = _reset(planner, _course(STRAIGHT))
    bad = _obs(math.nan, 0.0, 0.0, path)
    assert planner(bad)[0] == 0.0
    for k in range(planner.params.alignment.ticks + 1):
        v, _ = planner(_obs(1.0, 0.0, 0.0, path, t=0.02 * (k + 1)))
    assert v == pytest.approx(2.0) and planner.halted is None


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_prediction_commands_a_stop(value):
    planner = AdaptivePlanner(BrokenModels(value))
    (path,) = _reset(planner, _course(STRAIGHT))
    v, w = planner(_obs(1.0, 0.0, 0.0, path))
    assert v == 0.0 and math.isfinite(w)
    assert planner.decision_trace()["bound"] == [BOUND_FALLBACK]


def test_speed_never_exceeds_top_speed():
    planner = AdaptivePlanner(BrokenModels(7.5))
    (path,) = _reset(planner, _course(STRAIGHT))
    vs = [planner(_obs(1.0, 0.0, 0.0, path, t=0.02 * k))[0] for k in range(30)]
    assert max(vs) == planner.params.top_speed_mps


def test_alignment_check_delays_speeding_up_and_trace_says_why():
    # Eq. 4 as the paper has it (one epsilon): the friction rule is tested below.
    params = params_with(["traction_accel_share=inf", "alignment_eps_rule=fixed"])
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = _reset(planner, _course(STRAIGHT))
    n_a = planner.params.alignment.ticks
    # Parked, lined up with the path: not mid-swing, so the first tick may speed up.
    assert planner(_obs(0.0, 0.0, 0.0, path, t=0.0))[0] == 2.0
    planner.rolling_start(0.5)  # as if braked for a turn just passed
    # Misaligned by more than epsilon: the counter restarts and the speed is held...
    planner(_obs(1.0, 0.0, 0.5, path, t=0.02))
    trace = planner.decision_trace()
    assert trace["aligned_ticks"][-1] == 0 and trace["bound"][-1] == "alignment_hold"
    assert trace["cmd_speed_mps"][-1] == 0.5 and "tick" in trace["why"][-1]
    # ...until it has been aligned for n_a consecutive ticks.
    vs = [planner(_obs(1.0, 0.0, 0.0, path, t=0.04 + 0.02 * k))[0] for k in range(n_a)]
    assert vs[:-1] == [0.5] * (n_a - 1) and vs[-1] == 2.0
    assert planner.decision_trace()["bound"][-1] == "flat"


@pytest.mark.parametrize("mu, rises", [(1.0, True), (0.02, False)])
def test_friction_eps_counts_as_aligned_what_the_tyres_can_correct(mu, rises):
    # 0.3 rad off: outside the fixed epsilon (0.1 rad). Pure pursuit's correction at speed v
    # asks gain * v * 0.3 of lateral acceleration: on mu 1 far less than the tyres give, so
    # eq. 4 passes after n_a ticks; on mu 0.02 not, and the speed stays held.
    course = _course(STRAIGHT, mu=mu)
    for rule in ("fixed", "friction"):
        params = params_with([f"alignment_eps_rule={rule}"])
        planner = AdaptivePlanner(AnalyticModels(), params)
        (path,) = _reset(planner, course)
        planner(_obs(1.0, 0.0, 0.0, path, t=0.0))
        # As if a turn just passed had braked it and left it swinging (the count restarted).
        planner.rolling_start(0.2)
        n_a = params.alignment.ticks
        vs = [planner(_obs(1.0, 0.0, 0.3, path, t=0.02 * (k + 1)))[0] for k in range(n_a + 1)]
        assert vs[: n_a - 1] == [0.2] * (n_a - 1)
        assert (vs[-1] > 0.2) == (rises and rule == "friction"), (rule, vs)
    # The rule's epsilon (eq. 4 passes within the fixed one too): the correction's lateral
    # acceleration within sqrt(1 - 0.5^2) mu g, gain * v * e <= that ...
    planner = AdaptivePlanner(AnalyticModels(), params_with(["alignment_eps_rule=friction"]))
    (path,) = _reset(planner, course)
    on_path = _obs(1.0, 0.0, 0.0, path)
    terrain, delta = planner.terrain(0), planner.delta_flat_m
    eps = friction_eps_rad(terrain, 10, 2.0, on_path, delta, planner.params)
    room = planner.delta_flat_m
    assert eps == pytest.approx(min(math.sqrt(0.75) * mu * G_MPS2 / 4.0, 2.0 * room / 2.0))
    # ... and the drift while correcting, v e / gain, within the room left beside the path.
    beside = _obs(1.0, 0.5 * room, 0.0, path)
    slow = friction_eps_rad(terrain, 10, 0.1, beside, delta, planner.params)
    assert slow == pytest.approx(min(math.sqrt(0.75) * mu * G_MPS2 / 0.2, 2.0 * 0.5 * room / 0.1))


@pytest.mark.parametrize("rule, mu", [("fixed", 1.0), ("friction", 0.05)])
def test_a_vehicle_parked_off_heading_waits_for_eq_4(rule, mu):
    # 0.5 rad off at rest: eq. 4 holds it with one epsilon; the friction rule holds it where
    # pursuit's correction at the speed asked would slip (mu 0.05).
    planner = AdaptivePlanner(AnalyticModels(), params_with([f"alignment_eps_rule={rule}"]))
    (path,) = _reset(planner, _course(STRAIGHT, mu=mu))
    assert planner(_obs(0.0, 0.0, 0.5, path))[0] == 0.0
    assert planner.decision_trace()["bound"][-1] == "alignment_hold"


# --- replanning (no physics needed) ----------------------------------------------------------
RAMP_UP = {"at_m": 12.0, "length_m": 3.0, "angle_rad": 0.4}
# Back down before the shared goal: the course builder rejects paths whose ground differs
# where they meet.
RAMP_DOWN = {"at_m": 17.0, "length_m": 3.0, "angle_rad": -0.4}


def _blocked_main_course() -> Course:
    return _course(
        [
            {"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "long", "waypoints": [[0, 0], [0, 20], [25, 20], [25, 0]]},
            {"name": "detour", "waypoints": [[0, 0], [0, -10], [25, -10], [25, 0]]},
        ],
        mu=0.09,
    )


def test_replans_to_the_next_path_by_priority_when_a_ramp_is_untraversable():
    # The paper's route cost (distance, the default): start on the shortest path, switch
    # on sensing.
    course = _blocked_main_course()
    planner = AdaptivePlanner(AnalyticModels())
    paths = _reset(planner, course)
    assert course.by_priority() == [0, 2, 1]
    assert planner.active_path == 0
    planner(_obs(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 2  # the detour: next by length
    assert planner.halted is None
    assert any("replanned main -> detour" in e for e in planner.decision_trace()["events"])


def test_by_predicted_time_a_path_the_planner_would_refuse_ranks_last():
    # The same course by predicted time: main's climb (0.4 rad on mu 0.09) is
    # untraversable, so main is never started on; the detour (shorter than "long") is.
    planner = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    paths = _reset(planner, _blocked_main_course())
    assert planner.active_path == 2
    (ranked,) = [e for e in planner.decision_trace()["events"] if e.startswith("route by")]
    assert ranked.startswith("route by predicted time: detour") and ranked.endswith("main inf s")
    planner(_obs(0.0, -0.5, -math.pi / 2, paths[2]))
    assert planner.active_path == 2 and planner.halted is None
    assert not any("replanned" in e for e in planner.decision_trace()["events"])


def test_by_predicted_time_a_longer_path_on_grip_beats_a_corner_on_ice():
    # "short" (20 m) turns 90 deg on mu 0.01; "long" (24 m) turns twice on mu 1. By
    # distance the vehicle takes the icy corner; by predicted time the grippy detour.
    spec = {
        "name": "t",
        "friction": 1.0,
        "deviation_m": 1.0,
        "walls": False,
        "paths": [
            {"name": "short", "waypoints": [[0, 0], [10, 0], [10, 10]]},
            {"name": "long", "waypoints": [[0, 0], [0, 12], [10, 12], [10, 10]]},
        ],
        "zones": [{"friction": 0.01, "polygon": [[6, -3], [14, -3], [14, 4], [6, 4]]}],
    }
    course = build_course(parse_course(spec))
    by_distance = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=distance"]))
    _reset(by_distance, course)
    assert by_distance.active_path == 0
    by_time = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    _reset(by_time, course)
    assert by_time.active_path == 1
    short_s, long_s = by_time.route_time_s
    # Never faster than the top speed all the way; the icy corner costs more than 4 m.
    assert 24.0 / 2.0 < long_s < short_s


def test_route_cost_and_corner_rule_are_validated():
    with pytest.raises(ValueError, match="route_cost"):
        params_with(["route_cost=length"])
    with pytest.raises(ValueError, match="corner_rule"):
        params_with(["corner_rule=square"])


def test_a_switch_at_speed_onto_a_path_at_an_angle_brakes_first():
    # The detour leaves the start at 90 deg: at 1.5 m/s along main the vehicle brakes on
    # along main (a switch there would ask for the whole turn at the vehicle, with no
    # lead-in); at the creep speed it switches.
    course = _course(
        [
            {"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "detour", "waypoints": [[0, 0], [0, -10], [25, -10], [25, 0]]},
        ],
        mu=0.09,
    )
    planner = AdaptivePlanner(AnalyticModels())
    paths = _reset(planner, course)
    v, _ = planner(_obs(0.0, 0.0, 0.0, paths[0], v=1.5))
    trace = planner.decision_trace()
    assert (v, planner.active_path, trace["bound"][-1]) == (0.0, 0, BOUND_SWITCH)
    assert "to switch to detour" in trace["why"][-1] and planner.halted is None
    planner(_obs(0.0, 0.0, 0.0, paths[0], v=0.1))
    assert planner.active_path == 1 and planner.halted is None


def test_halts_when_no_path_within_half_delta():
    course = _course(
        [
            {"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "other", "waypoints": [[0, 0], [0, 10], [25, 10], [25, 0]]},
        ],
        mu=0.09,
    )
    planner = AdaptivePlanner(AnalyticModels())
    paths = _reset(planner, course)
    # At x = 3 m the other path is 3 m away (> delta/2 = 0.5 m): switching would violate delta.
    v, _ = planner(_obs(3.0, 0.0, 0.0, paths[0], v=1.0))
    assert v == 0.0 and planner.active_path == 0
    assert planner.halted is not None and "0.50 m" in planner.halted
    assert planner.decision_trace()["bound"][-1] == BOUND_HALT


class SparseIceModels(AnalyticModels):
    """AnalyticModels as if trained down to mu 0.009 only: below it the flat speed is the
    edge's x sqrt(mu / 0.009), floored at 0.2 m/s and not vouched for where it falls under."""

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        if mu >= 0.009:
            return super().flat_max_speed(mu, turn_rad, delta_m)
        v = super().flat_max_speed(0.009, turn_rad, delta_m).value_mps * math.sqrt(mu / 0.009)
        return SpeedPrediction(max(v, 0.2), v, 0.0, False, "mu below trained", v >= 0.2)


ICE_TURN = [[0, 0], [10, 0], [10, 10]]  # a 90 degree corner at 10 m


@pytest.mark.parametrize(("mu", "halts"), [(0.005, True), (0.009, False), (0.05, False)])
def test_a_turn_no_trial_vouches_for_is_refused_at_sensing_range(mu: float, halts: bool):
    course = _course([{"name": "main", "waypoints": ICE_TURN}], mu=mu)
    planner = AdaptivePlanner(SparseIceModels())
    path = _reset(planner, course)[0]
    v, _ = planner(_obs(0.0, 0.0, 0.0, path))
    assert (v == 0.0) == halts and (planner.halted is not None) == halts
    if halts:
        assert "turn at s=" in planner.halted and "not vouched for" in planner.halted
        assert "mu=0.005" in planner.halted
        assert planner.decision_trace()["bound"][-1] == BOUND_HALT


@pytest.mark.parametrize(
    ("waypoints", "delta_m", "halts"),
    [
        (ICE_TURN, 0.4, True),  # a 90 degree corner where no speed keeps within delta
        (ICE_TURN, 1.0, False),  # the same corner with room
        ([[0, 0], [10, 0], [20, 3]], 0.4, False),  # a 17 degree bend: feasible
        ([[0, 0], [30, 0]], 0.4, False),  # a straight
    ],
)
def test_a_turn_no_speed_keeps_within_delta_is_refused(waypoints, delta_m: float, halts: bool):
    """flat_feasible < 0.5 (here: turns of 45 deg or more below delta 0.5 m) makes the turn
    unvouched: refused at sensing range though the flat speed itself is in the trained range."""
    course = _course([{"name": "main", "waypoints": waypoints}], mu=0.5, delta=delta_m)
    planner = AdaptivePlanner(AnalyticModels(infeasible_below_delta_m=0.5))
    path = _reset(planner, course)[0]
    v, _ = planner(_obs(0.0, 0.0, 0.0, path))
    assert (planner.halted is not None) is halts, planner.halted
    assert (v == 0.0) is halts
    if halts:
        assert "turn at s=" in planner.halted and "not vouched for" in planner.halted
        assert "flat_feasible p=0.00" in planner.halted


def test_an_infeasible_turn_is_replanned_around():
    """The main path's 90 degree corners are infeasible at delta 0.4 m; a straight to the
    same goal is taken instead."""
    spec = {
        "name": "t",
        "friction": 0.5,
        "deviation_m": 0.4,
        "paths": [
            {"name": "main", "waypoints": [[0, 0], [10, 0], [10, 5], [30, 5]]},
            {"name": "straight", "waypoints": [[0, 0], [30, 5]]},
        ],
    }
    planner = AdaptivePlanner(AnalyticModels(infeasible_below_delta_m=0.5))
    paths = _reset(planner, build_course(parse_course(spec)))
    v, _ = planner(_obs(0.0, 0.0, math.atan2(5.0, 30.0), paths[0]))
    assert planner.active_path == 1 and planner.halted is None and v > 0.0


def test_a_straight_on_ice_is_vouched_for_and_driven():
    course = _course([{"name": "main", "waypoints": [[0, 0], [30, 0]]}], mu=0.005)
    planner = AdaptivePlanner(SparseIceModels())
    path = _reset(planner, course)[0]
    v, _ = planner(_obs(0.0, 0.0, 0.0, path))
    assert v > 0.0 and planner.halted is None


@pytest.mark.parametrize(
    ("zone_y", "waypoints", "mu_zone", "refused"),
    [
        (0.14, ICE_TURN, 0.005, True),  # the corner's outer side: one track on the ice
        (1.5, ICE_TURN, 0.005, False),  # the zone well clear of both tracks
        (0.14, ICE_TURN, 0.05, False),  # split, but the low side is in the trained range
        (0.14, [[0, 0], [20, 0]], 0.005, False),  # along the zone's edge without turning
    ],
)
def test_a_turn_with_one_track_on_untrained_ice_is_refused(zone_y, waypoints, mu_zone, refused):
    """Floor mu 0.9; a zone from 0.14 m left of the path (its edge between the centre line
    and the left track, half the track = 0.19 m), from x = 5 to 9.5, before a left turn."""
    zone = {
        "friction": mu_zone,
        "polygon": [[5, zone_y], [5, zone_y + 8], [9.5, zone_y + 8], [9.5, zone_y]],
    }
    course = build_course(
        parse_course(
            {
                "name": "split",
                "friction": 0.9,
                "deviation_m": 1.0,
                "walls": False,
                "paths": [{"name": "main", "waypoints": waypoints}],
                "zones": [zone],
            }
        )
    )
    planner = AdaptivePlanner(SparseIceModels())
    path = _reset(planner, course)[0]
    planner(_obs(0.0, 0.0, 0.0, path))
    assert (planner.halted is not None) is refused, planner.halted
    if refused:
        assert "split-mu turn at s=" in planner.halted and "not vouched for" in planner.halted


def test_an_unvouched_turn_far_ahead_is_refused_only_once_in_sight():
    course = _course([{"name": "main", "waypoints": [[0, 0], [60, 0], [60, 10]]}], mu=0.005)
    planner = AdaptivePlanner(SparseIceModels())
    path = _reset(planner, course)[0]
    assert planner(_obs(0.0, 0.0, 0.0, path))[0] > 0.0  # 60 m ahead: beyond the 20 m range
    assert planner(_obs(50.0, 0.0, 0.0, path, t=1.0, v=0.3))[0] == 0.0
    assert planner.halted is not None and "not vouched for" in planner.halted


def test_an_unvouched_turn_is_replanned_around():
    ice = {"friction": 0.005, "polygon": [[8, -2], [12, -2], [12, 2], [8, 2]]}
    wide = [[0, 0], [14, 0], [14, 10], [10, 10]]  # its corners lie on the mu 0.05 floor
    spec = {
        "name": "t",
        "friction": 0.05,
        "deviation_m": 1.0,
        "zones": [ice],
        "paths": [{"name": "main", "waypoints": ICE_TURN}, {"name": "wide", "waypoints": wide}],
    }
    course = build_course(parse_course(spec))
    planner = AdaptivePlanner(SparseIceModels())
    paths = _reset(planner, course)
    assert course.by_priority()[0] == 0
    v, _ = planner(_obs(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 1 and planner.halted is None and v > 0.0
    events = planner.decision_trace()["events"]
    assert any("replanned main -> wide (turn at s=" in e and "not vouched" in e for e in events)


@pytest.mark.parametrize(("reference", "turn_deg"), [("yaw", 45.0), ("yaw_and_path", 90.0)])
def test_a_yaw_swung_into_the_next_turn_does_not_hide_it(reference: str, turn_deg: float):
    # A 90 degree corner 3 m ahead on mu 0.05; the vehicle's yaw points half-way into it.
    # Against the yaw alone both legs look 45 degrees off (and the nearer one binds);
    # against the path too, the corner is 90 degrees and it binds.
    course = _course([{"name": "p", "waypoints": [[0, 0], [3, 0], [3, 10]]}], mu=0.05)
    planner = AdaptivePlanner(AnalyticModels(), params_with([f"turn_reference={reference}"]))
    path = _reset(planner, course)[0]
    planner(_obs(0.0, 0.0, math.radians(45.0), path))
    trace = planner.decision_trace()
    assert math.degrees(trace["theta_rad"][-1]) == pytest.approx(turn_deg, abs=2.0)


# --- closed loop in MuJoCo -----------------------------------------------------------------
def test_an_empty_climb_band_is_not_traversable_and_halts():
    climb = {"at_m": 15.0, "length_m": 1.0, "angle_rad": 0.6}
    course = _course([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}])
    planner = AdaptivePlanner(NarrowBandModels())
    path = _reset(planner, course)[0]
    v, _ = planner(_obs(0.0, 0.0, 0.0, path))
    assert v == 0.0 and planner.halted is not None
    assert "empty safe band: uphill min 1.50 > uphill max 1.00" in planner.halted
    judged = planner.decision_trace()["ramp_judgements"]["p/0"]
    assert judged["traversable"] is False and judged["probability"] == 1.0


def test_stops_short_of_an_untraversable_ramp_with_no_alternative():
    far = {"at_m": 30.0, "length_m": 3.0, "angle_rad": 0.4}  # seen on the move (20 m range)
    course = _course([{"name": "only", "waypoints": [[0, 0], [40, 0]], "ramps": [far]}], 0.09)
    result = Simulation(course).run(AdaptivePlanner(AnalyticModels()))
    assert result.halted and not result.flipped and not result.reached_goal
    assert "not traversable" in result.abort_reason
    assert result.traces["speed_mps"].max() > 1.0  # it was under way when it saw the ramp
    assert result.traces["x_m"].max() < far["at_m"]  # never drove onto it
    assert result.info["decisions"]["bound"][-1] == BOUND_HALT


def test_reaches_the_downhill_bound_at_the_ramp():
    down = {"at_m": 14.0, "length_m": 1.0, "angle_rad": -0.6}
    course = build_course(
        parse_course(
            {
                "name": "descent",
                "friction": 1.0,
                "deviation_m": 1.0,
                "walls": False,
                "start_elevation_m": 0.6,
                "paths": [{"name": "p", "waypoints": [[0, 0], [20, 0]], "ramps": [down]}],
            }
        )
    )
    models = AnalyticModels()
    result = Simulation(course).run(AdaptivePlanner(models))
    tr = result.traces
    assert result.success
    bound = models.downhill_max_speed(1.0, -0.6, 1.0).value_mps
    assert tr["speed_mps"][:200].max() > 1.9  # it was going fast before
    # When the front tyres reach the ramp edge (half the wheelbase plus a wheel radius ahead of
    # the centre, 0.23 m) the vehicle is at the bound; past it the nose tips and gravity
    # takes over. Slack: one tick of servo error, 0.05 m/s.
    at_ramp = int(np.argmax(tr["progress_m"] >= down["at_m"] - 0.23))
    assert tr["speed_mps"][at_ramp] <= bound + 0.05
    d = result.info["decisions"]
    assert BOUND_DOWNHILL in d["bound"]


LEG_M = 20.0


def _hairpin_run(mu: float, rule: str):  # type: ignore[no-untyped-def]
    corner = (LEG_M, 0.0)
    after = (LEG_M + LEG_M * math.cos(math.radians(135)), LEG_M * math.sin(math.radians(135)))
    course = _course([{"name": "p", "waypoints": [[0, 0], list(corner), list(after)]}], mu, 1.0)
    result = Simulation(course).run(
        AdaptivePlanner(AnalyticModels(), params_with([f"reaction_rule={rule}"]))
    )
    assert result.success, result.abort_reason
    return result


def _first_slowdown_before_corner_m(result) -> float:  # type: ignore[no-untyped-def]
    tr = result.traces
    fast = np.flatnonzero(tr["cmd_speed_mps"] >= 1.99)
    assert fast.size, "never reached top speed on the first leg"
    after = np.flatnonzero((tr["cmd_speed_mps"] < 1.99) & (np.arange(len(tr["x_m"])) > fast[0]))
    return LEG_M - float(tr["progress_m"][after[0]])


def test_table_rule_slows_before_a_turn_earlier_on_low_mu():
    # A 135 deg turn. Table I: L = 2.5 m at mu = 1, 5 m at mu = 0.09; the slow-down starts
    # when the turn enters the look-ahead (within a path spacing and a tick of travel).
    high = _first_slowdown_before_corner_m(_hairpin_run(1.0, "table"))
    low = _first_slowdown_before_corner_m(_hairpin_run(0.09, "table"))
    assert low > high
    assert high == pytest.approx(2.5, abs=0.3) and low == pytest.approx(5.0, abs=0.3)


@pytest.mark.parametrize("mu", [1.0, 0.09])
def test_envelope_rule_brakes_from_the_braking_distance_and_is_slow_at_the_turn(mu):
    # The envelope starts braking where sqrt(v_turn^2 + 2 a (d - reach)) falls below top
    # speed, a = safety factor x the stopping deceleration, and the vehicle (not only the
    # command) is down to the turn speed where pure pursuit starts turning.
    p, models = PlannerParams(), AnalyticModels()
    a = p.braking.safety_factor * models.braking_decel_mps2(mu)
    v_turn = models.flat_max_speed(mu, math.radians(135), 1.0).value_mps
    expected = p.envelope_reach_m + (1.99**2 - v_turn**2) / (2 * a)
    result = _hairpin_run(mu, "envelope")
    # Slack: a path spacing plus one tick of travel at top speed (0.1 + 0.04 m).
    assert _first_slowdown_before_corner_m(result) == pytest.approx(expected, abs=0.15)
    tr = result.traces
    at_turn = int(np.argmax(tr["progress_m"] >= LEG_M - p.pursuit.horizon_m))
    # Slack: the servo's tracking error of one tick, 0.05 m/s.
    assert tr["speed_mps"][at_turn] <= v_turn + 0.05


def test_replanned_run_in_mujoco_records_the_switch():
    # The ramps are seen 20 m ahead at s = 6 m, before the detour leaves the main path at 14 m.
    ramps = [
        {"at_m": 26.0, "length_m": 3.0, "angle_rad": 0.4},
        {"at_m": 31.0, "length_m": 3.0, "angle_rad": -0.4},
    ]
    course = _course(
        [
            {"name": "main", "waypoints": [[0, 0], [40, 0]], "ramps": ramps},
            {"name": "detour", "waypoints": [[0, 0], [14, 0], [14, -8], [40, -8], [40, 0]]},
        ],
        mu=0.5,
    )
    # mu = 0.5 > 1.1 tan(0.4) = 0.46: traversable, no replanning.
    r_ok = Simulation(course).run(AdaptivePlanner(AnalyticModels()))
    assert r_ok.success and r_ok.replans == 0 and r_ok.path_taken == "main"
    slippery = course.with_overrides(friction=0.09)
    r = Simulation(slippery).run(AdaptivePlanner(AnalyticModels()))
    assert r.success, r.abort_reason
    assert r.replans == 1 and r.path_taken == "detour"
    assert r.traces["z_m"].max() < 0.3  # never climbed the ramp


def test_planner_params_are_frozen():
    with pytest.raises(AttributeError):
        PlannerParams().sensing_range_m = 1.0  # type: ignore[misc]


# --- ramp entry (beyond the paper: the ramp trials approach straight on) ---------------------
def _ramp_course():
    climb = {"at_m": 10.0, "length_m": 1.0, "angle_rad": 0.3}
    down = {"at_m": 14.0, "length_m": 1.0, "angle_rad": -0.3}
    return _course([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb, down]}])


def _command_at(planner: AdaptivePlanner, path: ResampledPath, x: float, yaw: float, v: float):
    speed, _ = planner(_obs(x, 0.0, yaw, path, v=v))
    return speed


def test_the_traction_ramp_rises_slower_while_eq4_withholds_a_speed_up():
    """Target 1.5 m/s held by eq. 4 (heading 0.5 rad off), command and speed at 0.5 on mu 1:
    the ramp rises by `misaligned_ramp_share` of one tick's mu g (0.196 m/s at share 1)."""
    course = _course([{"name": "p", "waypoints": [[0, 0], [30, 0]]}], 1.0, 3.0)
    tick = 9.81 * 0.02
    for share in (1.0, 0.5, 0.0):
        planner = AdaptivePlanner(AnalyticModels(), params_with([f"misaligned_ramp_share={share}"]))
        (path,) = _reset(planner, course)
        _command_at(planner, path, 2.0, 0.5, 0.5)  # the first tick passes eq. 4 parked
        planner.rolling_start(0.5, target_mps=1.5)
        v = _command_at(planner, path, 2.0, 0.5, 0.5)
        assert planner.decision_trace()["bound"][-1] in ("alignment_hold", "traction")
        assert v == pytest.approx(0.5 + share * tick), share
    with pytest.raises(ValueError, match="misaligned_ramp_share"):
        params_with([f"misaligned_ramp_share={1.5}"])


def test_a_ramp_is_approached_at_a_crawl_when_not_lined_up_with_it():
    params = PlannerParams()
    planner = AdaptivePlanner(AnalyticModels(), params)
    course = _ramp_course()
    (path,) = _reset(planner, course)
    planner.rolling_start(1.0)  # arriving at 1 m/s
    # 1 m before the climb, 0.2 rad off its heading: at most the crawl speed.
    speeds = [_command_at(planner, path, 9.0, 0.2, 1.0) for _ in range(3)]
    assert max(speeds) <= params.ramps.entry_crawl_mps + 1e-9
    # The first tick brakes from the arriving 1 m/s because of the ramp entry; later ticks
    # are held there by the alignment check as well.
    assert planner.decision_trace()["bound"][0] == "ramp_entry"
    # Lined up at the same place: the crawl cap is gone (the band allows more).
    planner2 = AdaptivePlanner(AnalyticModels(), params)
    (path2,) = _reset(planner2, course)
    aligned = max(_command_at(planner2, path2, 9.0, 0.0, 1.0) for _ in range(20))
    assert aligned > params.ramps.entry_crawl_mps


def test_no_speed_up_on_a_ramp():
    planner = AdaptivePlanner(AnalyticModels(), PlannerParams())
    (path,) = _reset(planner, _ramp_course())
    # Slow at the ramp's start, then on the ramp with the flat network wanting top speed.
    planner.rolling_start(0.4)  # the command at the ramp
    speeds = [_command_at(planner, path, 10.2 + 0.02 * k, 0.0, 0.4) for k in range(30)]
    assert max(speeds) <= 0.4 + 1e-9


def test_brakes_so_it_could_stop_at_the_goal():
    params = PlannerParams()
    assert params.envelope.stop_at_goal
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = _reset(planner, _course([{"name": "p", "waypoints": [[0, 0], [30, 0]]}], mu=0.01))
    planner.rolling_start(2.0)
    near = _command_at(planner, path, 29.0, 0.0, 1.0)  # 1 m before the goal
    a = params.braking.safety_factor * AnalyticModels().braking_decel_mps2(0.01)
    assert near <= math.sqrt(2.0 * a * 1.0) + 1e-6
    far = AdaptivePlanner(AnalyticModels(), params)
    (path_far,) = _reset(far, _course([{"name": "p", "waypoints": [[0, 0], [300, 0]]}], mu=0.01))
    far.rolling_start(2.0)
    assert _command_at(far, path_far, 29.0, 0.0, 1.0) > near
    # At (or, with a noisy pose, past) the path's end it still creeps on into the goal radius.
    planner.rolling_start(0.2)
    assert _command_at(planner, path, 30.0, 0.0, 0.2) == pytest.approx(params.alignment.creep_mps)


class FastClimbModels(AnalyticModels):
    """Every climb needs at least 1.8 m/s (and may be taken up to 2.0)."""

    def uphill_min_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(1.8, 1.8, 0.0)

    def uphill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(2.0, 2.0, 0.0)


def _first_judgement(models, course):  # type: ignore[no-untyped-def]
    """Returns (planner, the judgement of path p's first ramp) after one tick from rest at 0."""
    planner = AdaptivePlanner(models)
    path = _reset(planner, course)[0]
    planner(_obs(0.0, 0.0, 0.0, path))
    return planner, planner.decision_trace()["ramp_judgements"]["p/0"]


def _descent_course(mu, down, waypoints, start_m, zones=()):  # type: ignore[no-untyped-def]
    return build_course(
        parse_course(
            {
                "name": "descent",
                "friction": mu,
                "deviation_m": 1.0,
                "walls": False,
                "start_elevation_m": start_m,
                "paths": [{"name": "p", "waypoints": waypoints, "ramps": [down]}],
                "zones": list(zones),
            }
        )
    )


def test_a_climb_whose_minimum_cannot_be_reached_in_the_room_left_is_refused():
    # From rest, 3 m before the ramp: at the braking deceleration used as acceleration
    # (mu 0.5: a = 0.7 g 0.5 = 3.4 m/s^2) the 3 - 1.5 m run-up reaches 3.2 m/s; on mu 0.1 (a =
    # 0.69 m/s^2) only 1.4 m/s, short of the 1.8 m/s the climb needs.
    climb = {"at_m": 3.0, "length_m": 1.0, "angle_rad": 0.05}
    for mu, refused in ((0.5, False), (0.1, True)):
        course = _course([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], mu)
        planner, judged = _first_judgement(FastClimbModels(), course)
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "from 0.00 m/s the 3.0 m left reach only" in judged["reason"]
            assert planner.halted is not None


@pytest.mark.parametrize(
    ("mu", "ramp_mu", "angle", "length", "refused"),
    [
        (1.0, None, -0.6, 3.0, ""),  # friction holds the vehicle: it leaves at the downhill bound
        # Slides: sqrt(0.5^2 + 2 g 1.5 (0.64 - 0.15)) = 3.8 m/s > 2, onto the ramp's own mu
        # and straight ground, as the ramp trials ran out: what they vouch for.
        (0.2, None, -0.7, 1.5, ""),
        # The same slide from a mu 0.2 patch onto mu 0.78: more grip than any trial's run-out.
        (0.78, 0.2, -0.7, 1.5, "more grip than the ramp's 0.2"),
        (0.5, None, -0.6, 0.5, ""),  # slides a little: 1.6 m/s, and nothing but straight after
    ],
)
def test_a_descent_left_faster_than_the_top_speed_needs_the_trials_run_out(
    mu, ramp_mu, angle, length, refused
):
    down = {"at_m": 10.0, "length_m": length, "angle_rad": angle}
    zones = []
    if ramp_mu is not None:  # covers the ramp up to 5 cm before its end
        x1 = 10.0 + length * math.cos(angle) - 0.05
        zones = [{"friction": ramp_mu, "polygon": [[9.0, -3], [x1, -3], [x1, 3], [9.0, 3]]}]
    course = _descent_course(mu, down, [[0, 0], [30, 0]], 3.0, zones)
    _, judged = _first_judgement(AnalyticModels(), course)
    assert judged["traversable"] is (not refused), judged["reason"]
    if refused:
        assert "slides off the descent at 3.8" in judged["reason"]
        assert refused in judged["reason"]


def test_a_descent_left_faster_than_the_top_speed_needs_room_before_the_next_ramp():
    # Left at 3.8 m/s on mu 0.2 (see above), braking back to 2 m/s takes > 2 m: a climb 1 m
    # after the descent is met faster than any flat trial drove; 20 m after, it is not.
    down = {"at_m": 10.0, "length_m": 1.5, "angle_rad": -0.7}
    end = 10.0 + 1.5 * math.cos(0.7)
    for gap_m, refused in ((1.0, True), (20.0, False)):
        climb = {"at_m": end + gap_m, "length_m": 0.5, "angle_rad": 0.05}
        course = build_course(
            parse_course(
                {
                    "name": "two ramps",
                    "friction": 0.2,
                    "deviation_m": 1.0,
                    "walls": False,
                    "start_elevation_m": 3.0,
                    "paths": [
                        {"name": "p", "waypoints": [[0, 0], [50, 0]], "ramps": [down, climb]}
                    ],
                }
            )
        )
        _, judged = _first_judgement(AnalyticModels(), course)
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "of braking before ramp 1" in judged["reason"]


def test_a_vehicle_short_of_a_climbs_minimum_near_it_is_not_let_onto_it():
    """Within the entry window but not within the envelope margin of a climb that needs
    1.8 m/s (mu 0.5: a = 3.4 m/s^2), a vehicle at 0.3 m/s 1 m before it reaches 2.6 m/s: on
    it goes; at 0.3 m/s on mu 0.1 (a = 0.69 m/s^2) it reaches 1.2: after 5 ticks, halted.
    Within the margin the speed lags the command, and nothing is decided there."""
    params = PlannerParams()
    climb = {"at_m": 10.0, "length_m": 1.0, "angle_rad": 0.05}
    for mu, x, halts in ((0.5, 9.0, False), (0.1, 9.0, True), (0.1, 9.7, False)):
        course = _course([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], mu)
        planner = AdaptivePlanner(FastClimbModels(), params)
        (path,) = _reset(planner, course)
        _command_at(planner, path, 0.0, 0.0, 0.0)  # judged from the start: reachable
        for _ in range(params.ramps.climb_short_ticks):
            _command_at(planner, path, x, 0.0, 0.3)
        assert (planner.halted is not None) is halts, planner.halted
        if halts:
            assert "not reachable (climb needs 1.80 m/s but at 0.30 m/s" in str(planner.halted)


class SlowDescentModels(AnalyticModels):
    """Every descent is taken at 0.5 m/s at most."""

    def downhill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return SpeedPrediction(0.5, 0.5, 0.0)


def test_a_sliding_descent_before_a_sharp_turn_is_refused():
    # 1 m at -0.3 rad on mu 0.2 is left at sqrt(0.5^2 + 2 g (0.296 - 0.191)) = 1.52 m/s: a
    # 120 degree turn 1.5 m after it allows 0.7 m/s there (no room to brake); the same descent
    # with straight ground after it is fine.
    down = {"at_m": 10.0, "length_m": 1.0, "angle_rad": -0.3}
    corner = 10.0 + math.cos(0.3) + 1.5
    turn_back = [corner + 20.0 * math.cos(math.radians(120)), 20.0 * math.sin(math.radians(120))]
    for waypoints, refused in (
        ([[0, 0], [40, 0]], False),
        ([[0, 0], [corner, 0], turn_back], True),
    ):
        course = _descent_course(0.2, down, waypoints, 1.0)
        _, judged = _first_judgement(SlowDescentModels(), course)
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "descent exit needs 1.52 m/s" in judged["reason"]


def test_standing_still_under_a_command_caps_the_yaw_rate_for_a_while():
    """Pinned (a turn's inner wheels braking on grip, the outer ones spinning on ice): after
    1 s without moving under >= 0.2 m/s, |omega| is capped so the inner wheels turn at half
    the speed, for 1 s; a vehicle that moves is never capped."""
    from terrain_speed.planning.settings import VEHICLE_TRACK_M

    course = _course([{"name": "p", "waypoints": [[0, 0], [0.5, 0], [0.5, 20]]}], 1.0, 3.0)
    planner = AdaptivePlanner(AnalyticModels())
    path = _reset(planner, course)[0]
    # Beside the corner, facing away from the path: pursuit asks for a hard turn.
    caps = []
    for tick in range(150):
        v, w = planner(_obs(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.0))
        caps.append((v, w))
    speeds = [v for v, _ in caps]
    assert max(speeds) >= 0.2  # the creep keeps a command on while it stands still
    limited = [
        i
        for i, (v, w) in enumerate(caps)
        if v > 0 and abs(w) == pytest.approx(2.0 * 0.5 * v / VEHICLE_TRACK_M)
    ]
    assert limited and 45 <= limited[0] <= 110, limited[:3]
    assert any("unpin" in e for e in planner.decision_trace()["events"])
    # Moving: never capped.
    planner = AdaptivePlanner(AnalyticModels())
    path = _reset(planner, course)[0]
    for tick in range(150):
        planner(_obs(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.3))
    assert not any("unpin" in e for e in planner.decision_trace()["events"])


@pytest.mark.parametrize("split", [True, False])
def test_grinding_on_split_mu_counts_as_standing_still(split: bool):
    """Creeping at 0.08 m/s (over the 0.05 m/s of standing still, under half the command)
    without turning: on split mu that is grinding and is unpinned; on uniform mu it is not
    (a creeping vehicle lags its command on ice too)."""
    zone = {"friction": 0.05, "polygon": [[-3, 0], [3, 0], [3, 2], [-3, 2]]}
    spec = {
        "name": "t",
        "friction": 1.0,
        "deviation_m": 3.0,
        "zones": [zone] if split else [],
        "paths": [{"name": "p", "waypoints": [[0, 0], [0.5, 0], [0.5, 20]]}],
    }
    planner = AdaptivePlanner(AnalyticModels())
    path = _reset(planner, build_course(parse_course(spec)))[0]
    for tick in range(150):  # facing away from the path: a hard turn asked, none made
        planner(_obs(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.08))
    unpinned = any("unpin" in e for e in planner.decision_trace()["events"])
    assert unpinned == split


def _edge_course(zone_mu: float):  # type: ignore[no-untyped-def]
    """Floor mu 0.03; a zone of `zone_mu` under the right track of a vehicle driving along y=0."""
    zone = [[0, -0.05], [30, -0.05], [30, -3], [0, -3]]
    return _zoned([[0, 0], [30, 0]], zone, floor_mu=0.03, zone_mu=zone_mu, delta=2.0)


@pytest.mark.parametrize(
    ("zone_mu", "speed_mps", "last_speed_mps", "stops"),
    [
        (0.6, 0.9, 0.85, True),  # split mu, 0.4 m/s over the command and speeding up
        (0.03, 0.9, 0.85, False),  # the same on uniform mu (no zone to speak of)
        (0.6, 0.9, 0.95, False),  # over the command but slowing: braking to it
        (0.6, 0.75, 0.7, False),  # speeding up, but within the excess of the command
        (0.6, -0.4, -0.35, True),  # backwards (the grippy inner track turning back) and falling
        (0.6, -0.2, -0.15, False),  # backwards, but slower than the excess
    ],
)
def test_a_vehicle_pushed_faster_than_commanded_on_split_mu_stops(
    zone_mu, speed_mps, last_speed_mps, stops
):
    params = PlannerParams()
    course = _edge_course(zone_mu)
    events: list[str] = []
    guard = Runaway(params, lambda o: split_mu_at(course, o.x_m, o.y_m, o.yaw_rad), events.append)

    def at(v: float) -> Observation:
        return Observation(0.0, 5.1, 0.0, 0.0, 0.0, v, 51, 0.0)

    why = guard.check(at(speed_mps), previous_mps=0.5, last_speed_mps=last_speed_mps, on_ramp=False)
    assert bool(why) is stops
    if not stops:
        return
    assert "runaway" in events[-1]
    # Stopped for runaway.stop_s whatever it then measures, then it goes on.
    ticks = round(params.runaway.stop_s / params.control_dt_s)
    for _ in range(ticks - 1):
        assert guard.check(at(0.3), 0.0, 0.3, on_ramp=False)
    assert guard.check(at(0.0), 0.0, 0.3, on_ramp=False) == ""
    # Off split mu, or on a ramp (where gravity may push), it never fires.
    assert guard.check(at(speed_mps), 0.5, last_speed_mps, on_ramp=True) == ""


def test_the_planner_stops_for_a_runaway_and_then_goes_on():
    params = PlannerParams()
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = _reset(planner, _edge_course(0.6))
    planner(_obs(5.0, 0.0, 0.0, path, v=0.0))
    planner.rolling_start(0.5)
    v, w = planner(_obs(5.1, 0.0, 0.0, path, v=0.9))  # pushed 0.4 m/s over the command
    trace = planner.decision_trace()
    assert (v, w) == (0.0, 0.0) and trace["bound"][-1] == BOUND_RUNAWAY
    ticks = round(params.runaway.stop_s / params.control_dt_s)
    for _ in range(ticks - 1):
        assert planner(_obs(5.1, 0.0, 0.0, path, v=0.3))[0] == 0.0
    assert planner(_obs(5.1, 0.0, 0.0, path, v=0.0))[0] > 0.0


def _open_course(paths: list[dict], zones: list[dict]) -> Course:
    """Returns open ground on mu 1 (delta 2 m) with the given paths and zones."""
    spec = {"name": "t", "friction": 1.0, "deviation_m": 2.0, "walls": False}
    return build_course(parse_course({**spec, "paths": paths, "zones": zones}))


def test_on_split_mu_at_the_start_a_path_off_the_heading_ranks_last():
    # "turn" starts 90 deg off the vehicle's heading and is predicted faster than
    # "straight" (no corner on ice); the start has one track on ice. By predicted time the
    # planner would pivot there; on split mu it keeps the path it faces.
    course = _open_course(
        [
            {"name": "straight", "waypoints": [[0, 0], [10, 0], [10, 10]]},
            {"name": "turn", "waypoints": [[0, 0], [0, 10], [10, 10]]},
        ],
        [
            {"friction": 0.01, "polygon": [[-3, -0.05], [3, -0.05], [3, -3], [-3, -3]]},
            {"friction": 0.01, "polygon": [[7, -3], [13, -3], [13, 3], [7, 3]]},
        ],
    )
    planner = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    paths = _reset(planner, course)
    assert planner.active_path == 1  # by predicted time, at reset
    planner(_obs(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 0
    assert any("start on split mu" in e for e in planner.decision_trace()["events"])
    # Once: a replan made later (here by hand) is not undone by the start's ranking.
    planner.active_path = 1
    planner(_obs(0.0, 0.0, math.pi / 2, paths[1], t=0.02))
    assert planner.active_path == 1
    # Facing "turn", it starts on it.
    facing = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    paths = _reset(facing, course)
    facing(_obs(0.0, 0.0, math.pi / 2, paths[1]))
    assert facing.active_path == 1


class FlakyRampModels(AnalyticModels):
    """Ramps traversable the first `yes` times asked (the route estimate at reset), then not
    (a verdict that changed by the first tick)."""

    def __init__(self, yes: int):
        super().__init__()
        self.yes = yes

    def ramp_traversable(self, length_m: float, angle_rad: float, mu: float) -> float:
        self.yes -= 1
        return 1.0 if self.yes >= 0 else 0.0


def test_a_replan_on_the_first_tick_is_not_undone_by_the_start_ranking():
    course = _open_course(
        [
            {"name": "a", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "b", "waypoints": [[0, 0], [0, 6], [25, 6], [25, 0]]},
        ],
        [{"friction": 0.01, "polygon": [[-3, -0.05], [0.3, -0.05], [0.3, -3], [-3, -3]]}],
    )
    planner = AdaptivePlanner(FlakyRampModels(yes=2), params_with(["route_cost=time"]))
    paths = _reset(planner, course)
    assert planner.active_path == 0
    planner(_obs(0.0, 0.0, 0.0, paths[0]))  # a's climb is now refused: onto b, once
    assert planner.active_path == 1 and planner.halted is None


def test_params_with_applies_overrides_by_type_and_names_bad_ones():
    p = params_with(["alignment_ticks=0", "pursuit.gain=1.5", "envelope.stop_at_goal=false"])
    assert (p.alignment.ticks, p.pursuit.gain, p.envelope.stop_at_goal) == (0, 1.5, False)
    assert params_with([]) == PlannerParams()
    assert params_with(["reaction_rule=table"]).reaction.rule == "table"
    assert params_with(["reaction.rule=table"]) == params_with(["reaction_rule=table"])
    with pytest.raises(ValueError) as info:
        params_with(["warp=1", "alignment_eps_rad=nan", "pursuit.nope=2", "gain"])
    text = str(info.value)
    for part in ("'warp'", "alignment_eps_rad", "pursuit.nope", "NAME=VALUE"):
        assert part in text
    with pytest.raises(ValueError, match="reaction_rule"):
        params_with(["reaction_rule=guess"])


@pytest.mark.parametrize("mu", [1.0, 0.1])
def test_the_command_rises_at_most_mu_g_and_falls_at_once(mu):
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = _reset(planner, _course(STRAIGHT, mu=mu))
    vs = [planner(_obs(1.0, 0.0, 0.0, path, t=0.02 * k))[0] for k in range(5)]
    step = planner.params.traction.accel_share * mu * 9.81 * planner.params.control_dt_s
    assert np.diff([0.0, *vs]) == pytest.approx([step] * 5)
    trace = planner.decision_trace()
    assert trace["bound"][-1] == "traction" and "mu g" in trace["why"][-1]
    slow = AdaptivePlanner(BrokenModels(0.5))  # every network says 0.5 m/s
    (path,) = _reset(slow, _course(STRAIGHT, mu=mu))
    slow.rolling_start(2.0)  # as if at top speed: the lower speed is taken at once
    assert slow(_obs(1.0, 0.0, 0.0, path))[0] == pytest.approx(0.5)


def test_eq_4_holds_the_target_and_the_ramp_goes_on_to_it():
    """Once eq. 4 has let the target rise, misaligned ticks hold the target, not the ramp:
    under odometry noise eq. 4 passes for single ticks, and holding the ramping command
    would let it rise by one tick's worth per pass."""
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = _reset(planner, _course(STRAIGHT, mu=0.1))
    step = planner.params.traction.accel_share * 0.1 * 9.81 * planner.params.control_dt_s
    vs = [planner(_obs(1.0, 0.0, 0.0, path))[0]]  # parked and aligned: the target is 2 m/s
    for k in range(9):
        yaw = 0.5 if k % 2 == 0 else 0.0  # misaligned every other tick
        vs.append(planner(_obs(1.0, 0.0, yaw, path, t=0.02 * (k + 1)))[0])
    assert np.diff([0.0, *vs]) == pytest.approx([step] * 10)
    # The ramp starts from the measured speed when the vehicle is faster than the command.
    fast = planner(_obs(1.0, 0.0, 0.0, path, t=0.3, v=1.0))[0]
    assert fast == pytest.approx(1.0 + step)


def test_the_traction_limit_reads_the_lowest_mu_under_the_tyres():
    """A vehicle whose centre has just left an icy patch still has its rear tyres on it."""
    ice = {"friction": 0.05, "polygon": [[0, -2], [5, -2], [5, 2], [0, 2]]}
    course = build_course(
        parse_course(
            {
                "name": "t",
                "friction": 1.0,
                "deviation_m": 1.0,
                "walls": False,
                "paths": STRAIGHT,
                "zones": [ice],
            }
        )
    )
    dt = PlannerParams().control_dt_s
    for x, mu in ((5.1, 0.05), (5.5, 1.0)):  # 0.1 m past the patch: rear tyres on it
        planner = AdaptivePlanner(AnalyticModels())
        (path,) = _reset(planner, course)
        v = planner(_obs(x, 0.0, 0.0, path))[0]
        assert v == pytest.approx(mu * 9.81 * dt), x
