"""Ramp judgement (`planning.ramps`): an empty band, a climb's minimum out of reach, and
descents left faster than the turns, ramps or grip after them allow."""

from __future__ import annotations

import math

import pytest
from fakes import (
    AnalyticModels,
    FastClimbModels,
    NarrowBandModels,
    SlowDescentModels,
    course_of,
    observation,
    reset_planner,
)

from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.world.course import build_course, parse_course


def test_an_empty_climb_band_is_not_traversable_and_halts():
    climb = {"at_m": 15.0, "length_m": 1.0, "angle_rad": 0.6}
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}])
    planner = AdaptivePlanner(NarrowBandModels())
    path = reset_planner(planner, course)[0]
    v, _ = planner(observation(0.0, 0.0, 0.0, path))
    assert v == 0.0 and planner.halted is not None
    assert "empty safe band: uphill min 1.50 > uphill max 1.00" in planner.halted
    judged = planner.decision_trace()["ramp_judgements"]["p/0"]
    assert judged["traversable"] is False and judged["probability"] == 1.0


def _first_judgement(models, course):  # type: ignore[no-untyped-def]
    """Returns (planner, the judgement of path p's first ramp) after one tick from rest at 0."""
    planner = AdaptivePlanner(models)
    path = reset_planner(planner, course)[0]
    planner(observation(0.0, 0.0, 0.0, path))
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
    # 0.69 m/s^2) only 1.4 m/s, short of the 1.8 m/s the climb needs (0.09 rad: friction
    # alone does not hold the vehicle there, tan a > 0.8 mu).
    climb = {"at_m": 3.0, "length_m": 1.0, "angle_rad": 0.09}
    for mu, refused in ((0.5, False), (0.1, True)):
        course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], mu)
        planner, judged = _first_judgement(FastClimbModels(), course)
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "from 0.00 m/s the 3.0 m left reach only" in judged["reason"]
            assert planner.halted is not None


def test_a_climb_s_run_up_is_judged_on_the_ground_before_it_not_the_ground_past_it():
    # The climb and all past it on mu 0.1 (friction does not hold the vehicle on it), as
    # above: a 3 m run-up on mu 0.5 reaches the 1.8 m/s it needs (3.2 m/s), on mu 0.1 not.
    climb = {"at_m": 3.0, "length_m": 1.0, "angle_rad": 0.09}
    for run_up_mu, refused in ((0.5, False), (0.1, True)):
        spec = {"name": "t", "friction": run_up_mu, "deviation_m": 1.0, "walls": False,
                "paths": [{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}],
                "zones": [{"friction": 0.1, "polygon": [[2.95, -3], [40, -3], [40, 3],
                                                        [2.95, 3]]}]}  # fmt: skip
        _, judged = _first_judgement(FastClimbModels(), build_course(parse_course(spec)))
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "from 0.00 m/s the 3.0 m left reach only 1.4" in judged["reason"]


def test_the_turns_before_a_climb_are_judged_on_the_ground_the_vehicle_speeds_up_over():
    # A 90 degree corner 3 m before a climb that needs 1.8 m/s: on mu 0.5 the vehicle leaves
    # the corner at 1.7 m/s and speeds up past 1.8 m/s by the climb; on ice around the corner
    # it cannot. Ice further back, before any turn, changes nothing.
    climb = {"at_m": 20.0, "length_m": 1.0, "angle_rad": 0.09}
    for zone, refused in (([[0, -3], [10, -3], [10, 3], [0, 3]], False),
                          ([[14, -3], [20, -3], [20, 2.5], [14, 2.5]], True)):  # fmt: skip
        spec = {"name": "t", "friction": 0.5, "deviation_m": 1.0, "walls": False,
                "paths": [{"name": "p", "waypoints": [[0, 0], [17, 0], [17, 20]],
                           "ramps": [climb]}],
                "zones": [{"friction": 0.02, "polygon": zone}]}  # fmt: skip
        _, judged = _first_judgement(FastClimbModels(), build_course(parse_course(spec)))
        assert judged["traversable"] is (not refused), judged["reason"]
        if refused:
            assert "deg turn" in judged["reason"] and "m before it allows" in judged["reason"]


def test_a_climb_friction_holds_needs_no_run_up():
    # 0.05 rad on mu 0.1 (tan a <= 0.8 mu): the vehicle can speed up on the slope itself.
    climb = {"at_m": 3.0, "length_m": 1.0, "angle_rad": 0.05}
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]], "ramps": [climb]}], 0.1)
    planner, judged = _first_judgement(FastClimbModels(), course)
    assert judged["traversable"], judged["reason"]
    assert planner.halted is None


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


def test_a_sliding_descent_before_a_sharp_turn_is_refused():
    # 1 m at -0.3 rad on mu 0.2 is left at sqrt(0.5^2 + 2 g (0.296 - 0.191)) = 1.52 m/s: a
    # 120 degree turn 1.5 m after it allows 0.7 m/s there (no room to brake), whatever the
    # entry; the same descent with straight ground after it is fine.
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
            # Entered slower, at the crawl (0.3 m/s), it is still left at 1.46 m/s.
            assert "descent exit needs 1.46 m/s" in judged["reason"]


def test_a_descent_whose_exit_a_turn_after_cannot_take_is_entered_slower():
    # 1 m at -0.3 rad on mu 0.2 adds 2 g (0.296 - 0.191) = 2.06 m2/s2 whatever the entry.
    # Entered at its 2.0 m/s cap, it is left at 2.46 m/s; a 90 degree turn 3 m after it
    # takes that only if entered slower, so the cap is lowered until the exit fits. With
    # 1.5 m of room not even the crawl's 1.46 m/s exit fits; with 5 m the cap stands.
    down = {"at_m": 10.0, "length_m": 1.0, "angle_rad": -0.3}
    for gap_m, cap_mps in ((5.0, 2.0), (3.0, 1.55), (1.5, None)):
        corner = 10.0 + math.cos(0.3) + gap_m
        waypoints = [[0, 0], [corner, 0], [corner, 20]]
        _, judged = _first_judgement(AnalyticModels(), _descent_course(0.2, down, waypoints, 1.0))
        assert judged["traversable"] is (cap_mps is not None), judged["reason"]
        if cap_mps is None:
            assert "(entered at 0.30 m/s)" in judged["reason"]
            continue
        assert judged["bound"]["value_mps"] == pytest.approx(cap_mps, abs=0.01)
        assert ("entry lowered" in judged["bound"]["note"]) is (cap_mps < 2.0)


class _FastBandModels(AnalyticModels):
    """Refuses every ramp (traversability 0), with a descent fast band from `fast_mps`."""

    def __init__(self, fast_mps: float):
        super().__init__()
        self.fast_mps = fast_mps

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        return 0.0

    def descent_fast_min_speed(self, length_m: float, angle_rad: float, mu: float) -> float:
        return self.fast_mps


def _short_descent_course():  # type: ignore[no-untyped-def]
    down = {"at_m": 15.0, "length_m": 0.3, "angle_rad": -0.8}
    return _descent_course(1.0, down, [[0, 0], [40, 0]], 1.0)


def test_a_refused_descent_is_crossed_in_its_fast_band_from_its_lower_speed():
    planner, judged = _first_judgement(_FastBandModels(1.5), _short_descent_course())
    assert judged["traversable"] is True and judged["probability"] == 0.0
    assert judged["bound"]["value_mps"] == 1.5 and judged["upper"]["value_mps"] == 2.0
    assert planner.halted is None


def test_no_fast_band_or_the_setting_off_leaves_the_descent_refused():
    _, judged = _first_judgement(_FastBandModels(math.nan), _short_descent_course())
    assert judged["traversable"] is False and judged["reason"] == "traversability p=0.00"
    off = AdaptivePlanner(_FastBandModels(1.5), params_with(["ramps.descent_fast_band=false"]))
    path = reset_planner(off, _short_descent_course())[0]
    off(observation(0.0, 0.0, 0.0, path))
    assert off.decision_trace()["ramp_judgements"]["p/0"]["traversable"] is False


def test_a_fast_band_the_turn_after_the_descent_cannot_take_is_refused():
    down = {"at_m": 15.0, "length_m": 0.3, "angle_rad": -0.8}
    course = _descent_course(1.0, down, [[0, 0], [15.8, 0], [15.8, 10]], 1.0)
    _, judged = _first_judgement(_FastBandModels(1.9), course)
    assert judged["traversable"] is False
    assert judged["reason"].startswith("traversability p=0.00; fast band from 1.90 m/s: ")
