"""The adaptive planner on bad odometry and awkward climbs: stale poses slow it and then stop
it, a climb's minimum has an energy floor and must fit the turns around it, and the same run
gives the same result (the models' noise restarts at reset)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import G_MPS2, STRAIGHT, SimpleModels, course_of, observation, reset_planner

from terrain_speed.control.controller import Observation
from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, PlannerParams
from terrain_speed.planning.ramps import climb_energy_speed_mps
from terrain_speed.planning.trace import BOUND_FALLBACK, BOUND_STALE
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.faults import apply_faults, parse_faults
from terrain_speed.world.geometry import ResampledPath


def _fresh_or_stale(path: ResampledPath, x: float, t: float, age_s: float) -> Observation:
    """Returns the vehicle at (x, 0) heading along x at 1 m/s, its pose `age_s` old."""
    return observation(x, 0.0, 0.0, path, t=t, v=1.0, pose_age_s=age_s)


# --- stale odometry ------------------------------------------------------------------------
def test_a_stale_pose_caps_the_speed_then_stops_and_the_trace_says_why():
    planner = AdaptivePlanner(SimpleModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    p = planner.params
    for k in range(p.alignment.ticks + 2):  # fresh and aligned: up to top speed
        v, _ = planner(_fresh_or_stale(path, 1.0, 0.02 * k, 0.0))
    assert v == pytest.approx(2.0)
    half = 0.5 * p.stale_pose.stop_age_s
    v_half, _ = planner(_fresh_or_stale(path, 1.0, 1.0, half))
    v_old, w_old = planner(_fresh_or_stale(path, 1.0, 1.02, p.stale_pose.stop_age_s + 0.1))
    assert v_half == pytest.approx(0.5 * p.top_speed_mps)
    assert v_old == 0.0 and math.isfinite(w_old) and planner.halted is None
    trace = planner.decision_trace()
    assert trace["bound"][-2:] == [BOUND_STALE, BOUND_STALE]
    assert "s old" in trace["why"][-2] and "stop until fresh" in trace["why"][-1]
    # A fresh pose again: no stale bound, and the speed comes back (after eq. 4's hold).
    for k in range(p.alignment.ticks + 2):
        v, _ = planner(_fresh_or_stale(path, 1.0, 1.04 + 0.02 * k, 0.0))
    assert v == pytest.approx(2.0) and planner.decision_trace()["bound"][-1] != BOUND_STALE


@pytest.mark.parametrize("age", [math.nan, math.inf, -0.1])
def test_an_unusable_pose_age_commands_the_fallback(age: float) -> None:
    planner = AdaptivePlanner(SimpleModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    v, w = planner(_fresh_or_stale(path, 1.0, 0.0, age))
    assert v == 0.0 and math.isfinite(w)
    trace = planner.decision_trace()
    assert trace["bound"] == [BOUND_FALLBACK] and "pose age" in trace["why"][0]


def test_odometry_dropout_in_mujoco_slows_the_run_but_it_still_arrives():
    course = course_of([{"name": "s", "waypoints": [[0, 0], [12, 0]]}], delta=1.0)
    clean = Simulation(course).run(AdaptivePlanner(SimpleModels()))
    sim = Simulation(course)
    planner = AdaptivePlanner(SimpleModels())
    faulty = sim.run(apply_faults(sim, planner, parse_faults(["odom-dropout=0.5"]), seed=3))
    assert clean.success and faulty.success
    assert faulty.time_s > clean.time_s
    assert BOUND_STALE in planner.decision_trace()["bound"]


# --- climbs ----------------------------------------------------------------------------------
def test_climb_energy_speed_is_zero_where_friction_holds_and_grows_with_length():
    assert climb_energy_speed_mps(0.3, 0.5, 3.0, 1.7) == 0.0  # tan 0.3 < 0.5
    v = climb_energy_speed_mps(0.5, 0.5, 2.0, 1.0)
    assert v == pytest.approx(math.sqrt(2 * G_MPS2 * 2.0 * (math.sin(0.5) - 0.5 * math.cos(0.5))))
    assert climb_energy_speed_mps(0.5, 0.5, 3.0, 1.0) > v
    assert climb_energy_speed_mps(0.5, 0.5, 2.0, 1.7) == pytest.approx(v * math.sqrt(1.7))


def test_a_climb_minimum_below_the_energy_floor_is_raised_to_it():
    climb = {"at_m": 10.0, "length_m": 2.0, "angle_rad": 0.5}
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], mu=0.5)
    planner = AdaptivePlanner(SimpleModels(uphill_min_mps=0.2))
    (path,) = reset_planner(planner, course)
    planner(_fresh_or_stale(path, 0.0, 0.0, 0.0))
    judged = planner.decision_trace()["ramp_judgements"]["p/0"]
    floor = climb_energy_speed_mps(0.5, 0.5, 2.0, planner.params.ramps.climb_energy_factor)
    assert 0.2 < floor < 2.0
    assert judged["traversable"] and judged["bound"]["value_mps"] == pytest.approx(floor)
    assert "energy floor" in judged["bound"]["note"]


@pytest.mark.parametrize(("turn_after_m", "traversable"), [(1.2, False), (15.0, True)])
def test_a_climb_whose_minimum_a_turn_right_after_it_forbids_is_not_traversable(
    turn_after_m: float, traversable: bool
) -> None:
    # A 1.5 m/s climb on mu 0.3 ending `turn_after_m` before a 120 degree corner: the corner
    # allows sqrt(0.25 * 0.3 g * 1) = 0.86 m/s, and braking from 1.5 m/s at 0.7 * 0.3 g needs
    # 0.26 m plus the 1.5 m reach, so 1.2 m is too little room and 15 m is plenty.
    climb = {"at_m": 4.0, "length_m": 2.0, "angle_rad": 0.3}
    end = 4.0 + 2.0 * math.cos(0.3) + turn_after_m
    corner = [end + 10 * math.cos(math.radians(120)), 10 * math.sin(math.radians(120))]
    course = course_of(
        [{"name": "p", "waypoints": [[0, 0], [end, 0], corner], "ramps": [climb]}], 0.3
    )
    planner = AdaptivePlanner(SimpleModels(uphill_min_mps=1.5))
    (path,) = reset_planner(planner, course)
    planner(_fresh_or_stale(path, 0.0, 0.0, 0.0))
    judged = planner.decision_trace()["ramp_judgements"]["p/0"]
    assert judged["traversable"] is traversable
    if not traversable:
        assert "climb needs 1.50 m/s" in judged["reason"] and "after it" in judged["reason"]
        assert planner.halted is not None and "climb needs" in planner.halted


# --- determinism ---------------------------------------------------------------------------
def test_the_same_adaptive_run_twice_gives_identical_results():
    course = course_of(
        [
            {
                "name": "p",
                "waypoints": [[0, 0], [8, 0], [12, 5]],
                "ramps": [{"at_m": 2.0, "length_m": 1.0, "angle_rad": 0.45}],
            }
        ],
        mu=0.5,
    )
    models = LearnedSpeedModels.load()  # shared, as in a campaign worker
    runs = []
    for _ in range(2):
        planner = AdaptivePlanner(models, PlannerParams())
        result = Simulation(course).run(planner)
        runs.append((result, planner.decision_trace()))
        models.flat_max_speed(0.3, 1.0, 1.0)  # queries in between must not change the next run
    (a, ta), (b, tb) = runs
    keep = {k: v for k, v in a.metrics().items() if k != "wall_time_s"}
    assert keep == {k: v for k, v in b.metrics().items() if k != "wall_time_s"}
    assert a.success
    for col in ("cmd_speed_mps", "flat_value_mps", "bound_mps"):
        np.testing.assert_array_equal(ta[col], tb[col])
    assert ta["ramp_judgements"] == tb["ramp_judgements"]


# --- the alignment hold --------------------------------------------------------------------
def test_held_at_rest_inside_a_corner_the_vehicle_creeps_after_a_while():
    # Inside a corner no heading fits the path up to the pursuit goal, so eq. (4) never
    # passes at rest; without the creep the vehicle waited there for good (a stale-pose stop
    # in the case study's first corner stalled 7 of 10 cells under odom-dropout=0.3).
    course = course_of([{"name": "c", "waypoints": [[0, 0], [10, 0], [10, 10]]}])
    planner = AdaptivePlanner(SimpleModels())
    (path,) = reset_planner(planner, course)
    p = planner.params
    ticks = round(p.alignment.hold_max_s / p.control_dt_s)
    obs = [_fresh_or_stale(path, 9.6, p.control_dt_s * k, 0.0) for k in range(ticks + 1)]
    vs = [planner(o)[0] for o in obs]
    first = next(k for k, v in enumerate(vs) if v > 0.0)
    assert first == ticks - 1  # held for alignment_hold_max_s, then moving
    assert vs[-1] == pytest.approx(p.alignment.creep_mps)
    assert "creeping" in planner.decision_trace()["why"][first]
