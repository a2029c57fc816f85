"""The ramp bounds tick by tick (`planning.ramp_bounds`): the speed decision block (V-C-3),
the ramp-entry crawl, the hold on a ramp and the climb-short counter."""

from __future__ import annotations

import math

import pytest
from fakes import (
    AnalyticModels,
    FastClimbModels,
    SlowDescentModels,
    command_at,
    course_of,
    reset_planner,
)

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.planning.ramp_bounds import (
    RampBounds,
    RampWatch,
    Refusal,
    near_ramp,
    speed_decision,
)
from terrain_speed.planning.ramps import RampJudge
from terrain_speed.planning.reaction import reaction_rule
from terrain_speed.planning.terrain import RampAhead
from terrain_speed.planning.trace import (
    BOUND_DOWNHILL,
    BOUND_RAMP_ENTRY,
    BOUND_UPHILL,
    BOUND_UPHILL_MAX,
    DecisionTrace,
)
from terrain_speed.world.course import Course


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


def _ramp_course():
    climb = {"at_m": 10.0, "length_m": 1.0, "angle_rad": 0.3}
    down = {"at_m": 14.0, "length_m": 1.0, "angle_rad": -0.3}
    return course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb, down]}])


@pytest.mark.parametrize("ahead_m", [0.5, 1.0, 2.0, 3.0])
def test_a_descent_limit_is_reached_where_the_front_tyres_meet_the_ramp(ahead_m: float):
    # A descent taken at 0.5 m/s at most, after a climb behind the vehicle: braked to by
    # its start less half the vehicle's length and the braking margin, not pure pursuit's
    # early turn as well.
    params = PlannerParams()
    planner = AdaptivePlanner(SlowDescentModels(), params)
    up = {"at_m": 2.0, "length_m": 1.0, "angle_rad": 0.3}  # behind the vehicle
    down = {"at_m": 10.0, "length_m": 1.0, "angle_rad": -0.3}
    (path,) = reset_planner(
        planner, course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [up, down]}])
    )
    planner.rolling_start(2.0)
    v = command_at(planner, path, 10.0 - ahead_m, 0.0, 2.0)
    a = params.braking.safety_factor * SlowDescentModels().braking_decel_mps2(1.0)
    room = max(ahead_m - params.ramp_reach_m, 0.0)
    assert params.ramp_reach_m < params.envelope_reach_m
    assert v == pytest.approx(min(2.0, math.sqrt(0.5**2 + 2.0 * a * room)), rel=1e-6)


def test_a_ramp_is_approached_at_a_crawl_when_not_lined_up_with_it():
    params = PlannerParams()
    planner = AdaptivePlanner(AnalyticModels(), params)
    course = _ramp_course()
    (path,) = reset_planner(planner, course)
    planner.rolling_start(1.0)  # arriving at 1 m/s
    # 1 m before the climb, 0.2 rad off its heading: at most the crawl speed.
    speeds = [command_at(planner, path, 9.0, 0.2, 1.0) for _ in range(3)]
    assert max(speeds) <= params.ramps.entry_crawl_mps + 1e-9
    # The first tick brakes from the arriving 1 m/s because of the ramp entry; later ticks
    # are held there by the alignment check as well.
    assert planner.decision_trace()["bound"][0] == "ramp_entry"
    # Lined up at the same place: the crawl cap is gone (the band allows more).
    planner2 = AdaptivePlanner(AnalyticModels(), params)
    (path2,) = reset_planner(planner2, course)
    aligned = max(command_at(planner2, path2, 9.0, 0.0, 1.0) for _ in range(20))
    assert aligned > params.ramps.entry_crawl_mps


def test_no_speed_up_on_a_ramp():
    planner = AdaptivePlanner(AnalyticModels(), PlannerParams())
    (path,) = reset_planner(planner, _ramp_course())
    # Slow at the ramp's start, then on the ramp with the flat network wanting top speed.
    planner.rolling_start(0.4)  # the command at the ramp
    speeds = [command_at(planner, path, 10.2 + 0.02 * k, 0.0, 0.4) for k in range(30)]
    assert max(speeds) <= 0.4 + 1e-9


def test_a_vehicle_short_of_a_climbs_minimum_near_it_is_not_let_onto_it():
    """Within the entry window but not within the envelope margin of a climb that needs
    1.8 m/s (mu 0.5: a = 3.4 m/s^2), a vehicle at 0.3 m/s 1 m before it reaches 2.6 m/s: on
    it goes; at 0.3 m/s on mu 0.1 (a = 0.69 m/s^2) it reaches 1.2: after 5 ticks, halted.
    Within the margin the speed lags the command, and nothing is decided there."""
    params = PlannerParams()
    climb = {"at_m": 10.0, "length_m": 1.0, "angle_rad": 0.05}
    for mu, x, halts in ((0.5, 9.0, False), (0.1, 9.0, True), (0.1, 9.7, False)):
        course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], mu)
        planner = AdaptivePlanner(FastClimbModels(), params)
        (path,) = reset_planner(planner, course)
        command_at(planner, path, 0.0, 0.0, 0.0)  # judged from the start: reachable
        for _ in range(params.ramps.climb_short_ticks):
            command_at(planner, path, x, 0.0, 0.3)
        assert (planner.halted is not None) is halts, planner.halted
        if halts:
            assert "not reachable (climb needs 1.80 m/s but at 0.30 m/s" in str(planner.halted)


# --- RampWatch alone -----------------------------------------------------------------------
class _Watch:
    """A `RampWatch` over path 0 of a course as the planner sensed it, asked at (x, 0);
    its ramps first judged from rest at the start, as a run judges them from afar."""

    def __init__(self, models: SpeedModels, course: Course, overrides: tuple[str, ...] = ()):
        params = params_with(list(overrides))
        planner = AdaptivePlanner(models, params)
        (self.path,) = reset_planner(planner, course)
        self.terrain = planner.terrain(0)
        speeds = planner.turn_speeds
        judge = RampJudge([self.terrain], models, speeds, params, ["p"], DecisionTrace())
        self.rule = reaction_rule(models, speeds, params)
        self.watch = RampWatch(judge, models, params)
        assert isinstance(self.bounds(0.0), RampBounds)

    def bounds(
        self, x: float, yaw: float = 0.0, v: float = 0.0, previous_mps: float = 0.0
    ) -> RampBounds | Refusal | str:
        i = self.path.nearest_index(x, 0.0)
        obs = Observation(0.0, x, 0.0, 0.0, yaw, v, i, 0.0)
        reach = self.rule.reach(self.terrain, i)
        assert not isinstance(reach, str)
        return self.watch.bounds(0, i, obs, reach, self.rule, previous_mps)

    def entry(self, x: float, yaw: float = 0.0, previous_mps: float = 0.0) -> list[float]:
        """Returns the ramp-entry bounds at x (none, or the one of the nearest ramp)."""
        found = self.bounds(x, yaw, previous_mps=previous_mps)
        assert isinstance(found, RampBounds), found
        return [value for kind, value in found.bounds if kind == BOUND_RAMP_ENTRY]


def test_ramp_watch_crawls_onto_a_ramp_approached_off_heading_within_the_window():
    # The climb of _ramp_course starts at 10 m (band 0.2-2 m/s); the window is 2 m, the
    # heading tolerance 0.1 rad, the crawl 0.3 m/s.
    watch = _Watch(AnalyticModels(), _ramp_course())
    assert watch.entry(7.5, yaw=0.2) == []  # 2.5 m before it: outside the window
    assert watch.entry(9.0, yaw=0.05) == []  # within it, lined up
    found = watch.bounds(9.0, yaw=0.2)
    assert isinstance(found, RampBounds)
    assert [v for kind, v in found.bounds if kind == BOUND_RAMP_ENTRY] == [0.3]
    assert found.why[BOUND_RAMP_ENTRY].endswith(
        "heading 11 deg off the ramp's: at most 0.30 m/s onto and over it"
    )
    # Having come in off-heading, it crawls over the whole ramp, lined up or not.
    assert watch.entry(10.3, yaw=0.0, previous_mps=1.2) == [0.3]


def test_ramp_watch_holds_the_command_it_came_onto_a_ramp_with_until_off_it():
    # The climb runs from s = 10 m to 10.96 m; the vehicle is off it 0.23 m later.
    watch = _Watch(AnalyticModels(), _ramp_course())
    assert watch.entry(9.0) == []  # lined up
    assert watch.entry(10.2, previous_mps=0.7) == [0.7]  # onto it at 0.7 m/s: held there
    assert watch.entry(10.5, previous_mps=1.5) == [0.7]
    assert watch.entry(11.1, previous_mps=1.5) == [0.7]  # past its end, rear tyres on it
    assert watch.entry(11.3, previous_mps=1.5) == []  # off it
    slow = _Watch(AnalyticModels(), _ramp_course())
    assert slow.entry(10.2, previous_mps=0.1) == [0.2]  # never below the climb's minimum


def _short_climb_watch(overrides: tuple[str, ...] = ()) -> _Watch:
    """Needs 1.8 m/s up a climb at 10 m on mu 0.1 (a_brake 0.69 m/s^2), reachable from
    rest at the start."""
    climb = {"at_m": 10.0, "length_m": 1.0, "angle_rad": 0.05}
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], 0.1)
    return _Watch(FastClimbModels(), course, overrides)


def test_ramp_watch_refuses_a_climb_short_of_its_minimum_climb_short_ticks_in_a_row():
    # 1 m before it at 0.3 m/s the vehicle reaches sqrt(0.3^2 + 2 0.69 1) = 1.21 m/s.
    watch = _short_climb_watch()
    ticks = PlannerParams().ramps.climb_short_ticks
    for _ in range(ticks - 1):
        assert isinstance(watch.bounds(9.0, v=0.3), RampBounds)
    assert watch.bounds(9.0, v=0.3) == Refusal(
        "ramp 0",
        "(1 m at +0.05 rad, mu=0.1)",
        "not reachable (climb needs 1.80 m/s but at 0.30 m/s 1.0 m before it the vehicle "
        "reaches only 1.21 m/s)",
        10.0,  # where the climb starts: a halt brakes before it
    )
    two = _short_climb_watch(("ramps.climb_short_ticks=2",))
    assert isinstance(two.bounds(9.0, v=0.3), RampBounds)
    assert isinstance(two.bounds(9.0, v=0.3), Refusal)


def test_ramp_watch_restarts_the_count_on_a_tick_that_can_reach_the_minimum():
    watch = _short_climb_watch()
    ticks = PlannerParams().ramps.climb_short_ticks
    for _ in range(ticks - 1):
        watch.bounds(9.0, v=0.3)
    assert isinstance(watch.bounds(9.0, v=1.7), RampBounds)  # reaches 2.06 m/s
    for _ in range(ticks - 1):
        assert isinstance(watch.bounds(9.0, v=0.3), RampBounds)
    assert isinstance(watch.bounds(9.0, v=0.3), Refusal)


def test_ramp_watch_decides_nothing_within_the_braking_margin_of_a_climb():
    watch = _short_climb_watch()  # 0.4 m before it: within the 0.5 m margin
    assert all(isinstance(watch.bounds(9.6, v=0.3), RampBounds) for _ in range(20))


def test_near_ramp_spans_the_reach_before_a_ramp_to_the_margin_after_it():
    ramps = [RampAhead(0, 10.0, 12.0, 2.0, 0.3, 0.5)]
    inside = (8.5, 10.0, 12.0, 12.23)
    outside = (8.49, 12.24)
    assert all(near_ramp(ramps, s, 1.5, 0.23) for s in inside)
    assert not any(near_ramp(ramps, s, 1.5, 0.23) for s in outside)
    assert not near_ramp([], 10.0, 1.5, 0.23)
