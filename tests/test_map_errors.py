"""Map errors for random courses (`studies.map_errors`, `courses random --map-error`) and how
well a run knew the ground (`studies.mu_estimate`)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from terrain_speed.cli import app
from terrain_speed.studies.course_gen import random_course_data
from terrain_speed.studies.map_errors import MAP_ERRORS, with_map_error
from terrain_speed.studies.mu_estimate import bounds_after, mu_estimate_metrics
from terrain_speed.world.course import build_course
from terrain_speed.world.course_schema import UNKNOWN, parse_course


def _data(index: int = 0) -> dict:
    return random_course_data(7101, index)


def test_over_states_every_surface_by_its_own_factor_and_keeps_the_ground():
    data = _data()
    made = with_map_error(data, "over", np.random.default_rng(0))
    assert {k: v for k, v in made.items() if k != "map"} == data  # the same ground
    told = made["map"]
    assert 1.5 <= told["friction"] / data["friction"] <= 2.5 or told["friction"] == 1.5
    for zone, ground in zip(told["zones"], data["zones"], strict=True):
        assert zone["polygon"] == ground["polygon"]
        assert zone["friction"] > ground["friction"]


def test_unknown_keeps_the_extents_and_knows_no_mu():
    made = with_map_error(_data(), "unknown", np.random.default_rng(0))
    course = build_course(parse_course(made))
    told = course.robot_map().friction
    assert made["map"]["friction"] == UNKNOWN
    assert all(math.isnan(told.surface_mu(k)) for k in range(told.surfaces))


def test_unmapped_patches_lie_on_the_ground_at_corners_and_not_on_the_map():
    found = 0
    for index in range(20):
        data = _data(index)
        made = with_map_error(data, "unmapped", np.random.default_rng(index))
        added = made["zones"][len(data["zones"]) :]
        assert made["map"]["zones"] == [
            {"friction": z["friction"], "polygon": z["polygon"]} for z in data["zones"]
        ]
        for zone in added:
            assert zone["friction"] < data["friction"]
        found += len(added)
    assert found > 0


def test_a_kind_outside_the_list_is_refused():
    with pytest.raises(ValueError, match="not one of"):
        with_map_error(_data(), "wrong", np.random.default_rng(0))
    assert set(MAP_ERRORS) == {"over", "unmapped", "unknown"}


def test_the_cli_writes_the_same_ground_with_a_map(tmp_path):
    runner = CliRunner()
    plain, over = tmp_path / "plain", tmp_path / "over"
    base = ["courses", "random", "--n", "2", "--seed", "7101"]
    assert runner.invoke(app, [*base, "--out", str(plain)]).exit_code == 0
    assert runner.invoke(app, [*base, "--out", str(over), "--map-error", "over"]).exit_code == 0
    a = yaml.safe_load((plain / "course_0001.yaml").read_text())
    b = yaml.safe_load((over / "course_0001.yaml").read_text())
    assert "map" in b and {k: v for k, v in b.items() if k != "map"} == a
    bad = runner.invoke(app, [*base, "--out", str(tmp_path / "x"), "--map-error", "nope"])
    assert bad.exit_code == 2 and "--map-error" in bad.output


def test_mu_estimate_metrics_measure_the_error_and_the_overestimated_distance():
    course = build_course(parse_course(_data()))
    n = 5
    x = np.linspace(0.0, 0.4, n)
    traces = {"time_s": np.arange(n) * 0.02, "x_m": x, "y_m": np.zeros(n),
              "speed_mps": np.full(n, 5.0)}  # fmt: skip
    ground = float(course.friction_at(np.array([0.0]), np.array([0.0]))[0])
    planned = [ground, ground, 2 * ground, 2 * ground, math.nan]
    got = mu_estimate_metrics(course, traces, {"mu_surface": np.array(planned)})
    assert got["mu_estimate_error"]["worst"] == pytest.approx(ground, abs=1e-4)
    assert got["mu_estimate_error"]["median"] == pytest.approx(ground / 2, abs=1e-4)
    assert got["mu_overestimate_m"] == pytest.approx(0.2, abs=1e-3)  # two 0.1 m ticks
    assert mu_estimate_metrics(course, traces, None)["mu_overestimate_m"] is None
    # The vehicle came onto the over-estimated ground 0.2 m in, at 5 m/s.
    entry = got["mu_overestimate_entry"]
    assert entry["at_m"] == pytest.approx(0.2, abs=1e-2) and entry["speed_mps"] == 5.0
    assert entry["mu_ground"] == pytest.approx(ground, abs=1e-4)
    assert entry["mu_planned"] == pytest.approx(2 * ground, abs=1e-4)
    assert entry["stop_m"] == pytest.approx(25.0 / (2 * ground * 9.81), rel=1e-2)
    assert entry["turn_radius_m"] == pytest.approx(2 * entry["stop_m"], rel=1e-2)
    exact = mu_estimate_metrics(course, traces, {"mu_surface": np.full(n, ground)})
    assert exact["mu_overestimate_entry"] is None and exact["mu_overestimate_m"] == 0.0


def test_with_the_estimator_off_the_planning_mu_is_the_map_as_told():
    n = 5
    traces = {"time_s": np.arange(n) * 0.02, "x_m": np.linspace(0.0, 0.4, n),
              "y_m": np.zeros(n), "speed_mps": np.full(n, 1.0)}  # fmt: skip
    off = {"mu_surface": np.full(n, math.nan)}  # the trace of a planner without the estimator
    exact = build_course(parse_course(_data()))
    assert mu_estimate_metrics(exact, traces, off)["mu_overestimate_m"] == 0.0
    over = build_course(parse_course(with_map_error(_data(), "over", np.random.default_rng(0))))
    got = mu_estimate_metrics(over, traces, off)
    assert got["mu_overestimate_m"] == pytest.approx(0.42, abs=1e-3)  # 4 x 0.1 m, 0.02 m last
    assert got["mu_overestimate_entry"]["at_m"] == 0.0
    unknown = build_course(
        parse_course(with_map_error(_data(), "unknown", np.random.default_rng(0)))
    )
    ground = float(exact.friction_at(np.array([0.0]), np.array([0.0]))[0])
    planned_ice = mu_estimate_metrics(unknown, traces, off)["mu_estimate_error"]["median"]
    assert planned_ice == pytest.approx(abs(ground - 0.009), abs=1e-4)  # planned at ice


def test_the_bound_after_5_m_is_judged_per_stretch_of_one_surface():
    ground = np.array([0.5] * 60 + [0.02] * 60 + [0.3] * 30)  # 6 m, 6 m of ice, 3 m
    n = len(ground)
    driven = np.full(n, 0.1)
    bound = np.where(np.arange(n) < 50, 0.1, 0.3)  # 0.3 from the 50th tick (5 m in) on
    got = bounds_after(ground, {"mu_bound": bound, "mu_source": ["felt"] * n}, driven, n)
    # Only the first stretch counts: the ice is below 0.05, the last is 3 m long.
    assert [g["mu_ground"] for g in got] == [0.5]
    assert got[0]["at_m"] == 0.0 and got[0]["source"] == "felt"
    assert got[0]["mu_bound"] == pytest.approx(0.3) and got[0]["near"]  # 0.25 <= 0.3 <= 1.0
    early = bounds_after(ground, {"mu_bound": np.full(n, 0.2)}, driven, n)
    assert not early[0]["near"]  # 0.2 < 0.5 / 2
    unbound = np.where(np.arange(n) < 100, np.nan, 0.3)  # no bound on the first stretch
    got = bounds_after(ground, {"mu_bound": unbound}, driven, n)
    assert got[0]["mu_bound"] is None and not got[0]["near"]  # JSON null, not NaN
    assert bounds_after(ground, {"mu_surface": bound}, driven, n) is None  # no estimator
