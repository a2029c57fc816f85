"""The adaptive planner as a whole: a tick's fallbacks and limits, and closed-loop MuJoCo
runs of its proactive behaviour (braking before turns and ramps, halting, replanning).

Each part has its own tests, named after its module: tests/test_planning_*.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import (
    SHORTEST_FIRST,
    STRAIGHT,
    AnalyticModels,
    BrokenModels,
    course_of,
    observation,
    reset_planner,
)

from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.planning.trace import BOUND_DOWNHILL, BOUND_FALLBACK, BOUND_HALT
from terrain_speed.sim.loop import Simulation
from terrain_speed.world.course import build_course, parse_course


# --- fallbacks and limits (no physics needed) -----------------------------------------------
@pytest.mark.parametrize("bad", ["x", "yaw", "speed", "index"])
def test_non_finite_observation_commands_a_stop_and_then_halts(bad):
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    ticks = round(planner.params.fallback.halt_s / planner.params.control_dt_s)
    for k in range(ticks):
        o = observation(1.0, 0.0, 0.0, path, t=0.02 * k, v=1.0)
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
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    bad = observation(math.nan, 0.0, 0.0, path)
    assert planner(bad)[0] == 0.0
    for k in range(planner.params.alignment.ticks + 1):
        v, _ = planner(observation(1.0, 0.0, 0.0, path, t=0.02 * (k + 1)))
    assert v == pytest.approx(2.0) and planner.halted is None


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_prediction_commands_a_stop(value):
    planner = AdaptivePlanner(BrokenModels(value))
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    v, w = planner(observation(1.0, 0.0, 0.0, path))
    assert v == 0.0 and math.isfinite(w)
    assert planner.decision_trace()["bound"] == [BOUND_FALLBACK]


def test_speed_never_exceeds_top_speed():
    planner = AdaptivePlanner(BrokenModels(7.5))
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    vs = [planner(observation(1.0, 0.0, 0.0, path, t=0.02 * k))[0] for k in range(30)]
    assert max(vs) == planner.params.top_speed_mps


# --- closed loop in MuJoCo -----------------------------------------------------------------
def test_stops_short_of_an_untraversable_ramp_with_no_alternative():
    far = {"at_m": 30.0, "length_m": 3.0, "angle_rad": 0.4}  # seen on the move (20 m range)
    course = course_of([{"name": "only", "waypoints": [[0, 0], [40, 0]], "ramps": [far]}], 0.09)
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
    bound = models.downhill_max_speed(mu=1.0, angle_rad=-0.6, length_m=1.0).value_mps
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
    course = course_of([{"name": "p", "waypoints": [[0, 0], list(corner), list(after)]}], mu, 1.0)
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
    course = course_of(
        [
            {"name": "main", "waypoints": [[0, 0], [40, 0]], "ramps": ramps},
            {"name": "detour", "waypoints": [[0, 0], [14, 0], [14, -8], [40, -8], [40, 0]]},
        ],
        mu=0.5,
    )
    # mu = 0.5 > 1.1 tan(0.4) = 0.46: traversable, no replanning.
    r_ok = Simulation(course).run(AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST))
    assert r_ok.success and r_ok.replans == 0 and r_ok.path_taken == "main"
    slippery = course.with_overrides(friction=0.09)
    r = Simulation(slippery).run(AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST))
    assert r.success, r.abort_reason
    assert r.replans == 1 and r.path_taken == "detour"
    assert r.traces["z_m"].max() < 0.3  # never climbed the ramp
