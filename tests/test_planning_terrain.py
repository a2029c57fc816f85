"""The sensed terrain (`planning.terrain`) and the friction a corner is judged on
(`planning.corner_friction`): a track on ice, ice within delta of a corner, ice after it."""

from __future__ import annotations

import math

import pytest
from fakes import AnalyticModels, command_at, envelope_at, reset_planner, zoned_course_of

from terrain_speed.planning import AdaptivePlanner, PlannerParams
from terrain_speed.planning.terrain import split_mu_at


def test_a_track_on_ice_counts_as_the_vehicle_on_ice():
    # Along a zone's edge only the left track is on the ice (the centre line 0.05 m off it):
    # the envelope brakes and turns as if the whole vehicle were on it, not at grip's rate.
    def course(y_min: float):  # type: ignore[no-untyped-def]
        return zoned_course_of(
            [[0, 0], [25, 0], [25, 30]], [[10, y_min], [40, y_min], [40, 40], [10, 40]]
        )

    edge, whole = (
        envelope_at(course(0.05), 12.0, "per_point"),
        envelope_at(course(-3), 12.0, "per_point"),
    )
    assert edge == pytest.approx(whole) and edge < 2.0
    assert envelope_at(course(0.5), 12.0, "per_point") > edge  # both tracks clear of it


def _corner_course(zone):  # type: ignore[no-untyped-def]
    """mu 1, open delta 1.5 m; a 90 deg left corner at (20, 0); one mu 0.02 zone off the path."""
    return zoned_course_of([[0, 0], [20, 0], [20, 20]], zone, delta=1.5)


def test_ice_off_the_path_but_within_delta_of_a_corner_makes_it_a_corner_on_ice():
    # The flat trials vouch for a turn on one mu wherever the vehicle may go taking it.
    models, p = AnalyticModels(), PlannerParams()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.5).value_mps
    outside = [[20.3, -5], [30, -5], [30, -0.3], [20.3, -0.3]]  # 0.3 m off both legs
    far = [[24, -9], [30, -9], [30, -4], [24, -4]]  # beyond delta
    at = 20.0 - p.envelope_reach_m
    assert envelope_at(_corner_course(outside), at, "per_point") <= v_ice + 1e-9
    assert envelope_at(_corner_course(far), at, "per_point") > v_ice + 0.3
    # Beside a straight it changes nothing: no turn is taken there.
    beside = [[2, 0.5], [12, 0.5], [12, 1.2], [2, 1.2]]
    assert envelope_at(_corner_course(beside), 3.0, "per_point") == 2.0


def test_ice_within_delta_but_clear_of_a_narrower_corridor_is_not_met():
    # Ice 1.41 m from the corner (within delta 1.5 m): a vehicle kept within 0.91 m of the
    # path (1.41 m less the tyres' reach and the rings' spacing) never reaches it, and the
    # analytic model allows the top speed on mu 1 in that corridor; "disc" takes the ice.
    models = AnalyticModels()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.5).value_mps
    clear = [[21, -3], [24, -3], [24, -1], [21, -1]]
    at = 20.0 - PlannerParams().envelope_reach_m
    assert envelope_at(_corner_course(clear), at, "per_point", "disc") <= v_ice + 1e-9
    assert envelope_at(_corner_course(clear), at, "per_point") == pytest.approx(2.0)
    # 0.71 m from the corner the corridor short of it is 0.21 m: slower than the top speed,
    # still faster than the ice's (0.3 m off both legs it is the ice's: the test above).
    near = [[20.5, -3], [24, -3], [24, -0.5], [20.5, -0.5]]
    assert v_ice + 0.3 < envelope_at(_corner_course(near), at, "per_point") < 1.5


@pytest.mark.parametrize(("ice_after_m", "on_ice"), [(0.5, True), (9.5, True), (12.0, False)])
def test_a_corner_on_grip_is_taken_at_the_ices_speed_when_ice_follows_it(ice_after_m, on_ice):
    # Ice within its look-ahead (10 m at mu 0.02 here) after the corner at (10, 0) makes it
    # a corner on ice: the vehicle leaving it meets the ice before it has settled. Ice 12 m
    # after it does not (it still binds, later: its points lie a 90 deg heading change away).
    zone = [[5, ice_after_m], [15, ice_after_m], [15, 40], [5, 40]]
    course = zoned_course_of([[0, 0], [10, 0], [10, 30]], zone)
    p, models = PlannerParams(), AnalyticModels()
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.0).value_mps
    planner = AdaptivePlanner(models, p)
    (path,) = reset_planner(planner, course)
    planner.rolling_start(2.0)
    v = command_at(planner, path, 10.0 - p.envelope_reach_m, 0.0, 2.0)
    assert (v <= v_ice + 1e-9) is on_ice and v > 0.0, planner.decision_trace()["why"][-1]


@pytest.mark.parametrize(
    ("zone_mu", "y_m", "split"),
    [
        (0.6, 0.0, True),  # the right track on 0.6, the left on the floor's 0.03
        (0.6, -1.0, False),  # both tracks on the zone
        (0.6, 1.0, False),  # both on the floor
        (0.05, 0.0, False),  # under twice the floor's friction: not split
        (0.07, 0.0, True),
    ],
)
def test_split_mu_is_one_track_on_twice_the_others_friction(zone_mu, y_m, split):
    zone = [[0, -0.05], [30, -0.05], [30, -3], [0, -3]]
    course = zoned_course_of([[0, 0], [30, 0]], zone, floor_mu=0.03, zone_mu=zone_mu, delta=2.0)
    assert split_mu_at(course, 5.0, y_m, 0.0) is split
