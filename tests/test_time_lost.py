"""Where a run's time goes (`studies.time_lost`) and the campaign summary that adds it up."""

from __future__ import annotations

import numpy as np
import pytest

from terrain_speed.studies.campaign_summary import markdown_table, summarise, unsafe_table
from terrain_speed.studies.time_lost import add_up, time_lost_s


def _traces(speeds: list[float], dt: float = 0.02) -> dict[str, np.ndarray]:
    """A straight drive along x at the given speed per tick."""
    v = np.asarray(speeds, dtype=float)
    x = np.concatenate(([0.0], np.cumsum(v[:-1] * dt)))
    t = dt * np.arange(len(v))
    return {"time_s": t, "x_m": x, "y_m": np.zeros_like(x), "speed_mps": v}


def test_losses_by_bound_sum_to_the_time_lost_against_the_top_speed():
    speeds = [2.0] * 50 + [1.0] * 50 + [0.5] * 20
    traces = _traces(speeds)
    bounds = ["flat"] * 50 + ["downhill_max"] * 50 + ["alignment_hold"] * 20
    run_time = 0.02 * len(speeds)
    out = time_lost_s(traces, run_time, 2.0, {"bound": bounds})
    # At top speed nothing is lost; at half of it half the tick; at a quarter three quarters.
    assert out["by_bound"]["flat"] == pytest.approx(0.0, abs=1e-9)
    assert out["by_bound"]["downhill_max"] == pytest.approx(50 * 0.02 * 0.5, abs=1e-3)
    assert out["by_bound"]["alignment_hold"] == pytest.approx(20 * 0.02 * 0.75, abs=1e-3)
    assert out["total_s"] == pytest.approx(sum(out["by_bound"].values()), abs=2e-3)
    assert out["total_s"] == pytest.approx(run_time - out["distance_m"] / 2.0, abs=2e-3)
    assert list(out["by_bound"])[0] == "downhill_max"  # the costliest first


def test_a_controller_without_a_trace_loses_its_time_to_its_constant():
    out = time_lost_s(_traces([1.0] * 10), 0.2, 2.0)
    assert list(out["by_bound"]) == ["constant"]
    assert out["total_s"] == pytest.approx(0.1, abs=1e-9)


def test_campaign_summaries_add_up_the_losses():
    runs = [{"by_bound": {"flat": 1.0, "traction": 0.5}}, {"by_bound": {"flat": 2.0}}, {}]
    assert add_up(runs) == {"flat": 3.0, "traction": 0.5}


def _record(course: str, success: bool, time_s: float, **flags: bool) -> dict:
    metrics = {"success": success, "time_s": time_s, "abort_reason": "" if success else "x"}
    return {"course": course, "error": "", "metrics": {**metrics, **flags}}


def test_the_summary_splits_time_ratios_by_the_best_constant_and_counts_unsafe_runs():
    runs = [
        _record("a", True, 11.0),
        _record("b", True, 12.0),
        _record("c", True, 5.0),
        _record("d", False, 3.0, wall_contact=True),
        _record("e", False, 1.0),
    ]
    best = {
        "a": {"speed_mps": 2.0, "time_s": 10.0},
        "b": {"speed_mps": 2.0, "time_s": 10.0},
        "c": {"speed_mps": 0.5, "time_s": 10.0},
        "d": {"speed_mps": 1.0, "time_s": 10.0},
        "e": {"speed_mps": None, "time_s": None},
    }
    s = summarise("adaptive", runs, best)
    assert s["time_ratio_top_speed_courses"] == {"n": 2, "median": 1.15, "p90": 1.19}
    assert s["time_ratio_slower_courses"]["median"] == 0.5
    assert (s["courses_with_safe_constant"], s["finished_of_those"]) == (4, 3)
    assert s["unsafe"] == 1 and s["wall_contacts"] == 1
    table = markdown_table([("seed 9", s)])
    row = "| seed 9 | adaptive | 5 | 3 | 3/4 | 0/1/0/0 | 1.150 (2) | 1.190 | 0.500 (1) | - | - |"
    assert row in table
    assert [f["unsafe"] for f in s["failed"]] == [True, False]


def test_the_summary_reports_the_metres_on_an_over_estimated_mu():
    metres = dict(zip("abcd", (0, 0, 2, 10), strict=True))
    runs = [{**_record(c, True, 1.0), "mu_overestimate_m": m} for c, m in metres.items()]
    s = summarise("adaptive", [*runs, _record("e", True, 1.0)], {})
    assert s["mu_overestimate_m"] == {"n": 4, "median": 1.0, "p95": 8.8}
    assert markdown_table([("x", s)]).splitlines()[-1].endswith("| 1.0 / 8.8 | - |")


def test_the_summary_counts_the_bounds_near_the_ground_5_m_onto_a_surface():
    felt = [{"near": True}, {"near": False}, {"near": True}]
    runs = [{**_record("a", True, 1.0), "mu_bound_after_m": felt}, _record("b", True, 1.0)]
    s = summarise("adaptive", runs, {})
    assert s["mu_bound_after_m"] == {"stretches": 3, "near": 2, "share": 0.667}
    assert markdown_table([("x", s)]).splitlines()[-1].endswith("| 2/3 |")


def test_the_unsafe_table_sets_each_unsafe_run_against_its_delta():
    entry = {"at_m": 9.6, "speed_mps": 1.21, "mu_ground": 0.05, "mu_planned": 0.244,
             "stop_m": 1.49, "turn_radius_m": 2.98}  # fmt: skip
    runs = [
        {**_record("a", False, 3.0, wall_contact=True), "mu_overestimate_entry": entry},
        _record("b", False, 1.0),  # a halt: not unsafe, no row
    ]
    s = summarise("adaptive", runs, {})
    table = unsafe_table([("set", s)], {("set", "a"): 1.11}).splitlines()
    assert len(table) == 3
    assert table[-1] == "| set | adaptive | a | x | 1.11 | 0.244 → 0.05 | 1.21 | 1.49 | 2.98 |"
