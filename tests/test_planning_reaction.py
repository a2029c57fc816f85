"""The reaction rules (`planning.reaction`): eq. (3)'s turn scan, and the reach each rule
looks over."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import AnalyticModels, course_of, reset_planner, zoned_course_of

from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.planning.reaction import (
    EnvelopeRule,
    Reach,
    TableRule,
    reaction_rule,
    turn_angle_rad,
)


def test_turn_scan_takes_the_largest_angle_up_to_the_lookahead():
    # A sharp turn near, a gentle one far: the sharp one sets theta (eq. 3, Fig. 5).
    heading = np.array([0.0, 0.0, 1.5, 1.5, 0.3, 0.3])
    assert turn_angle_rad(heading, 0.0) == pytest.approx(1.5)
    assert turn_angle_rad(heading[:2], 0.0) == 0.0
    # Wraps: headings either side of +-pi are 0.08 rad apart, not 6.2.
    assert turn_angle_rad(np.array([3.1]), -3.1) == pytest.approx(2 * math.pi - 6.2)
    assert turn_angle_rad(np.array([]), 1.0) == 0.0


@pytest.mark.parametrize("rule", ["table", "envelope"])
def test_each_rule_reaches_over_its_own_distance_on_the_lowest_mu_in_it(rule: str):
    # mu 1 at the vehicle, mu 0.02 from 10 m on. Table I looks 2.5 m on mu 1 and never
    # meets the ice; the envelope's horizon (the 20 m sensing range, longer than the 0.35
    # m + 1.5 m it needs to stop on grip) does, and brakes at 0.7 g 0.02 = 0.137 m/s^2,
    # which still stops within 20 m (14.6 m + 1.5 m).
    ice = [[10, -3], [40, -3], [40, 3], [10, 3]]
    course = zoned_course_of([[0, 0], [40, 0]], ice)
    params = params_with([f"reaction.rule={rule}"])
    models = AnalyticModels()
    planner = AdaptivePlanner(models, params)
    reset_planner(planner, course)
    chosen = reaction_rule(models, planner.turn_speeds, params)
    assert type(chosen) is {"table": TableRule, "envelope": EnvelopeRule}[rule]
    reach = chosen.reach(planner.terrain(0), 0)
    assert isinstance(reach, Reach)
    if rule == "table":
        assert reach.mu == 1.0 and reach.lookahead_m == 2.5
        assert math.isnan(reach.decel_mps2) and math.isnan(reach.horizon_m)
    else:
        assert reach.mu == 0.02 and reach.lookahead_m == 2.5  # Table I's, beside it
        assert reach.decel_mps2 == pytest.approx(0.7 * 9.81 * 0.02)
        assert reach.horizon_m == 20.0


def test_the_envelopes_horizon_grows_past_the_sensing_range_on_ice():
    # On mu 0.01 stopping from 2 m/s at 0.7 g 0.01 takes 29.1 m, plus the 1.5 m reach.
    course = course_of([{"name": "p", "waypoints": [[0, 0], [60, 0]]}], mu=0.01)
    models = AnalyticModels()
    planner = AdaptivePlanner(models)
    reset_planner(planner, course)
    reach = reaction_rule(models, planner.turn_speeds, planner.params).reach(planner.terrain(0), 0)
    assert isinstance(reach, Reach)
    assert reach.lookahead_m == 10.0  # Table I on mu 0.01
    assert reach.horizon_m == pytest.approx(2.0**2 / (2 * 0.7 * 9.81 * 0.01) + 1.5)
