"""The case study (section VI): the course matches the paper's description, and the verdicts
of issue 5 hold in real MuJoCo runs (with the analytic stand-in speed models of
test_planner.py, so they test the planner, not a particular training run)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from fakes import AnalyticModels

from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.planning.trace import BOUND_UPHILL_MAX
from terrain_speed.reporting.report import ReportError, markdown_table, read_results, write_results
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies import case_study as casestudy
from terrain_speed.studies.case_study import VARIANTS, course_path, run_cell, with_variant
from terrain_speed.world.course import load_course

REPO_COURSE = Path(__file__).parents[1] / "courses" / "case_study.yaml"


@pytest.fixture(scope="module")
def base():
    return load_course(course_path())


def _turns_deg(wp: np.ndarray) -> list[float]:
    d = np.diff(wp, axis=0)
    h = np.arctan2(d[:, 1], d[:, 0])
    turns = np.degrees(np.remainder(np.diff(h) + math.pi, 2 * math.pi) - math.pi)
    return [round(abs(float(t)), 1) for t in turns]


def test_course_is_the_papers_description(base):
    assert REPO_COURSE.read_text() == course_path().read_text()  # the packaged copy
    main = base.paths[base.by_priority()[0]]
    assert main.name == "main"
    assert sorted(_turns_deg(main.waypoints_m)) == [30.0, 45.0, 60.0, 90.0, 135.0]
    for p in base.paths:
        seg = np.linalg.norm(np.diff(p.waypoints_m, axis=0), axis=1)
        assert seg.min() >= 7.5, p.name
    ramps = sorted((r.length_m, r.angle_rad) for r in main.ramps)
    assert ramps == [(1.0, -0.6), (1.0, 0.6), (3.0, -0.4), (3.0, 0.4)]
    assert len(base.paths) >= 2  # alternatives for replanning


def test_variants_are_overrides(base):
    walls = with_variant(base, VARIANTS["walls"], 0.5)
    open_ = with_variant(base, VARIANTS["open"], 0.5)
    assert (walls.spec.walls, walls.deviation_m) == (True, 1.0)
    assert (open_.spec.walls, open_.deviation_m) == (False, 3.0)
    assert walls.spec.friction == open_.spec.friction == 0.5
    assert walls.spec.paths == open_.spec.paths == base.spec.paths


@pytest.mark.parametrize(
    ("mu", "variant", "path"),
    [
        (1.0, "walls", "main"),
        (0.5, "walls", "around_b"),
        (0.09, "walls", "around_ab"),
        (0.09, "open", "around_ab"),
    ],
)
def test_adaptive_succeeds_and_replans_where_ramps_are_untraversable(base, mu, variant, path):
    # The paper's routing: the shortest path first, replanned when a ramp blocks it.
    cell = run_cell(base, VARIANTS[variant], mu, "adaptive_shortest", AnalyticModels())
    r = cell.result
    assert r is not None and r.success, r.abort_reason if r else "no run"
    assert not (r.flipped or r.stalled or r.wall_contact)
    assert r.max_deviation_m <= VARIANTS[variant].deviation_m
    assert r.path_taken == path and r.replans == (0 if path == "main" else 1)


@pytest.mark.parametrize("mu", [1.0, 0.09])
def test_constant_top_speed_fails_where_turns_or_ramps_demand(base, mu):
    cell = run_cell(base, VARIANTS["walls"], mu, "constant_2.0", None)
    assert cell.result is not None and not cell.result.success


def test_constant_slow_speed_fails_at_an_uphill_it_cannot_climb(base):
    # mu = 0.5 < tan(0.6): the 1 m ramp at 0.6 rad cannot be climbed at 0.2 m/s (nor, in this
    # physics, at any speed: the constant baseline does not replan around it).
    cell = run_cell(base, VARIANTS["walls"], 0.5, "constant_0.2", None)
    r = cell.result
    assert r is not None and not r.success and r.stalled
    assert 54.0 < r.traces["progress_m"].max() < 58.0  # stuck at ramp B up (s = 57 m)


def test_adaptive_beats_best_constant_and_curvature_where_they_succeed(base):
    models = AnalyticModels()
    adaptive = run_cell(base, VARIANTS["walls"], 0.09, "adaptive", models).row
    best = run_cell(base, VARIANTS["walls"], 0.09, "best_constant", None).row
    curvature = run_cell(base, VARIANTS["walls"], 0.09, "curvature", None).row
    assert adaptive["success"]
    assert best["success"], "no safe constant speed: nothing to beat"
    assert adaptive["time_s"] < best["time_s"]
    if curvature["success"]:
        assert adaptive["time_s"] < curvature["time_s"]


def test_results_json_round_trip_and_corruption(tmp_path):
    rows = [
        {
            "course": "c",
            "mu": 1.0,
            "delta_m": 1.0,
            "planner": "adaptive",
            "speed_mps": None,
            "success": True,
            "time_s": 1.0,
            "max_deviation_m": 0.1,
            "replans": 0,
        }
    ]
    path = tmp_path / "results.json"
    write_results(path, rows)
    assert read_results(path) == rows
    assert "| 1 |" in markdown_table(rows)
    path.write_text(path.read_text().replace("adaptive", "constant"))
    with pytest.raises(ReportError, match="checksum mismatch"):
        read_results(path)


# --- with the shipped (learned) models --------------------------------------------------------
@pytest.fixture(scope="module")
def learned():
    return LearnedSpeedModels.load()


def test_learned_adaptive_climbs_ramp_b_without_flipping_at_mu_1(base, learned):
    # Ramp B (1 m at +0.6 rad) flips from 1.7 m/s in the ramp data; without an uphill
    # maximum the planner arrived at ~1.9 m/s and flipped. Both reaction rules bound it.
    course = with_variant(base, VARIANTS["walls"], 1.0)
    for rule in ("envelope", "table"):
        # The paper's routing takes main, over both ramps (routing by time goes around).
        params = params_with([f"reaction.rule={rule}", "routing.cost=distance"])
        planner = AdaptivePlanner(learned, params)
        r = Simulation(course).run(planner)
        assert r.success and not r.flipped, (rule, r.abort_reason)
        assert r.path_taken == "main"
        d = planner.decision_trace()
        on_b_up = (d["s_m"] >= 57.0) & (d["s_m"] <= 57.0 + math.cos(0.6))
        assert BOUND_UPHILL_MAX in d["bound"]
        assert d["cmd_speed_mps"][on_b_up].max() <= 1.6  # the measured max safe speed


def test_learned_envelope_beats_the_table_rule_on_ice(base, learned):
    # mu = 0.009, open ground: the Table I look-ahead (23 m) keeps the sharpest-turn speed
    # for long stretches; the braking envelope only slows where braking must start.
    course = with_variant(base, VARIANTS["open"], 0.009)
    runs = {
        rule: Simulation(course).run(
            AdaptivePlanner(learned, params_with([f"reaction.rule={rule}"]))
        )
        for rule in ("envelope", "table")
    }
    for rule, r in runs.items():
        assert r.success, (rule, r.abort_reason)
    # Measured: 149.4 vs 182.1 s (0.82; 0.79 before the traction limit slowed both rules'
    # speed-ups on this ice); the claim checked is "at least 10 % faster".
    assert runs["envelope"].time_s < 0.9 * runs["table"].time_s


def test_cells_are_written_as_valid_course_files(tmp_path):
    """`terrain-speed courses case-study` writes the 10 cells; each loads as its cell."""
    from typer.testing import CliRunner

    from terrain_speed.cli import app

    result = CliRunner().invoke(app, ["courses", "case-study", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    files = sorted(tmp_path.glob("*.yaml"))
    assert len(files) == len(casestudy.VARIANTS) * len(casestudy.MUS)
    base = load_course(casestudy.course_path())
    for variant in casestudy.VARIANTS.values():
        for mu in casestudy.MUS:
            written = load_course(tmp_path / f"case_{variant.name}_mu{mu:g}.yaml")
            expected = casestudy.with_variant(base, variant, mu)
            assert written.spec == expected.spec


def _cache_args(base, cache_dir):  # type: ignore[no-untyped-def]
    # One cheap real cell: top speed on grippy ground ends early at the first sharp turn.
    return dict(
        mus=(1.0,),
        variants=("walls",),
        planners=("constant_2.0",),
        course=base,
        cache_dir=cache_dir,
    )


def test_a_cached_cell_is_read_back_as_it_ran_and_a_tampered_one_runs_again(
    base, tmp_path, monkeypatch
):
    (first,) = casestudy.run_case_study(None, **_cache_args(base, tmp_path))
    (stored,) = tmp_path.glob("*.json")
    assert (tmp_path / f"{stored.name}.sha256").exists()
    ran = []
    real_run_cell = casestudy.run_cell

    def counting(*args, **kwargs):  # type: ignore[no-untyped-def]
        ran.append(args)
        return real_run_cell(*args, **kwargs)

    monkeypatch.setattr(casestudy, "run_cell", counting)
    (again,) = casestudy.run_case_study(None, **_cache_args(base, tmp_path))
    assert ran == [] and again.row == first.row
    assert again.result is not None and first.result is not None
    assert again.result.metrics() == first.result.metrics()
    assert (again.result.path_taken, again.result.replans) == (
        first.result.path_taken,
        first.result.replans,
    )
    assert again.result.traces.keys() == first.result.traces.keys()
    for key, column in first.result.traces.items():
        np.testing.assert_array_equal(again.result.traces[key], column)
    stored.write_bytes(stored.read_bytes().replace(b'"replans": 0', b'"replans": 7', 1))
    (third,) = casestudy.run_case_study(None, **_cache_args(base, tmp_path))
    assert len(ran) == 1  # the sidecar no longer matches: run again, never trusted
    assert third.result is not None and third.result.replans == first.result.replans


class _Payload:
    """Unpickling this runs code: it creates the file `marker`."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return (Path.touch, (self.marker,))


def test_the_cell_cache_never_unpickles(base, tmp_path):
    import pickle

    from terrain_speed.artifacts import sha256_bytes

    casestudy.run_case_study(None, **_cache_args(base, tmp_path))
    (stored,) = tmp_path.glob("*.json")
    marker = tmp_path / "ran"
    data = pickle.dumps(_Payload(marker))
    stored.write_bytes(data)
    (tmp_path / f"{stored.name}.sha256").write_text(sha256_bytes(data))  # a matching sidecar
    (cell,) = casestudy.run_case_study(None, **_cache_args(base, tmp_path))
    assert not marker.exists() and cell.result is not None
    assert json.loads(stored.read_bytes())["row"] == cell.row  # recomputed and stored again


def test_cell_json_keeps_what_the_report_draws():
    from terrain_speed.sim.loop import RunResult

    traces = {"time_s": np.array([0.0, 0.02]), "path": np.array([0.0, 1.0])}
    decisions = {
        "time_s": np.array([0.0, 0.02]),
        "theta_rad": np.array([0.1, 1 / 3]),
        "events": ["switch"],
    }
    result = RunResult(
        True,
        0.25,
        False,
        False,
        False,
        False,
        False,
        False,
        1.5,
        75,
        0.002,
        0.1,
        1.0,
        "main",
        1,
        "",
        traces=traces,
        info={"decisions": decisions},
    )
    cell = casestudy.cell_from_json(casestudy.cell_json(casestudy.Cell({"mu": 1.0}, result)))
    assert cell.row == {"mu": 1.0} and cell.result is not None
    assert cell.result.metrics() == result.metrics() and cell.result.success
    np.testing.assert_array_equal(cell.result.traces["path"], traces["path"])
    back = cell.result.info["decisions"]
    assert set(back) == {"time_s", "theta_rad"}
    np.testing.assert_array_equal(back["theta_rad"], decisions["theta_rad"])  # bit for bit
    none = casestudy.cell_from_json(casestudy.cell_json(casestudy.Cell({"mu": 0.5}, None)))
    assert none.result is None and none.row == {"mu": 0.5}
