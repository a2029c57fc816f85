"""Safety campaigns: verdicts per course, the resumable store, executors, the summary."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from terrain_speed.cli import app
from terrain_speed.studies.campaign import (
    BEST_FILE,
    STORE_DIR,
    CampaignError,
    CampaignSettings,
    PlannerChoice,
    read_store,
    run_campaign,
    summarise,
)

FLAT = {
    "name": "flat",
    "friction": 1.0,
    "deviation_m": 1.0,
    "walls": False,
    "paths": [{"name": "p", "waypoints": [[0, 0], [5, 0]]}],
}
# Much too steep for its friction (tan 0.8 = 1.03 > 0.3): no speed climbs it.
STEEP = {
    "name": "steep",
    "friction": 0.3,
    "deviation_m": 1.0,
    "walls": False,
    "paths": [
        {
            "name": "p",
            "waypoints": [[0, 0], [6, 0]],
            "ramps": [{"at_m": 1.5, "length_m": 1.0, "angle_rad": 0.8}],
        }
    ],
}


def _write(d: Path, name: str, data: dict) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    path = d / name
    path.write_text(yaml.safe_dump(data))
    return path


def _lines(path: Path) -> list[str]:
    return [line for line in path.read_text().splitlines() if line.strip()]


CONSTANT = PlannerChoice("constant", speed_mps=1.0)
NO_BEST = CampaignSettings(best_constant=False)


def test_a_stall_on_a_ramp_is_an_untraversable_entry(tmp_path):
    _write(tmp_path, "a_flat.yaml", FLAT)
    _write(tmp_path, "b_steep.yaml", STEEP)
    out = run_campaign(tmp_path, CONSTANT, NO_BEST)
    s = out.summary
    assert (s["courses"], s["succeeded"], s["untraversable_entries"]) == (2, 1, 1)
    records, _ = read_store(out.store)
    steep = records["b_steep.yaml"]
    assert steep["untraversable_entry"] == "p.ramps.0"
    assert steep["metrics"]["stalled"] or steep["metrics"]["flipped"]
    assert records["a_flat.yaml"]["untraversable_entry"] == ""
    assert s["median_time_ratio_vs_best_constant"] is None  # no baseline asked for


def test_time_ratio_against_the_best_safe_constant_speed(tmp_path):
    _write(tmp_path, "flat.yaml", FLAT)
    out = run_campaign(tmp_path, CONSTANT)
    best, _ = read_store(tmp_path / STORE_DIR / BEST_FILE)
    assert best["flat.yaml"]["speed_mps"] == 2.0  # a short straight: top speed is safe
    run, _ = read_store(out.store)
    ratio = run["flat.yaml"]["metrics"]["time_s"] / best["flat.yaml"]["time_s"]
    assert out.summary["median_time_ratio_vs_best_constant"] == pytest.approx(ratio, abs=1e-4)
    assert 1.5 < ratio < 2.2  # half the speed, nearly twice the time (less the shared start-up)


def test_the_store_resumes_and_reruns_only_what_is_missing_or_corrupt(tmp_path):
    _write(tmp_path, "a.yaml", FLAT)
    _write(tmp_path, "b.yaml", {**FLAT, "name": "b", "friction": 0.5})
    first = run_campaign(tmp_path, CONSTANT, NO_BEST)
    assert (first.ran, first.skipped) == (2, 0)
    again = run_campaign(tmp_path, CONSTANT, NO_BEST)
    assert (again.ran, again.skipped, again.warnings) == (0, 2, [])
    assert len(_lines(first.store)) == 2
    # A crash mid-write leaves a truncated last line: that course reruns, with a warning.
    text = first.store.read_text()
    first.store.write_text(text[: len(text) - 40])
    healed = run_campaign(tmp_path, CONSTANT, NO_BEST)
    assert healed.ran == 1 and len(healed.warnings) == 1 and "corrupt" in healed.warnings[0]
    records, warnings = read_store(first.store)
    assert set(records) == {"a.yaml", "b.yaml"} and len(warnings) == 1
    # An edited course file is a different course: it reruns.
    _write(tmp_path, "a.yaml", {**FLAT, "friction": 0.8})
    assert run_campaign(tmp_path, CONSTANT, NO_BEST).ran == 1
    assert healed.summary == summarise("constant-1", [records["a.yaml"], records["b.yaml"]], {})


def test_records_of_other_code_or_models_run_again(tmp_path, monkeypatch):
    from terrain_speed.studies import campaign

    _write(tmp_path, "a.yaml", FLAT)
    run_campaign(tmp_path, CONSTANT, NO_BEST)
    monkeypatch.setattr(campaign, "code_sha256", lambda root=None: f"other code {root}")
    again = run_campaign(tmp_path, CONSTANT, NO_BEST)
    assert again.ran == 1 and any("other code" in w for w in again.warnings)
    assert run_campaign(tmp_path, CONSTANT, NO_BEST).ran == 0  # rerun under this "code"
    # An adaptive record is also tied to its model files' bytes.
    import shutil

    from terrain_speed.learning.speed_models import DEFAULT_MODELS_DIR

    copy = shutil.copytree(DEFAULT_MODELS_DIR, tmp_path / "models")
    shipped = campaign.models_sha256(PlannerChoice("adaptive"))
    assert campaign.models_sha256(PlannerChoice("adaptive", models_dir=str(copy))) == shipped
    (copy / "flat.json").write_text((copy / "flat.json").read_text() + " ")
    assert campaign.models_sha256(PlannerChoice("adaptive", models_dir=str(copy))) != shipped
    assert campaign.models_sha256(CONSTANT) == ""


def test_a_process_pool_gives_the_same_records(tmp_path):
    for name, data in (("a.yaml", FLAT), ("b.yaml", {**FLAT, "name": "b", "friction": 0.05})):
        _write(tmp_path / "one", name, data)
        _write(tmp_path / "two", name, data)
    run_campaign(tmp_path / "one", CONSTANT, NO_BEST)
    pooled = run_campaign(tmp_path / "two", CONSTANT, CampaignSettings(2, best_constant=False))
    one, _ = read_store(tmp_path / "one" / STORE_DIR / "constant-1.jsonl")
    two, _ = read_store(pooled.store)

    def physics(r: dict) -> dict:
        m = dict(r["metrics"])
        m.pop("wall_time_s")
        return m

    assert {k: physics(v) for k, v in one.items()} == {k: physics(v) for k, v in two.items()}


def test_faults_label_the_store_and_change_the_run(tmp_path):
    _write(tmp_path, "flat.yaml", FLAT)
    faulty = PlannerChoice("constant", speed_mps=1.0, faults=("odom-noise=0.3",))
    out = run_campaign(tmp_path, faulty, NO_BEST)
    assert out.store.name == "constant-1+odom-noise=0.3.jsonl"
    clean = run_campaign(tmp_path, CONSTANT, NO_BEST)
    a, _ = read_store(out.store)
    b, _ = read_store(clean.store)
    assert (
        a["flat.yaml"]["metrics"]["max_deviation_m"] != b["flat.yaml"]["metrics"]["max_deviation_m"]
    )


def test_bad_settings_and_bad_courses_are_refused_before_anything_runs(tmp_path):
    _write(tmp_path, "ok.yaml", FLAT)
    with pytest.raises(CampaignError) as info:
        run_campaign(tmp_path, PlannerChoice("constant"), CampaignSettings(workers=0))
    assert any("--speed" in p for p in info.value.problems)
    assert any("--workers" in p for p in info.value.problems)
    _write(tmp_path, "bad.yaml", {**FLAT, "friction": 7.0})
    from terrain_speed.world.course import CourseError

    with pytest.raises(CourseError) as course_info:
        run_campaign(tmp_path, CONSTANT, NO_BEST)
    assert any("bad.yaml" in p and "friction" in p for p in course_info.value.problems)
    assert not (tmp_path / STORE_DIR).exists()


def test_the_json_summary_has_the_contract_keys(tmp_path):
    _write(tmp_path, "flat.yaml", FLAT)
    result = CliRunner().invoke(
        app,
        [
            "campaign",
            str(tmp_path),
            "--planner",
            "constant",
            "--speed",
            "1.0",
            "--workers",
            "1",
            "--no-best-constant",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    for key in (
        "courses",
        "succeeded",
        "flips",
        "wall_contacts",
        "deviation_violations",
        "untraversable_entries",
        "median_time_ratio_vs_best_constant",
    ):
        assert key in summary
    assert (summary["courses"], summary["succeeded"]) == (1, 1)
    saved = json.loads((tmp_path / STORE_DIR / "constant-1.summary.json").read_text())
    assert saved["succeeded"] == 1 and len(saved["sha256"]) == 64


def test_curvature_baseline_runs_in_a_campaign(tmp_path):
    _write(tmp_path, "flat.yaml", FLAT)
    out = run_campaign(tmp_path, PlannerChoice("curvature"), NO_BEST)
    assert out.summary["succeeded"] == 1


def _models_available() -> bool:
    if importlib.util.find_spec("terrain_speed.planning.planner") is None:
        return False
    try:
        from terrain_speed.studies.campaign import load_models

        load_models(None)
    except Exception:
        return False
    return True


@pytest.mark.skipif(not _models_available(), reason="no planner or shipped speed models yet")
def test_adaptive_planner_runs_in_a_campaign(tmp_path):
    _write(tmp_path, "flat.yaml", FLAT)
    _write(tmp_path, "steep.yaml", STEEP)
    out = run_campaign(tmp_path, PlannerChoice("adaptive"), NO_BEST)
    s = out.summary
    assert s["courses"] == 2 and s["errors"] == 0
    assert s["untraversable_entries"] == 0 and s["flips"] == 0


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray extra not installed")
def test_the_ray_executor_gives_the_same_records(tmp_path):
    for sub in ("local", "ray"):
        _write(tmp_path / sub, "flat.yaml", FLAT)
        _write(tmp_path / sub, "slippery.yaml", {**FLAT, "name": "s", "friction": 0.02})
    local = run_campaign(tmp_path / "local", CONSTANT, NO_BEST)
    on_ray = run_campaign(
        tmp_path / "ray", CONSTANT, CampaignSettings(2, executor="ray", best_constant=False)
    )
    a, _ = read_store(local.store)
    b, _ = read_store(on_ray.store)
    for name in a:
        ma, mb = dict(a[name]["metrics"]), dict(b[name]["metrics"])
        ma.pop("wall_time_s")
        mb.pop("wall_time_s")
        assert ma == mb
    assert local.summary == on_ray.summary


def test_planner_settings_label_the_store_and_reach_the_planner():
    from terrain_speed.studies.campaign import make_controller

    choice = PlannerChoice("adaptive", params=("alignment_ticks=0",), faults=("mu-bias=2",))
    assert choice.label() == "adaptive+alignment_ticks=0+mu-bias=2"
    assert choice.problems() == []
    assert make_controller(choice).params.alignment.ticks == 0  # type: ignore[attr-defined]
    assert any("--param" in p for p in PlannerChoice("adaptive", params=("x=1",)).problems())


def test_best_constants_rerun_only_when_the_simulation_code_changes(tmp_path, monkeypatch):
    from terrain_speed.artifacts import module_closure
    from terrain_speed.studies import campaign

    closure = module_closure(campaign.BEST_CONSTANT_CODE)
    assert {
        "control.baselines",
        "sim.loop",
        "sim.scene",
        "vehicle.jackal",
        "vehicle.pursuit",
        "world.course",
    } <= closure
    assert (
        not {
            "planning.planner",
            "learning.speed_models",
            "studies.campaign",
            "learning.train",
        }
        & closure
    )
    _write(tmp_path, "a.yaml", FLAT)
    with_best = CampaignSettings(workers=1)

    def code(planner: str, physics: str):  # type: ignore[no-untyped-def]
        return lambda root=None: physics if root == campaign.BEST_CONSTANT_CODE else planner

    monkeypatch.setattr(campaign, "code_sha256", code("planner 1", "physics 1"))
    run_campaign(tmp_path, CONSTANT, with_best)
    best = tmp_path / STORE_DIR / BEST_FILE
    monkeypatch.setattr(campaign, "code_sha256", code("planner 2", "physics 1"))
    assert run_campaign(tmp_path, CONSTANT, with_best).ran == 1
    assert len(_lines(best)) == 1  # the planner changed: the best constant still holds
    monkeypatch.setattr(campaign, "code_sha256", code("planner 2", "physics 2"))
    out = run_campaign(tmp_path, CONSTANT, with_best)
    assert out.ran == 0 and len(_lines(best)) == 2  # the simulation changed: searched again
    # Told to compare with the recorded ones, a campaign searches no more after a change of
    # the simulation code, says so, and still searches a course file that changed.
    monkeypatch.setattr(campaign, "code_sha256", code("planner 2", "physics 3"))
    reuse = CampaignSettings(workers=1, recorded_best=True)
    out = run_campaign(tmp_path, CONSTANT, reuse)
    assert len(_lines(best)) == 2 and out.summary["courses_with_safe_constant"] == 1
    assert any("compared with as recorded" in w for w in out.warnings)
    _write(tmp_path, "a.yaml", {**FLAT, "friction": 0.9})
    run_campaign(tmp_path, CONSTANT, reuse)
    assert len(_lines(best)) == 3


def test_campaign_table_lists_the_unsafe_runs_with_their_delta(tmp_path):
    # A constant 1 m/s drives up the steep climb and fails on it (an untraversable entry:
    # unsafe); the flat course finishes and has no row.
    _write(tmp_path, "flat.yaml", FLAT)
    _write(tmp_path, "steep.yaml", STEEP)
    run_campaign(tmp_path, CONSTANT, NO_BEST)
    result = CliRunner().invoke(app, ["campaign-table", str(tmp_path), "--unsafe"])
    assert result.exit_code == 0, result.output
    rows = [r for r in result.stdout.splitlines() if r.startswith(f"| {tmp_path.name} ")]
    assert len(rows) == 1 and "| steep.yaml |" in rows[0] and "| 1.00 |" in rows[0]
