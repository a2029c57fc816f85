"""Which path to follow (`planning.routing`): the priority by distance or predicted time,
the ranking at a split-mu start, and the switch, brake-to-switch or halt of a replan."""

from __future__ import annotations

import math

import pytest
from fakes import (
    SHORTEST_FIRST,
    AnalyticModels,
    FlakyRampModels,
    course_of,
    observation,
    reset_planner,
)

from terrain_speed.control.controller import Observation
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.planning.ramp_bounds import Refusal
from terrain_speed.planning.ramps import RampJudge
from terrain_speed.planning.refusals import UnvouchedStretch
from terrain_speed.planning.routing import BrakeToSwitch, Halt, Router, Switch
from terrain_speed.planning.trace import BOUND_HALT, BOUND_SWITCH, DecisionTrace
from terrain_speed.world.course import Course, build_course, parse_course

RAMP_UP = {"at_m": 12.0, "length_m": 3.0, "angle_rad": 0.4}
# Back down before the shared goal: the course builder rejects paths whose ground differs
# where they meet.
RAMP_DOWN = {"at_m": 17.0, "length_m": 3.0, "angle_rad": -0.4}


def _blocked_main_course() -> Course:
    return course_of(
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
    planner = AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST)
    paths = reset_planner(planner, course)
    assert course.by_priority() == [0, 2, 1]
    assert planner.active_path == 0
    planner(observation(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 2  # the detour: next by length
    assert planner.halted is None
    assert any("replanned main -> detour" in e for e in planner.decision_trace()["events"])


def test_by_predicted_time_a_path_the_planner_would_refuse_ranks_last():
    # The same course by predicted time: main's climb (0.4 rad on mu 0.09) is
    # untraversable, so main is never started on; the detour (shorter than "long") is.
    planner = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    paths = reset_planner(planner, _blocked_main_course())
    assert planner.active_path == 2
    (ranked,) = [e for e in planner.decision_trace()["events"] if e.startswith("route by")]
    assert ranked.startswith("route by predicted time: detour") and ranked.endswith("main inf s")
    planner(observation(0.0, -0.5, -math.pi / 2, paths[2]))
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
    reset_planner(by_distance, course)
    assert by_distance.active_path == 0
    by_time = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    reset_planner(by_time, course)
    assert by_time.active_path == 1
    short_s, long_s = by_time.route_time_s
    # Never faster than the top speed all the way; the icy corner costs more than 4 m.
    assert 24.0 / 2.0 < long_s < short_s


def test_a_switch_at_speed_onto_a_path_at_an_angle_brakes_first():
    # The detour leaves the start at 90 deg: at 1.5 m/s along main the vehicle brakes on
    # along main (a switch there would ask for the whole turn at the vehicle, with no
    # lead-in); at the creep speed it switches.
    course = course_of(
        [
            {"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "detour", "waypoints": [[0, 0], [0, -10], [25, -10], [25, 0]]},
        ],
        mu=0.09,
    )
    planner = AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST)
    paths = reset_planner(planner, course)
    v, _ = planner(observation(0.0, 0.0, 0.0, paths[0], v=1.5))
    trace = planner.decision_trace()
    assert (v, planner.active_path, trace["bound"][-1]) == (0.0, 0, BOUND_SWITCH)
    assert "to switch to detour" in trace["why"][-1] and planner.halted is None
    planner(observation(0.0, 0.0, 0.0, paths[0], v=0.1))
    assert planner.active_path == 1 and planner.halted is None


def test_halts_when_no_path_within_half_delta():
    course = course_of(
        [
            {"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "other", "waypoints": [[0, 0], [0, 10], [25, 10], [25, 0]]},
        ],
        mu=0.09,
    )
    planner = AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST)
    paths = reset_planner(planner, course)
    # At x = 3 m the other path is 3 m away (> delta/2 = 0.5 m): switching would violate delta.
    v, _ = planner(observation(3.0, 0.0, 0.0, paths[0], v=1.0))
    assert v == 0.0 and planner.active_path == 0
    assert planner.halted is not None and "0.50 m" in planner.halted
    assert planner.decision_trace()["bound"][-1] == BOUND_HALT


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
    paths = reset_planner(planner, course)
    assert planner.active_path == 1  # by predicted time, at reset
    planner(observation(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 0
    assert any("start on split mu" in e for e in planner.decision_trace()["events"])
    # Once: a replan made later (here by hand) is not undone by the start's ranking.
    planner.active_path = 1
    planner(observation(0.0, 0.0, math.pi / 2, paths[1], t=0.02))
    assert planner.active_path == 1
    # Facing "turn", it starts on it.
    facing = AdaptivePlanner(AnalyticModels(), params_with(["route_cost=time"]))
    paths = reset_planner(facing, course)
    facing(observation(0.0, 0.0, math.pi / 2, paths[1]))
    assert facing.active_path == 1


def test_a_replan_on_the_first_tick_is_not_undone_by_the_start_ranking():
    course = _open_course(
        [
            {"name": "a", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]},
            {"name": "b", "waypoints": [[0, 0], [0, 6], [25, 6], [25, 0]]},
        ],
        [{"friction": 0.01, "polygon": [[-3, -0.05], [0.3, -0.05], [0.3, -3], [-3, -3]]}],
    )
    planner = AdaptivePlanner(FlakyRampModels(yes=2), params_with(["route_cost=time"]))
    paths = reset_planner(planner, course)
    assert planner.active_path == 0
    planner(observation(0.0, 0.0, 0.0, paths[0]))  # a's climb is now refused: onto b, once
    assert planner.active_path == 1 and planner.halted is None


# --- Router.replan alone ------------------------------------------------------------------
MAIN_RAMP = Refusal("ramp 0", "(3 m at +0.40 rad, mu=0.09)", "not traversable (p=0.00)", 8.0)


def _router(
    course: Course,
    refused: list[list[UnvouchedStretch]] | None = None,
    overrides: tuple[str, ...] = (),
) -> tuple[Router, DecisionTrace]:
    """Returns a router over the course's paths as the planner sensed them (priority by
    distance), and the trace it writes its events to."""
    models, params = AnalyticModels(), params_with(list(overrides))
    planner = AdaptivePlanner(models, params)
    n = len(reset_planner(planner, course))
    names = [path.name for path in course.paths]
    trace = DecisionTrace()
    terrains = [planner.terrain(k) for k in range(n)]
    judge = RampJudge(terrains, models, planner.turn_speeds, params, names, trace)
    refused = refused if refused is not None else [[] for _ in range(n)]
    return Router(judge, refused, course.by_priority(), course.deviation_m, trace), trace


def _at(x: float, y: float = 0.0, yaw: float = 0.0, v: float = 0.0) -> Observation:
    return Observation(0.0, x, y, 0.0, yaw, v, 0, 0.0)


def test_replan_switches_to_the_next_path_by_priority_and_records_why():
    router, trace = _router(_blocked_main_course())  # priority: main, detour, long
    assert router.replan(_at(0.0), 0, MAIN_RAMP) == Switch(path=2, start_index=0)
    assert trace.events == [
        "t=0.00 s: replanned main -> detour "
        "(ramp 0 of main (3 m at +0.40 rad, mu=0.09) not traversable (p=0.00))"
    ]


def test_replan_at_speed_onto_a_path_off_the_heading_brakes_first():
    # The detour leaves the start at 90 deg: above the creep speed the vehicle brakes on
    # along main, and nothing is switched (no event) until it has.
    router, trace = _router(_blocked_main_course())
    decision = router.replan(_at(0.0, v=1.5), 0, MAIN_RAMP)
    assert decision == BrakeToSwitch(
        "braking to 0.2 m/s to switch to detour (90 deg off the vehicle's heading)"
    )
    assert trace.events == []
    assert router.replan(_at(0.0, v=0.2), 0, MAIN_RAMP) == Switch(2, 0)  # at the creep


def test_replan_halts_when_every_other_path_is_too_far_and_says_how_far():
    router, _ = _router(_blocked_main_course())
    decision = router.replan(_at(3.0, v=1.0), 0, MAIN_RAMP)
    assert decision == Halt(
        "ramp 0 of path main (3 m at +0.40 rad, mu=0.09) not traversable (p=0.00) and no "
        "other path (detour: 3.00 m away > delta/2 = 0.50 m; long: 3.00 m away > delta/2 = "
        "0.50 m)",
        8.0,  # the halt brakes before the ramp
    )
    # The radius is a setting: within 4 delta, the detour 3 m away is taken.
    wide, _ = _router(_blocked_main_course(), overrides=("routing.replan_radius_fraction=4",))
    assert wide.replan(_at(3.0), 0, MAIN_RAMP) == Switch(2, 0)


def test_a_path_blocked_ahead_is_rejected_for_good():
    # The detour has a refused turn at its start: the replan passes it over for "long",
    # and once "long" is refused too nothing is left; the detour is not tried again (the
    # halt lists no path tried).
    turn = UnvouchedStretch(0.0, 2.0, "turn at s=1.0 m", "(90 deg within 1.6 m, mu=0.09)", "")
    router, _ = _router(_blocked_main_course(), refused=[[], [], [turn]])
    assert router.blocked_ahead(2, 0.0, 20.0, 0.0) == "turn at s=1.0 m not vouched for"
    assert router.replan(_at(0.0), 0, MAIN_RAMP) == Switch(path=1, start_index=0)
    long_refused = Refusal("turn at s=20.0 m", "(90 deg)", "not vouched for (no trial)", 19.0)
    decision = router.replan(_at(0.0, 0.2, math.pi / 2), 1, long_refused)
    assert decision == Halt(
        "turn at s=20.0 m of path long (90 deg) not vouched for (no trial) and no other path",
        19.0,
    )


def test_a_halt_brakes_before_its_blocker_and_steers_on():
    # Only main, blocked by its climb 12 m on: at 1.5 m/s 4 m before it the halt lowers the
    # command by half of mu g a second; the fallback of a fault would step to 0.
    course = course_of(
        [{"name": "main", "waypoints": [[0, 0], [25, 0]], "ramps": [RAMP_UP, RAMP_DOWN]}], mu=0.09
    )
    planner = AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST)
    (path,) = reset_planner(planner, course)
    planner.rolling_start(1.5)
    v, _ = planner(observation(8.0, 0.0, 0.0, path, v=1.5))
    assert planner.halted and "not traversable" in planner.halted
    assert planner.decision_trace()["bound"][-1] == BOUND_HALT
    p = planner.params
    assert v == pytest.approx(1.5 - p.braking.halt_share * 0.09 * 9.81 * p.control_dt_s)
    v2, w = planner(observation(8.03, 0.1, 0.0, path, v=1.49))  # off the line: steers back
    assert v2 < v and w < 0.0
    assert planner.decision_trace()["cmd_speed_mps"][-1] == pytest.approx(v2)
    planner(observation(11.6, 0.0, 0.0, path, v=1.0))  # no room left before the climb
    assert planner.decision_trace()["cmd_speed_mps"][-1] == 0.0
