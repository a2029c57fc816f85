"""Labels: delta post-processing, ramp safe bands, the look-ahead table, figures."""

from __future__ import annotations

import json
import math

import pyarrow as pa
import pytest

from terrain_speed.data.grids import load_grid
from terrain_speed.data.labels import (
    DELTAS_M,
    PAPER_TABLE_I,
    flat_labels,
    flat_success,
    lookahead_table,
    max_safe_speed,
    ramp_labels,
    read_json,
    safe_band,
    write_labels,
)
from terrain_speed.data.store import StoreError, read_table, write_table
from terrain_speed.data.sweep import SweepSettings, run_sweep


def _flat_row(turn, mu, speed, dev, reached=True, **flags):
    return {
        "turn_rad": turn, "turn_deg": math.degrees(turn), "mu": mu, "speed_mps": speed,
        "delta_m": 4.0, "seed": 1, "success": reached and dev <= 4.0, "reached_goal": reached,
        "max_deviation_m": dev, "flipped": flags.get("flipped", False),
        "stalled": flags.get("stalled", False), "wall_contact": flags.get("wall", False),
        "error": "",
    }  # fmt: skip


def test_max_safe_speed_needs_every_slower_speed_to_succeed():
    assert max_safe_speed([0.2, 0.4, 0.6, 0.8], [True, True, False, True]) == 0.4
    assert max_safe_speed([0.8, 0.2, 0.6, 0.4], [True, True, True, True]) == 0.8  # unsorted
    assert max_safe_speed([0.2, 0.4], [False, True]) == 0.0


def test_safe_band_is_the_longest_run_ties_to_the_faster():
    v = [0.1 * k for k in range(1, 9)]
    assert safe_band(v, [False, True, True, False, True, True, True, False]) == (v[4], v[6])
    assert safe_band(v, [True, True, False, False, False, False, True, True]) == (v[6], v[7])
    assert safe_band(v, [False] * 8) is None
    assert safe_band([0.5], [True]) == (0.5, 0.5)


def test_flat_runs_are_judged_at_each_delta():
    row = _flat_row(0.5, 1.0, 1.0, dev=1.2)
    assert [flat_success(row, d) for d in DELTAS_M] == [False] * 9 + [True] * 4
    assert not flat_success(_flat_row(0.5, 1.0, 1.0, dev=0.1, stalled=True), 4.0)
    assert not flat_success(_flat_row(0.5, 1.0, 1.0, dev=0.1, reached=False), 4.0)
    # Deviation grows with speed: the max safe speed shrinks with delta.
    rows = [_flat_row(0.5, 1.0, v, dev=v) for v in (0.4, 0.8, 1.2, 1.6, 2.0)]
    rows.append(_flat_row(0.5, 1.0, 2.4, dev=0.1, flipped=True))
    table = flat_labels(rows).to_pylist()
    by_delta = {r["delta_m"]: r["max_safe_speed_mps"] for r in table}
    assert by_delta == {
        **{0.05: 0.0, 0.1: 0.0, 0.15: 0.0, 0.2: 0.0, 0.25: 0.0, 0.3: 0.0, 0.4: 0.4, 0.5: 0.4},
        **{1.0: 0.8, 1.5: 1.2, 2.0: 2.0, 3.0: 2.0, 4.0: 2.0},
    }
    assert all(r["n_speeds"] == 6 for r in table)
    assert set(table[0]) == {"turn_rad", "mu", "delta_m", "max_safe_speed_mps", "n_speeds"}
    # Runs made at delta 1 m say nothing about larger deltas (they abort beyond delta + 1).
    small = [{**r, "delta_m": 1.0} for r in rows]
    assert {r["delta_m"] for r in flat_labels(small).to_pylist()} == {
        0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 1.0,
    }  # fmt: skip


def test_ramp_labels_per_length_angle_mu():
    ok = [False, True, True, False, True]
    rows = [
        {
            "length_m": 1.0,
            "angle_rad": 0.6,
            "mu": 0.5,
            "speed_mps": round(0.2 * (i + 1), 10),
            "success": s,
        }
        for i, s in enumerate(ok)
    ] + [{"length_m": 2.0, "angle_rad": -0.6, "mu": 0.09, "speed_mps": 1.0, "success": False}]
    by = {(r["length_m"], r["angle_rad"]): r for r in ramp_labels(rows).to_pylist()}
    band = by[(1.0, 0.6)]
    assert band["traversable"] and band["n_speeds"] == 5
    assert (band["min_safe_speed_mps"], band["max_safe_speed_mps"]) == (0.4, 0.6)
    never = by[(2.0, -0.6)]
    assert not never["traversable"] and math.isnan(never["max_safe_speed_mps"])


def test_a_descent_band_starts_at_the_slowest_speed():
    """A descent safe slow and fast but not in between is labelled by its slow run (the
    planner takes any speed under a descent's bound); one whose slowest speed fails is not
    traversable. A climb keeps its longest run."""
    s, f = True, False
    cells = {(0.5, -0.7): [s, s, f, s, s, s], (1.0, -0.7): [f, s, s, s, s, s]}
    cells |= {(0.5, 0.7): [s, s, f, s, s, s]}
    by = {
        (r["length_m"], r["angle_rad"]): r
        for r in ramp_labels(_ramp_rows(cells), robust=False).to_pylist()
    }
    slow = by[(0.5, -0.7)]
    assert (slow["min_safe_speed_mps"], slow["max_safe_speed_mps"]) == (0.1, 0.2)
    assert not by[(1.0, -0.7)]["traversable"]
    climb = by[(0.5, 0.7)]
    assert (climb["min_safe_speed_mps"], climb["max_safe_speed_mps"]) == (0.4, 0.6)


def test_lookahead_rule_on_known_distances():
    # d = 0.2 / mu: log-log linear, so interpolation is exact between measured mus.
    mus = [1.0, 0.5, 0.1, 0.05, 0.01, 0.003]
    rows = [{"mu": m, "speed_mps": 2.0, "stopping_distance_m": 0.2 / m, "stopped": True,
             "error": ""} for m in mus]  # fmt: skip
    table = lookahead_table(rows)
    bins = table["bins"]
    assert [(b["mu_min"], b["mu_max"], b["paper_lookahead_m"]) for b in bins] == [
        (lo, hi, p) for lo, hi, p in PAPER_TABLE_I
    ]
    assert [b["lookahead_m"] for b in bins] == [1.0, 5.0, 22.5, 67.0]  # 0.2/0.003 = 66.7
    assert bins[1]["stopping_distance_m"] == pytest.approx(5.0)  # 0.04 interpolated
    assert table["stopping"][0] == [0.003, pytest.approx(66.6667, abs=1e-4)]
    assert "rounded up to 0.5 m" in table["rule"]


@pytest.mark.slow
def test_labels_from_real_sweeps_and_figures(tmp_path):
    data = tmp_path / "data"
    settings = SweepSettings(workers=1, progress=False)
    run_sweep("stopping", load_grid("stopping", preset="quick"), data, settings)
    # Flat and ramp tables in the sweep format (real physics is covered in test_sweep).
    flat = [_flat_row(math.radians(t), mu, v, dev=v * (t / 90 + 0.1) / mu**0.2)
            for t in (0, 90) for mu in (1.0, 0.05) for v in (0.5, 1.0, 2.0)]  # fmt: skip
    write_table(data / "flat.parquet", pa.Table.from_pylist(flat), {"provenance_hash": "x"})
    ramp = [{"length_m": L, "angle_rad": a, "mu": 0.5, "speed_mps": v, "success": v > 0.5,
             "flipped": False, "stalled": v <= 0.5} for L in (1.0, 2.0) for a in (0.6, -0.6)
            for v in (0.5, 1.0)]  # fmt: skip
    write_table(data / "ramp.parquet", pa.Table.from_pylist(ramp), {"provenance_hash": "y"})

    written = write_labels(data, data / "labels")
    assert {p.name for p in written.files} == {
        "flat_labels.parquet", "ramp_labels.parquet", "descent_band_labels.parquet",
        "lookahead.json",
    }  # fmt: skip
    flat_table, meta = read_table(data / "labels" / "flat_labels.parquet")
    assert meta["source_provenance_hash"] == "x" and flat_table.num_rows == 4 * len(DELTAS_M)
    look = read_json(data / "labels" / "lookahead.json")
    stopping = look["stopping"]
    # Physics: the measured stopping distance grows as friction falls.
    dists = [d for _, d in sorted(stopping, reverse=True)]
    assert dists == sorted(dists) and dists[0] > 0
    assert [b["lookahead_m"] for b in look["bins"]] == sorted(
        b["lookahead_m"] for b in look["bins"]
    )
    # The command prints the derived table beside the paper's.
    from typer.testing import CliRunner

    from terrain_speed.cli import app

    r = CliRunner().invoke(app, ["labels", str(data), "--out", str(tmp_path / "l2")])
    assert r.exit_code == 0, r.output
    assert "paper" in r.output and "15 m" in r.output and "2.5 m" in r.output
    # A damaged report is refused, naming the file.
    path = data / "labels" / "lookahead.json"
    obj = json.loads(path.read_text())
    obj["bins"][0]["lookahead_m"] = 99.0
    path.write_text(json.dumps(obj))
    with pytest.raises(StoreError, match="lookahead.json.*checksum"):
        read_json(path)

    from terrain_speed.data.label_figures import plot_all

    figs = plot_all(data, tmp_path / "fig")
    assert [p.name for p in figs] == ["max_safe_speed_vs_turn.png", "ramp_outcomes.png"]
    assert all(p.stat().st_size > 10_000 for p in figs)


def _ramp_rows(cells: dict[tuple[float, float], list[bool]], mu: float = 0.5) -> list[dict]:
    return [
        {
            "length_m": length,
            "angle_rad": angle,
            "mu": mu,
            "speed_mps": round(0.1 * (i + 1), 10),
            "success": ok,
        }
        for (length, angle), oks in cells.items()
        for i, ok in enumerate(oks)
    ]


def test_a_descent_band_must_hold_on_its_harder_neighbours():
    """A descent's speed counts only if it also succeeded one grid step longer and steeper;
    a climb keeps its own band; the harder corner of the grid has no neighbours to ask."""
    s, f = True, False
    cells = {
        (0.5, -0.6): [s, s, s, s],
        (1.0, -0.6): [s, s, f, s],  # longer: 0.3 flips
        (0.5, -0.8): [s, f, s, s],  # steeper: 0.2 flips
        (1.0, -0.8): [s, s, s, f],  # both: 0.4 flips
        (0.5, 0.6): [f, s, s, s],
        (1.0, 0.6): [f, f, f, f],  # a longer climb no speed makes
    }
    by = {(r["length_m"], r["angle_rad"]): r for r in ramp_labels(_ramp_rows(cells)).to_pylist()}
    easy = by[(0.5, -0.6)]
    assert (easy["min_safe_speed_mps"], easy["max_safe_speed_mps"]) == (0.1, 0.1)
    corner = by[(1.0, -0.8)]  # no harder neighbour in the grid: its own band
    assert (corner["min_safe_speed_mps"], corner["max_safe_speed_mps"]) == (0.1, 0.3)
    climb = by[(0.5, 0.6)]
    assert climb["traversable"] and (climb["min_safe_speed_mps"], climb["max_safe_speed_mps"]) == (
        0.2,
        0.4,
    )
    raw = {
        (r["length_m"], r["angle_rad"]): r
        for r in ramp_labels(_ramp_rows(cells), robust=False).to_pylist()
    }
    assert raw[(0.5, -0.6)]["max_safe_speed_mps"] == 0.4
