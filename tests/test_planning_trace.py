"""The decision trace (`planning.trace`): one row per tick as named, typed columns, the
stop rows, and the run's events."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from fakes import STRAIGHT, AnalyticModels, course_of, observation, reset_planner

from terrain_speed.control.speed_interface import SpeedPrediction
from terrain_speed.planning import AdaptivePlanner, TickDecision
from terrain_speed.planning.trace import BOUND_FALLBACK, BOUND_TRACTION, COLUMNS, DecisionTrace


def _flat_tick(time_s: float, cmd_mps: float) -> TickDecision:
    pred = SpeedPrediction(1.5, 1.6, 0.05, False, "mu below trained")
    return TickDecision(
        time_s, 2, 3.25, 0.4, 0.3, 2.5, 0.7, *TickDecision.flat_fields(pred), 7,
        BOUND_TRACTION, cmd_mps, "speeding up", cmd_mps,
    )  # fmt: skip


def test_columns_name_every_field_of_a_tick_in_order_and_type():
    trace = DecisionTrace()
    trace.record(_flat_tick(0.0, 0.6))
    trace.record(TickDecision.stop(0.02, 1, 0.55, 0, BOUND_FALLBACK, "speed not finite"))
    trace.event("t=0.02 s: halted")
    cols = trace.columns()
    assert list(cols) == [*(f.name for f in dataclasses.fields(TickDecision)), "events"]
    assert list(COLUMNS) == list(cols)[:-1]
    np.testing.assert_array_equal(cols["time_s"], [0.0, 0.02])
    assert cols["path"].dtype == int and cols["path"].tolist() == [2, 1]
    assert cols["aligned_ticks"].dtype == int and cols["aligned_ticks"].tolist() == [7, 0]
    assert cols["flat_in_domain"].dtype == bool and cols["flat_in_domain"].tolist() == [False, True]
    assert cols["bound"] == [BOUND_TRACTION, BOUND_FALLBACK]
    assert cols["why"] == ["speeding up", "speed not finite"]
    np.testing.assert_array_equal(cols["flat_value_mps"], [1.5, math.nan])
    np.testing.assert_array_equal(cols["flat_mean_mps"], [1.6, math.nan])
    np.testing.assert_array_equal(cols["flat_std_mps"], [0.05, math.nan])
    for name in ("s_m", "mu", "lookahead_m", "theta_rad"):  # a stop plans nothing
        assert cols[name].dtype == float and math.isnan(cols[name][1]), name
    np.testing.assert_array_equal(cols["speed_mps"], [0.4, 0.55])  # measured, even at a stop
    np.testing.assert_array_equal(cols["cmd_speed_mps"], [0.6, 0.0])
    np.testing.assert_array_equal(cols["bound_mps"], [0.6, 0.0])
    assert cols["events"] == ["t=0.02 s: halted"]


def test_columns_of_an_empty_trace_are_empty_and_typed():
    cols = DecisionTrace().columns()
    assert cols["events"] == [] and cols["bound"] == []
    assert cols["cmd_speed_mps"].shape == (0,) and cols["cmd_speed_mps"].dtype == float
    assert cols["path"].dtype == int and cols["flat_in_domain"].dtype == bool


def test_columns_are_a_copy_of_the_trace():
    trace = DecisionTrace()
    trace.record(_flat_tick(0.0, 0.6))
    trace.event("first")
    cols = trace.columns()
    cols["events"].append("not the trace's")
    cols["bound"].append("nor this")
    trace.record(_flat_tick(0.02, 0.8))
    again = trace.columns()
    assert again["events"] == ["first"] and again["bound"] == [BOUND_TRACTION] * 2
    assert cols["cmd_speed_mps"].tolist() == [0.6]  # the earlier columns do not grow


def test_the_planners_trace_has_a_row_per_tick_and_the_ramp_verdicts():
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    commands = [planner(observation(1.0, 0.0, 0.0, path, t=0.02 * k))[0] for k in range(3)]
    trace = planner.decision_trace()
    assert set(trace) == {*COLUMNS, "events", "ramp_judgements"}
    assert trace["cmd_speed_mps"].tolist() == commands
    assert trace["time_s"].tolist() == [0.0, 0.02, 0.04]
    assert trace["bound"] == [BOUND_TRACTION] * 3  # rising from rest at mu g
    assert trace["ramp_judgements"] == {}  # no ramp on the course
