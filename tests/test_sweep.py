"""Sweeps: the paper's grids, the checksummed store, error rows, determinism, kill and resume."""

from __future__ import annotations

import math
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from terrain_speed.data.grids import (
    KINDS,
    MODEL_KINDS,
    PRESETS,
    GridError,
    grid_dict,
    load_grid,
    parse_grid,
    preset_path,
)
from terrain_speed.data.provenance import provenance_hash, trial_key, trial_seed
from terrain_speed.data.rows import run_one
from terrain_speed.data.store import StoreError, load_sweep, read_table, write_table
from terrain_speed.data.sweep import SweepSettings, run_sweep
from terrain_speed.trials.registry import KINDS as TRIAL_KINDS

ROOT = Path(__file__).resolve().parents[1]
CLI = Path(sys.executable).parent / "terrain-speed"
TIMING = {"wall_time_s"}  # the only columns allowed to differ between runs


def test_paper_grids_are_the_papers():
    flat = load_grid("flat", preset="paper")
    assert len(flat.trials()) == 600
    assert flat.turn_deg == tuple(float(15 * k) for k in range(12))
    assert flat.mu == (1.0, 0.5, 0.09, 0.05, 0.009)
    assert flat.speed_mps == tuple(round(0.2 * k, 10) for k in range(1, 11))
    assert flat.delta_m == 4.0
    ramp = load_grid("ramp", preset="paper")
    assert len(ramp.trials()) == 2880
    assert ramp.length_m == (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    assert sorted(ramp.angle_rad) == [-0.6, -0.55, -0.5, -0.4, 0.4, 0.5, 0.55, 0.6]
    assert ramp.mu == (0.09, 0.5, 1.0)
    # Exact decimals: 0.3 is 0.3, not 0.30000000000000004 from repeated addition.
    assert ramp.speed_mps == tuple(round(0.1 * k, 10) for k in range(1, 21))
    assert 0.3 in ramp.speed_mps and 0.7 in ramp.speed_mps
    stop = load_grid("stopping", preset="paper")
    assert stop.mu == (1.0, 0.5, 0.2, 0.09, 0.05, 0.04, 0.02, 0.009, 0.005, 0.002)
    assert stop.speed_mps == 2.0
    assert set(flat.mu) <= set(stop.mu)  # every mu of the flat grid, and a few more


def test_seed_grids_widen_the_papers():
    """The shipped models' data: the paper's stopping grid, its flat grid with two more mu,
    and ramps over what random course files hold (course_gen.CourseGenParams)."""
    from terrain_speed.studies.course_gen import CourseGenParams

    assert load_grid("stopping", preset="seed") == load_grid("stopping", preset="paper")
    flat, paper_flat = load_grid("flat", preset="seed"), load_grid("flat", preset="paper")
    assert set(paper_flat.mu) < set(flat.mu) and len(flat.trials()) == 840
    for field in ("turn_deg", "speed_mps", "delta_m"):
        assert getattr(flat, field) == getattr(paper_flat, field)
    ramp = load_grid("ramp", preset="seed")
    assert len(ramp.trials()) == 14400
    gen = CourseGenParams()
    assert min(ramp.length_m) <= gen.ramp_length_m[0] and max(ramp.length_m) >= gen.ramp_length_m[1]
    angles = sorted(abs(a) for a in ramp.angle_rad)
    assert angles[0] <= gen.ramp_angle_rad[0] and angles[-1] >= gen.ramp_angle_rad[1]
    assert sorted(ramp.angle_rad) == sorted(-a for a in ramp.angle_rad)  # climbs and descents
    assert min(ramp.mu) <= gen.ramp_surface_mu[0] and max(ramp.mu) == 1.0
    assert set(load_grid("ramp", preset="paper").speed_mps) == set(ramp.speed_mps)


def test_quick_preset_is_small_and_repo_copies_match():
    for kind in KINDS:
        assert 1 <= len(load_grid(kind, preset="quick").trials()) <= 40
    for name in ("seed", "paper", "quick"):
        assert (ROOT / "configs" / f"{name}.yaml").read_text() == preset_path(name).read_text()


def test_provenance_hash_is_stable_and_follows_the_grid():
    a = load_grid("flat", preset="paper")
    b = parse_grid("flat", {"turn_deg": {"start": 0, "stop": 165, "step": 15},
                            "mu": [1.0, 0.5, 0.09, 0.05, 0.009],
                            "speed_mps": [0.2 * k for k in range(1, 11)]})  # fmt: skip
    assert provenance_hash("flat", a) == provenance_hash("flat", b)
    c = parse_grid("flat", {"turn_deg": [0, 15], "mu": [1.0], "speed_mps": [0.2]})
    assert provenance_hash("flat", a) != provenance_hash("flat", c)
    # The per-trial seed depends on the inputs only.
    t0, t1 = a.trials()[:2]
    assert trial_seed("flat", t0) == trial_seed("flat", dict(t0))
    assert trial_seed("flat", t0) != trial_seed("flat", t1)


# The shipped models' labels name these sweeps (src/terrain_speed/models/*.json,
# "source_provenance_hash"): a change here means the models no longer match the code.
SEED_PROVENANCE = {
    "flat": "7976a387b8551eeb",
    "ramp": "a42e7addd474067b",
    "stopping": "6d1dc7cda95762d0",
    "patch": "09db848dfdd63d45",
    "arc": "4c87901b57f14097",  # the arc grid with ice below the flat grid (the arc table's data)
    "descent": "88f23e3fcf9c9a77",  # descents between the ramp lengths (the fast bands' data)
    "crawl": "2e3d71a6bc35af2a",  # sharp corners on ice at the crawl (the crawl table's data)
}


def test_seed_provenance_hashes_are_pinned():
    got = {kind: provenance_hash(kind, load_grid(kind, preset="seed")) for kind in KINDS}
    assert got == SEED_PROVENANCE
    shipped = set()
    for models_json in sorted((ROOT / "src" / "terrain_speed" / "models").glob("*.json")):
        shipped |= set(re.findall(r'"source_provenance_hash": "(\w+)"', models_json.read_text()))
    assert shipped == {SEED_PROVENANCE[k] for k in MODEL_KINDS}


def test_every_kind_is_registered_once_with_its_own_grid_and_columns():
    kinds = ("flat", "ramp", "stopping", "patch", "arc", "descent", "crawl")
    assert KINDS == tuple(TRIAL_KINDS) == kinds
    assert MODEL_KINDS == ("flat", "ramp", "stopping", "arc", "descent", "crawl")
    assert PRESETS == ("seed", "paper", "quick")
    for name, kind in TRIAL_KINDS.items():
        assert kind.name == name
        grid = load_grid(name, preset="quick")
        assert isinstance(grid, kind.grid)
        assert all(set(kind.input_columns) <= set(t) for t in grid.trials())
        # A trial that raised is a failure, counted under "error".
        assert kind.failed()[kind.outcome_column] is False and "error" in kind.failure_causes


def test_bad_grid_lists_every_problem(tmp_path):
    with pytest.raises(GridError) as err:
        parse_grid(
            "ramp",
            {"length_m": [], "angle_rad": [0.0, 0.4], "mu": [3.0], "speed_mps": [0.5], "x": 1},
            "g.yaml",
        )
    text = "\n".join(err.value.problems)
    assert "g.yaml: ramp.x: unknown field" in text
    assert "ramp.length_m: expected a non-empty list" in text
    assert "ramp.angle_rad: 0.0 must be nonzero" in text
    assert "ramp.mu: 3.0 is outside" in text
    f = tmp_path / "grid.yaml"
    f.write_text("flat: {turn_deg: [0], mu: [1.0], speed_mps: [0.5]}\n")
    with pytest.raises(GridError, match="no 'ramp' section"):
        load_grid("ramp", path=f)


def test_store_round_trip_and_corruption_is_detected(tmp_path):
    grid = load_grid("stopping", preset="quick")
    rows = [run_one("stopping", t, grid) for t in grid.trials()[:2]]
    import pyarrow as pa

    path = tmp_path / "t.parquet"
    write_table(path, pa.Table.from_pylist(rows), {"provenance_hash": "abc"})
    table, meta = read_table(path)
    assert table.to_pylist() == rows and meta["provenance_hash"] == "abc"
    # Truncated file.
    data = path.read_bytes()
    (tmp_path / "cut.parquet").write_bytes(data[: len(data) // 2])
    with pytest.raises(StoreError, match="cut.parquet"):
        read_table(tmp_path / "cut.parquet")
    # Same bytes layout, different value: the checksum catches it.
    t = pq.read_table(path)
    col = t.column("stopping_distance_m").to_pylist()
    col[0] += 1.0
    t2 = t.set_column(t.schema.get_field_index("stopping_distance_m"), "stopping_distance_m",
                      pa.array(col))  # fmt: skip
    pq.write_table(t2.replace_schema_metadata(t.schema.metadata), tmp_path / "bad.parquet")
    with pytest.raises(StoreError, match="bad.parquet.*checksum mismatch"):
        read_table(tmp_path / "bad.parquet")


def test_a_patch_sweep_runs_every_trial_of_its_grid(tmp_path):
    grid = load_grid("patch", preset="quick")
    summary = run_sweep("patch", grid, tmp_path, SweepSettings(workers=1, progress=False))
    assert summary.ran == len(grid.trials()) == 6
    table, meta = load_sweep(tmp_path, "patch")
    assert set(table.schema.names) >= {
        *TRIAL_KINDS["patch"].input_columns,
        "seed",
        "max_deviation_m",
    }
    rows = {(r["patch_m"], r["speed_mps"]): r for r in table.to_pylist()}
    assert all(not r["error"] for r in rows.values())
    # The larger patch is the harder one at speed (1 m and 3 m half-size, 2 m/s).
    assert rows[(3.0, 2.0)]["max_deviation_m"] > rows[(1.0, 2.0)]["max_deviation_m"]
    assert "patch" not in MODEL_KINDS and meta["kind"] == "patch"
    from terrain_speed.data.label_figures import plot_all

    (fig,) = plot_all(tmp_path, tmp_path / "fig")
    assert fig.name == "patch_deviation_floor_mu1.png" and fig.stat().st_size > 10_000
    with pytest.raises(GridError, match="no 'patch' section"):
        load_grid("patch", preset="paper")  # the paper ran no patch trials
    with pytest.raises(GridError, match="patch.patch_m: 0.0 is outside"):
        parse_grid("patch", {**grid_dict(grid), "patch_m": [0.0]})


def test_an_arc_sweep_runs_every_trial_of_its_grid(tmp_path):
    grid = load_grid("arc", preset="quick")
    summary = run_sweep("arc", grid, tmp_path, SweepSettings(workers=1, progress=False))
    assert summary.ran == len(grid.trials()) == 6 and "arc" in MODEL_KINDS
    table, _ = load_sweep(tmp_path, "arc")
    assert set(table.schema.names) >= {*TRIAL_KINDS["arc"].input_columns, "seed", "max_deviation_m"}
    rows = {(r["radius_m"], r["speed_mps"]): r for r in table.to_pylist()}
    assert all(not r["error"] for r in rows.values())
    # The 4 m arc is followed closer than the sharp corner is cut, at every speed.
    assert all(rows[(4.0, v)]["max_deviation_m"] < rows[(0.0, v)]["max_deviation_m"]
               for v in grid.speed_mps)  # fmt: skip
    from terrain_speed.data.label_figures import plot_all

    (fig,) = plot_all(tmp_path, tmp_path / "fig")
    assert fig.name == "arc_deviation.png" and fig.stat().st_size > 10_000


def test_a_trial_that_raises_becomes_an_error_row():
    grid = parse_grid("flat", {"turn_deg": [0], "mu": [1.0], "speed_mps": [1.0]})
    bad = {**grid.trials()[0], "mu": -1.0}  # rejected by the course schema inside the trial
    row = run_one("flat", bad, grid)
    assert row["success"] is False and row["reached_goal"] is False
    assert "friction" in row["error"] or "mu" in row["error"]
    assert math.isnan(row["max_deviation_m"])


def _comparable(table):
    cols = [c for c in table.schema.names if c not in TIMING]
    return table.select(cols).to_pylist()


@pytest.mark.slow
def test_same_results_whatever_the_executor_or_worker_count(tmp_path):
    grid = load_grid("ramp", preset="quick")
    runs = {}
    for name, settings in {
        "local1": SweepSettings(workers=1, progress=False),
        "local2": SweepSettings(workers=2, progress=False, batch_trials=3),
        "ray": SweepSettings(workers=2, executor="ray", progress=False),
    }.items():
        summary = run_sweep("ramp", grid, tmp_path / name, settings)
        assert summary.ran == len(grid.trials()) and summary.skipped == 0
        table, meta = load_sweep(tmp_path / name, "ramp")
        assert meta["provenance_hash"] == provenance_hash("ramp", grid)
        assert meta["vehicle_hash"] and meta["mujoco_version"] and meta["package_version"]
        assert meta["grid"]["length_m"] == list(grid.length_m)
        runs[name] = _comparable(table)
    assert runs["local1"] == runs["local2"] == runs["ray"]
    rows = runs["local1"]
    # One row per trial, in grid order, carrying its inputs; some succeed and some fail.
    assert [trial_key("ramp", r) for r in rows] == [trial_key("ramp", t) for t in grid.trials()]
    assert 0 < sum(r["success"] for r in rows) < len(rows)
    assert all(r["error"] == "" for r in rows)
    # Rerunning an up-to-date sweep runs nothing.
    again = run_sweep("ramp", grid, tmp_path / "local1", SweepSettings(workers=1, progress=False))
    assert again.ran == 0 and again.skipped == len(rows)


def _chunk_rows(out: Path, kind: str) -> list[tuple[float, ...]]:
    keys = []
    for chunk in sorted((out / ".partial" / kind).glob("chunk-*.parquet")):
        keys += [trial_key(kind, r) for r in read_table(chunk)[0].to_pylist()]
    return keys


# Slow trials (0.2-0.6 m/s over 30 m; the 24 take 6.8 s with 2 workers), so the sweep is
# surely still running when the test interrupts it (the quick preset's 24 take about 1 s).
SLOW_FLAT_GRID = (
    "flat: {turn_deg: [0, 90, 150], mu: [1.0, 0.05], speed_mps: [0.2, 0.3, 0.4, 0.6]}\n"
)


def _start(out: Path, workers: int) -> subprocess.Popen[str]:
    grid = out.parent / "slow_flat.yaml"
    grid.write_text(SLOW_FLAT_GRID)
    cmd = [str(CLI), "sweep", "flat", "--grid", str(grid), "--out", str(out),
           "--workers", str(workers), "--chunk-trials", "3"]  # fmt: skip
    # As from a terminal: a suite started in the background (`make test &`) inherits SIGINT
    # ignored, and the sweep would never see the Ctrl-C (it ran to the end, exit 0).
    return subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _wait_for_chunk(proc: subprocess.Popen[str], out: Path, at_least: int) -> None:
    deadline = time.monotonic() + 60
    while len(_chunk_rows_safe(out)) < at_least:
        assert proc.poll() is None, "the sweep finished before it could be interrupted"
        assert time.monotonic() < deadline
        time.sleep(0.1)


def _chunk_rows_safe(out: Path) -> list[tuple[float, ...]]:
    try:
        return _chunk_rows(out, "flat")
    except (StoreError, FileNotFoundError):
        return []  # a chunk being renamed into place while we list


@pytest.mark.slow
def test_sweep_survives_ctrl_c_and_kill_9_and_resumes_without_redoing(tmp_path):
    out = tmp_path / "data"
    (tmp_path / "slow_flat.yaml").write_text(SLOW_FLAT_GRID)
    total = len(load_grid("flat", path=tmp_path / "slow_flat.yaml").trials())

    # Ctrl-C: saves what is done, says how to resume, exits 130 without a traceback.
    proc = _start(out, workers=2)
    _wait_for_chunk(proc, out, 3)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    after_int = _chunk_rows(out, "flat")
    assert 3 <= len(after_int) < total

    # kill -9 mid-way through the resumed run.
    proc = _start(out, workers=1)
    _wait_for_chunk(proc, out, len(after_int) + 3)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    done = _chunk_rows(out, "flat")
    assert len(set(done)) == len(done) and set(after_int) <= set(done)
    assert len(done) < total

    # Same command again: skips exactly the saved trials, runs only the rest.
    proc = _start(out, workers=1)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    m = re.search(r"ran (\d+), skipped (\d+) already done", stdout)
    assert m is not None, stdout
    assert (int(m.group(1)), int(m.group(2))) == (total - len(done), len(done))
    table, _ = load_sweep(out, "flat")
    keys = [trial_key("flat", r) for r in table.to_pylist()]
    assert len(keys) == total == len(set(keys))
    assert not (out / ".partial").exists()
    assert set(table.schema.names) >= {
        *TRIAL_KINDS["flat"].input_columns,
        "seed",
        "success",
        "error",
    }


def test_cli_rejects_bad_sweep_requests_in_one_line_each(tmp_path):
    from typer.testing import CliRunner

    from terrain_speed.cli import app

    runner = CliRunner()
    r = runner.invoke(app, ["sweep", "flat", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "error: give exactly one of --preset and --grid" in r.stderr
    r = runner.invoke(app, ["sweep", "slope", "--preset", "quick", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "is not one of flat, ramp, stopping, patch, arc" in r.stderr
    r = runner.invoke(app, ["sweep", "flat", "--preset", "big", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "--preset: 'big'" in r.stderr
    (tmp_path / "flat.parquet").write_bytes(b"PAR1 not really")
    r = runner.invoke(app, ["labels", str(tmp_path)])
    assert r.exit_code == 2 and "flat.parquet" in r.stderr and "Traceback" not in r.stderr
