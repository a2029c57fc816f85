"""Turns no trial vouches for (`planning.refusals`): below the trained mu, where no speed
keeps within delta, and with one track on untrained ice; refused at sensing range."""

from __future__ import annotations

import math

import pytest
from fakes import (
    SHORTEST_FIRST,
    AnalyticModels,
    SparseIceModels,
    course_of,
    observation,
    reset_planner,
)

from terrain_speed.planning import AdaptivePlanner
from terrain_speed.planning.refusals import UnvouchedStretch, first_refused
from terrain_speed.planning.trace import BOUND_HALT
from terrain_speed.world.course import build_course, parse_course

ICE_TURN = [[0, 0], [10, 0], [10, 10]]  # a 90 degree corner at 10 m


@pytest.mark.parametrize(("mu", "halts"), [(0.005, True), (0.009, False), (0.05, False)])
def test_a_turn_no_trial_vouches_for_is_refused_at_sensing_range(mu: float, halts: bool):
    course = course_of([{"name": "main", "waypoints": ICE_TURN}], mu=mu)
    planner = AdaptivePlanner(SparseIceModels())
    path = reset_planner(planner, course)[0]
    v, _ = planner(observation(0.0, 0.0, 0.0, path))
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
    course = course_of([{"name": "main", "waypoints": waypoints}], mu=0.5, delta=delta_m)
    planner = AdaptivePlanner(AnalyticModels(infeasible_below_delta_m=0.5))
    path = reset_planner(planner, course)[0]
    v, _ = planner(observation(0.0, 0.0, 0.0, path))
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
    paths = reset_planner(planner, build_course(parse_course(spec)))
    v, _ = planner(observation(0.0, 0.0, math.atan2(5.0, 30.0), paths[0]))
    assert planner.active_path == 1 and planner.halted is None and v > 0.0


def test_a_straight_on_ice_is_vouched_for_and_driven():
    course = course_of([{"name": "main", "waypoints": [[0, 0], [30, 0]]}], mu=0.005)
    planner = AdaptivePlanner(SparseIceModels())
    path = reset_planner(planner, course)[0]
    v, _ = planner(observation(0.0, 0.0, 0.0, path))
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
    path = reset_planner(planner, course)[0]
    planner(observation(0.0, 0.0, 0.0, path))
    assert (planner.halted is not None) is refused, planner.halted
    if refused:
        assert "split-mu turn at s=" in planner.halted and "not vouched for" in planner.halted


def test_an_unvouched_turn_far_ahead_is_refused_only_once_in_sight():
    course = course_of([{"name": "main", "waypoints": [[0, 0], [60, 0], [60, 10]]}], mu=0.005)
    planner = AdaptivePlanner(SparseIceModels())
    path = reset_planner(planner, course)[0]
    first = planner(observation(0.0, 0.0, 0.0, path))[0]
    assert first > 0.0  # 60 m ahead: beyond the 20 m range
    assert planner(observation(50.0, 0.0, 0.0, path, t=1.0, v=0.3))[0] < first  # braking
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
    planner = AdaptivePlanner(SparseIceModels(), SHORTEST_FIRST)
    paths = reset_planner(planner, course)
    assert course.by_priority()[0] == 0
    v, _ = planner(observation(0.0, 0.0, 0.0, paths[0]))
    assert planner.active_path == 1 and planner.halted is None and v > 0.0
    events = planner.decision_trace()["events"]
    assert any("replanned main -> wide (turn at s=" in e and "not vouched" in e for e in events)


# --- first_refused alone -------------------------------------------------------------------
def _stretch(start_m: float, end_m: float) -> UnvouchedStretch:
    return UnvouchedStretch(start_m, end_m, f"turn at s={end_m:g} m", "", "")


STRETCHES = [_stretch(5.0, 6.0), _stretch(10.0, 12.0), _stretch(40.0, 41.0)]


@pytest.mark.parametrize(
    ("s_m", "sensing_m", "first"),
    [
        (0.0, 20.0, 0),
        (5.5, 20.0, 0),  # on a stretch: not yet passed
        (6.5, 20.0, 1),  # the first passed: the next one
        (12.0, 20.0, 1),  # at its end: still in it
        (12.5, 20.0, None),  # the next 27.5 m ahead: out of range
        (12.5, 30.0, 2),
        (20.0, 20.0, 2),  # exactly at range: seen
        (41.5, 100.0, None),  # all passed
    ],
)
def test_first_refused_is_the_first_stretch_not_passed_and_in_range(s_m, sensing_m, first):
    found = first_refused(STRETCHES, s_m, sensing_m)
    assert found is (STRETCHES[first] if first is not None else None)


def test_first_refused_of_no_stretches_is_none():
    assert first_refused([], 0.0, math.inf) is None
