"""The turn-speed curves (`planning.turn_speed`): batched and one-at-a-time queries agree,
and on noise-free models a curve is the model's, made non-increasing."""

from __future__ import annotations

import math

import numpy as np
from fakes import AnalyticModels, OneQueryAtATime, command_at, reset_planner, zoned_course_of

from terrain_speed.planning import AdaptivePlanner, PlannerParams
from terrain_speed.planning.turn_speed import TurnCurve


def test_batched_turn_curves_plan_what_one_query_at_a_time_plans():
    # The planner asks a turn curve's 584 flat queries in one batch where the models offer
    # it (`flat_max_speed_many`); the noise draws are the same, so is every command.
    from terrain_speed.learning.speed_models import LearnedSpeedModels

    # mu 1, open delta 1.5 m, a 90 deg corner at (20, 0) with mu 0.02 ice 0.71 m from it.
    ice = [[20.5, -3], [24, -3], [24, -0.5], [20.5, -0.5]]
    course = zoned_course_of([[0, 0], [20, 0], [20, 20]], ice, delta=1.5)
    curves, commands = [], []
    for models in (LearnedSpeedModels.load(), OneQueryAtATime(LearnedSpeedModels.load())):
        planner = AdaptivePlanner(models, PlannerParams())
        (path,) = reset_planner(planner, course)
        planner.rolling_start(2.0)
        commands.append([command_at(planner, path, x, 0.0, 2.0) for x in (12.0, 16.0, 19.0)])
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
    reset_planner(planner, course)
    curve = planner.turn_speeds.curve(0.3)
    assert curve is not None
    expected = [analytic.flat_max_speed(0.3, t, planner.delta_flat_m).value_mps for t in curve[0]]
    np.testing.assert_allclose(curve.speed_mps, np.minimum.accumulate(expected), atol=1e-12)


def test_a_curve_interpolates_as_numpy_does_bit_for_bit():
    rng = np.random.default_rng(0)
    grid = np.linspace(0.0, math.pi, 73)
    for _ in range(50):
        rows = [np.minimum.accumulate(rng.uniform(0, 2, 73)), rng.uniform(0, 2, 73)]
        rows.append(rng.uniform(0, 0.5, 73))
        lists = (grid.tolist(), *(r.tolist() for r in rows))
        curve = TurnCurve(grid, *rows, np.ones(73, bool), np.ones(73), lists)
        numpy_curve = curve._replace(rows=())  # without lists: np.interp itself
        angles = [*rng.uniform(-0.5, 3.7, 100), *grid, math.nan, math.inf, -math.inf]
        for theta in angles:
            got, want = curve.prediction_at(theta), numpy_curve.prediction_at(theta)
            for field in ("value_mps", "mean_mps", "std_mps"):
                a, b = getattr(got, field), getattr(want, field)
                assert a == b or (math.isnan(a) and math.isnan(b)), (theta, field)
