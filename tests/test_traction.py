"""Feeling the ground (`planning.traction`, `planning.belief_map`): the estimator's belief
from synthetic readings, and the planner planning on it (unknown surfaces, a map that is
contradicted, a map that holds)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from fakes import AnalyticModels, reset_planner

from terrain_speed.control.controller import Observation
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.planning.belief_map import BeliefMap, unknown_overrides
from terrain_speed.planning.settings import EstimatorSettings
from terrain_speed.planning.traction import (
    SOURCE_FELT,
    SOURCE_MAP,
    SOURCE_PROVEN,
    SOURCE_UNKNOWN,
    WHEEL_RADIUS_M,
    TractionEstimator,
)
from terrain_speed.world.course import build_course
from terrain_speed.world.course_schema import parse_course

G = 9.81
DT = 0.02
ZONE = [[4, -2], [8, -2], [8, 2], [4, 2]]


def _reading(t: float, v: float, wheels_mps: float, accel_x: float) -> Observation:
    w = wheels_mps / WHEEL_RADIUS_M
    return Observation(
        t, 0.0, 0.0, 0.0, 0.0, v, 0, 0.0, wheel_speeds_radps=(w, w, w, w),
        accel_mps2=(accel_x, 0.0, G),
    )  # fmt: skip


def _drive(
    est: TractionEstimator,
    mu: float,
    slide: bool,
    seconds: float,
    noise: float = 0.0,
    surface: int = 0,
) -> None:
    """Feeds `seconds` of a straight speed-up on map surface `surface`, ground of `mu`: the
    wheels spin ahead of the body (sliding at mu g) or roll with it (gripping at half of
    mu g)."""
    rng = np.random.default_rng(3)
    v = 0.5
    for k in range(round(seconds / DT)):
        a = mu * G if slide else 0.5 * mu * G
        v += a * DT
        wheels = v + 0.5 if slide else v
        est.update(_reading(k * DT, v, wheels, a + noise * rng.standard_normal()), surface)


def test_a_map_without_contradiction_is_planned_as_told():
    est = TractionEstimator(EstimatorSettings(), [0.5], DT)
    _drive(est, 0.5, slide=False, seconds=3.0)
    b = est.belief(0)
    assert (b.source, b.planning_mu) == (SOURCE_MAP, 0.5)
    s = EstimatorSettings()  # the bound is the grip the speed-up at 0.25 g has shown
    assert b.bound_mu == pytest.approx((0.25 * G - s.grip_noise_mps2) / G / s.grip_margin, rel=0.05)
    assert math.isnan(TractionEstimator(s, [0.5], DT).belief(0).bound_mu)  # nothing shown yet
    assert est.probe_share(0) == 1.0  # the map holds: no probe


def test_sliding_below_the_map_is_felt_and_planned_at_its_lower_bound():
    est = TractionEstimator(EstimatorSettings(), [0.18], DT)  # the map says twice the ground
    _drive(est, 0.09, slide=True, seconds=2.0, noise=1.0)
    b = est.belief(0)
    assert b.source == SOURCE_FELT
    assert b.estimate_mu == pytest.approx(0.09, rel=0.15)
    assert 0.05 < b.planning_mu < 0.09  # the bound lies below the ground, not the map
    assert est.probe_share(0) == EstimatorSettings().probe_share


def test_sliding_at_the_map_does_not_contradict_it():
    est = TractionEstimator(EstimatorSettings(), [0.09], DT)
    _drive(est, 0.09, slide=True, seconds=2.0, noise=1.0)
    b = est.belief(0)
    assert (b.source, b.planning_mu) == (SOURCE_MAP, 0.09)
    assert b.estimate_mu == pytest.approx(0.09, rel=0.15)


def test_a_brief_slip_is_no_measurement():
    est = TractionEstimator(EstimatorSettings(), [0.5], DT)
    _drive(est, 0.05, slide=True, seconds=0.2)  # under min_samples filter windows
    assert est.belief(0).source == SOURCE_MAP


def test_an_unknown_surface_starts_at_the_most_slippery_and_rises_with_proven_grip():
    s = EstimatorSettings()
    est = TractionEstimator(s, [math.nan], DT)
    b = est.belief(0)
    assert (b.source, b.planning_mu) == (SOURCE_UNKNOWN, s.unknown_mu)
    assert est.probe_share(0) == s.unknown_probe_share
    _drive(est, 0.6, slide=False, seconds=2.0)  # accelerating at 0.3 g without a slide
    b = est.belief(0)
    expected = (0.3 * G - s.grip_noise_mps2) / G / s.grip_margin
    assert b.source == SOURCE_PROVEN
    assert b.planning_mu == pytest.approx(expected, rel=0.05)


def test_an_unknown_surface_is_felt_below_the_most_slippery_only_with_confidence():
    s = EstimatorSettings()
    # Slides at mu 0.0105 under the sensor's noise: the estimate lies near the trained
    # minimum, the bound below it; the prior stands.
    noisy = TractionEstimator(s, [math.nan], DT)
    _drive(noisy, 0.0105, slide=True, seconds=1.0, noise=3.0)
    b = noisy.belief(0)
    assert b.bound_mu < s.unknown_mu and b.planning_mu == s.unknown_mu
    # Clean slides at mu 0.005: the upper bound is below the minimum too, so it is felt.
    clean = TractionEstimator(s, [math.nan], DT)
    _drive(clean, 0.005, slide=True, seconds=2.0)
    b = clean.belief(0)
    assert b.source == SOURCE_FELT and b.planning_mu == pytest.approx(0.005, rel=0.3)
    # Slides at mu 0.05: more grip than the prior, felt and planned at the bound.
    grip = TractionEstimator(s, [math.nan], DT)
    _drive(grip, 0.05, slide=True, seconds=2.0, noise=1.0)
    b = grip.belief(0)
    assert b.source == SOURCE_FELT and s.unknown_mu < b.planning_mu < 0.05


def test_felt_evidence_is_trusted_again_once_the_map_grip_is_proven():
    est = TractionEstimator(EstimatorSettings(), [0.3], DT)
    _drive(est, 0.05, slide=True, seconds=2.0)  # an unmapped patch of ice
    assert est.belief(0).source == SOURCE_FELT
    _drive(est, 0.6, slide=False, seconds=2.0)  # then grip at 0.3 g: the map's 0.3 holds
    assert est.belief(0).source == SOURCE_MAP


def test_grip_shown_on_the_surface_before_is_not_credited_to_the_one_entered():
    # A floor mapped at 0.0524 on ground of 0.0214, felt; then a grippy ramp (surface 1),
    # then the floor again: the filter still holds the ramp's 0.5 g for a while, and that is
    # no grip of the floor, which stays felt.
    est = TractionEstimator(EstimatorSettings(), [0.0524, 1.0], DT)
    _drive(est, 0.0214, slide=True, seconds=2.0)
    assert est.belief(0).source == SOURCE_FELT
    _drive(est, 1.0, slide=False, seconds=1.0, surface=1)
    _drive(est, 0.0214, slide=False, seconds=1.0, surface=0)
    assert est.belief(0).source == SOURCE_FELT
    assert est.belief(0).bound_mu < 0.0214


def test_no_grip_is_proven_while_the_body_pitches():
    # Onto a ramp's edge the body pitches (0.5 rad/s) while the force read along it is the
    # slope's normal force, 0.2 g: no grip of an unknown surface, until it has settled.
    s = EstimatorSettings()
    est = TractionEstimator(s, [math.nan], DT)
    for k in range(25):
        obs = dataclasses.replace(_reading(k * DT, 0.5, 0.5, 0.2 * G), gyro_radps=(0.0, 0.5, 0.0))
        est.update(obs, 0)
    assert est.belief(0).source == SOURCE_UNKNOWN
    level = TractionEstimator(s, [math.nan], DT)  # the same reading on a level body is grip
    for k in range(25):
        level.update(_reading(k * DT, 0.5, 0.5, 0.2 * G), 0)
    assert level.belief(0).source == SOURCE_PROVEN


def test_a_slide_is_measured_along_its_own_force_not_the_filters_memory():
    # A speed-up at 0.3 g on a floor mapped (rightly) at 0.17, then a braking slide on it:
    # wheels 0.5 m/s slower than the body, the tyres pushing back at 0.17 g. For 0.1-0.2 s
    # the filtered force still points forward; readings projected on it would read the
    # slide as a push the wrong way. Measured once the filter points back: mu 0.17, the map.
    est = TractionEstimator(EstimatorSettings(), [0.17], DT)
    v, t = 0.5, 0.0
    for _ in range(25):
        v, t = v + 0.3 * G * DT, t + DT
        est.update(_reading(t, v, v, 0.3 * G), 0)
    for _ in range(50):
        v, t = v - 0.17 * G * DT, t + DT
        est.update(_reading(t, v, v - 0.5, -0.17 * G), 0)
    b = est.belief(0)
    assert b.source == SOURCE_MAP
    assert b.estimate_mu == pytest.approx(0.17, rel=0.1)


def test_the_belief_map_answers_the_planning_mu_only_on_overridden_surfaces():
    course = build_course(
        parse_course(
            {
                "name": "b",
                "friction": 0.8,
                "deviation_m": 1.0,
                "walls": False,
                "paths": [{"name": "p", "waypoints": [[0, 0], [20, 0]]}],
                "map": {"friction": 0.8, "zones": [{"friction": "unknown", "polygon": ZONE}]},
            }
        )
    )
    told = course.robot_map()
    overrides = unknown_overrides(told, 0.01)
    assert overrides == {1: 0.01}
    x, y = np.array([1.0, 6.0]), np.array([0.0, 0.0])
    assert np.isnan(told.friction_at(x, y)[1])
    assert BeliefMap(told, overrides).friction_at(x, y).tolist() == [0.8, 0.01]
    assert BeliefMap(told, {}).friction_at(x, y)[0] == 0.8


def test_the_planner_plans_an_unknown_surface_at_the_most_slippery_mu():
    spec = {
        "name": "u",
        "friction": 0.8,
        "deviation_m": 1.0,
        "walls": False,
        "paths": [{"name": "p", "waypoints": [[0, 0], [20, 0]]}],
        "map": {"friction": "unknown"},
    }
    course = build_course(parse_course(spec))
    for enabled in ("true", "false"):
        planner = AdaptivePlanner(AnalyticModels(), params_with([f"estimator.enabled={enabled}"]))
        reset_planner(planner, course)
        terrain = planner.terrain(0)
        assert np.all(terrain.mu == planner.params.estimator.unknown_mu)


def test_settings_are_range_checked():
    with pytest.raises(ValueError, match="map_tolerance"):
        dataclasses.replace(EstimatorSettings(), map_tolerance=0.5)


def _yawing(t: float, v: float, yaw_radps: float, cmd_yaw_radps: float) -> Observation:
    w = v / WHEEL_RADIUS_M
    return Observation(
        t, 0.0, 0.0, 0.0, 0.0, v, 0, 0.0, wheel_speeds_radps=(w, w, w, w),
        gyro_radps=(0.0, 0.0, yaw_radps), accel_mps2=(0.0, 0.0, G),
        cmd_speed_mps=v, cmd_yaw_rate_radps=cmd_yaw_radps,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("yaw", "cmd", "lost"),
    [
        (0.1, 1.0, True),  # commanded left, the body barely turns
        (-0.2, 1.0, True),  # ... or turns the other way
        (-0.2, -1.0, True),  # turning right as commanded, but at a fifth of it
        (-0.9, -1.0, False),  # on grip the body follows
        (0.9, 1.0, False),
        (0.0, 0.2, False),  # a small command's response is lost in the lag
    ],
)
def test_the_body_not_turning_as_commanded_is_noticed(yaw, cmd, lost):
    s = EstimatorSettings()
    est = TractionEstimator(s, [0.5], DT)
    for k in range(50):
        est.update(_yawing(k * DT, 0.5, yaw, cmd), 0)
    assert est.steering_lost() is lost
    off = TractionEstimator(dataclasses.replace(s, yaw_response=0.0), [0.5], DT)
    for k in range(50):
        off.update(_yawing(k * DT, 0.5, yaw, cmd), 0)
    assert not off.steering_lost()


def test_the_planner_holds_speed_ups_while_the_body_does_not_turn():
    spec = {
        "name": "y",
        "friction": 0.5,
        "deviation_m": 1.0,
        "walls": False,
        "paths": [{"name": "p", "waypoints": [[0, 0], [40, 0]]}],
    }
    course = build_course(parse_course(spec))
    commands, whys = {}, {}
    for v, response in ((0.5, 0.0), (0.5, 0.5)):
        planner = AdaptivePlanner(
            AnalyticModels(), params_with([f"estimator.yaw_response={response}"])
        )
        reset_planner(planner, course)
        series = []
        for k in range(40):  # commanded 1 rad/s, the body turns at 0.05
            obs = dataclasses.replace(_yawing(k * DT, v, 0.05, 1.0), x_m=1.0, path_index=10)
            series.append(planner(obs)[0])
        commands[v, response] = series
        whys[v, response] = planner.decision_trace()["why"][-1]
    rising, held = commands[0.5, 0.0], commands[0.5, 0.5]
    assert rising[-1] == 2.0  # unguarded, the command rises to the top speed
    assert held[-1] == held[20] < 1.5  # under way, from the filter's first ticks on: held
    assert "turns slower than commanded" in whys[0.5, 0.5]
