"""The arc-speed table (`learning.arc_table`): the arc trials' labels, queried no faster than
the least label around the query, nothing outside the grid, and the file sealed."""

from __future__ import annotations

import json
import math

import numpy as np
import pyarrow as pa
import pytest

from terrain_speed.data.labels import arc_labels
from terrain_speed.learning.arc_table import ARC_FILE, ArcTable, ArcTableError, load_arc_table
from terrain_speed.learning.speed_models import LearnedSpeedModels


def _row(turn_deg: float, mu: float, radius: float, speed: float, dev: float) -> dict:
    return {"turn_rad": math.radians(turn_deg), "mu": mu, "radius_m": radius,
            "speed_mps": speed, "delta_m": 4.0, "reached_goal": True, "flipped": False,
            "stalled": False, "wall_contact": False, "max_deviation_m": dev}  # fmt: skip


def _table() -> ArcTable:
    rows = []
    for turn in (30.0, 90.0):
        for mu in (0.1, 1.0):
            for radius in (1.0, 4.0):
                for speed in (0.5, 1.0, 1.5, 2.0):
                    # Deviation grows with speed and turn, falls with grip and radius.
                    dev = speed * turn / 90.0 / (mu * radius)
                    rows.append(_row(turn, mu, radius, speed, dev))
    return ArcTable.from_labels(arc_labels(rows, deltas_m=(0.5, 2.0)), {"source": "test"})


def test_a_label_is_the_fastest_speed_kept_within_delta_with_every_slower_one():
    table = _table()
    # 90 deg, mu 1, R 4: dev = speed / 4, so within 0.5 m up to 2.0 m/s; R 1: up to 0.5 m/s.
    got = table.max_speed_mps(
        np.radians([90.0, 90.0]), np.array([1.0, 1.0]), np.array([4.0, 1.0]), 0.5
    )
    assert got.tolist() == [2.0, 0.5]


def test_between_grid_points_the_least_label_around_the_query_answers():
    table = _table()
    corners = [
        table.max_speed_mps(np.radians([t]), np.array([m]), np.array([r]), d)[0]
        for t in (30.0, 90.0) for m in (0.1, 1.0) for r in (1.0, 4.0) for d in (0.5, 2.0)
    ]  # fmt: skip
    between = table.max_speed_mps(np.radians([60.0]), np.array([0.3]), np.array([2.0]), 1.0)[0]
    assert between == min(corners)
    # Easier than the grid's easiest corner: its row stands (more grip, a wider bend, more room).
    easy = table.max_speed_mps(np.radians([90.0]), np.array([1.4]), np.array([20.0]), 4.0)[0]
    assert easy == table.max_speed_mps(np.radians([90.0]), np.array([1.0]), np.array([4.0]), 2.0)[0]


@pytest.mark.parametrize(
    ("turn_deg", "mu", "radius", "delta"),
    [(120.0, 1.0, 4.0, 2.0), (90.0, 0.05, 4.0, 2.0), (90.0, 1.0, 0.5, 2.0), (90.0, 1.0, 4.0, 0.3),
     (math.nan, 1.0, 4.0, 2.0)],
)  # fmt: skip
def test_outside_what_the_trials_drove_the_table_says_nothing(turn_deg, mu, radius, delta):
    got = _table().max_speed_mps(np.radians([turn_deg]), np.array([mu]), np.array([radius]), delta)
    assert math.isnan(got[0])


def test_the_file_round_trips_and_an_edited_one_is_refused(tmp_path):
    table = _table()
    table.save(tmp_path)
    again = load_arc_table(tmp_path)
    assert again is not None and np.array_equal(again.speed_mps, table.speed_mps)
    assert load_arc_table(tmp_path / "none") is None
    raw = json.loads((tmp_path / ARC_FILE).read_text())
    raw["max_safe_speed_mps"][0][0][0][0] = 9.0
    (tmp_path / ARC_FILE).write_text(json.dumps(raw))
    with pytest.raises(ArcTableError, match="checksum"):
        load_arc_table(tmp_path)


def test_an_incomplete_grid_is_refused():
    labels = arc_labels([_row(30.0, 1.0, 1.0, 1.0, 0.1), _row(90.0, 0.1, 4.0, 1.0, 0.1)], (0.5,))
    with pytest.raises(ArcTableError, match="not every"):
        ArcTable.from_labels(labels, {})
    assert isinstance(labels, pa.Table)


def test_the_shipped_table_is_the_seed_arc_sweeps_and_the_models_answer_from_it():
    models = LearnedSpeedModels.load()
    assert models.arcs is not None
    assert models.arcs.metadata["source_provenance_hash"] == "4c87901b57f14097"
    # A 90 deg bend of 4 m on mu 0.05 within 0.5 m: the trials kept it at 1.4 m/s.
    got = models.arc_max_speed_many(np.radians([90.0]), np.array([0.05]), np.array([4.0]), 0.5)
    assert got[0] == pytest.approx(1.4)


@pytest.mark.parametrize("delta", [0.3, 0.55, 1.0, 2.4, 5.0])
def test_a_prepared_query_answers_as_the_table_does_bit_for_bit(delta):
    table = LearnedSpeedModels.load().arcs
    assert table is not None
    rng = np.random.default_rng(11)
    n = 4000
    turn = rng.uniform(-0.2, 3.5, n)
    mu = np.exp(rng.uniform(np.log(0.001), np.log(2.0), n))
    radius = rng.uniform(0.0, 12.0, n)
    mu[::97], radius[::89] = np.nan, np.inf  # outside the grid too
    idx = np.flatnonzero(rng.random(n) < 0.7)
    answer = table.prepared(mu, radius, delta)
    want = table.max_speed_mps(turn[idx], mu[idx], radius[idx], delta)
    np.testing.assert_array_equal(answer(turn[idx], idx), want)
    one_mu = table.prepared(0.05, radius, delta)  # one mu for every point
    want = table.max_speed_mps(turn[idx], 0.05, radius[idx], delta)
    np.testing.assert_array_equal(one_mu(turn[idx], idx), want)


def test_a_prepared_query_caps_and_leaves_no_bend_unanswered():
    table = LearnedSpeedModels.load().arcs
    assert table is not None
    rng = np.random.default_rng(12)
    n = 2000
    turn = rng.uniform(-0.2, 3.5, n)
    turn[::7], turn[::11], turn[::13] = 0.0, np.nan, np.inf
    mu = np.exp(rng.uniform(np.log(0.001), np.log(2.0), n))
    radius = rng.uniform(0.0, 12.0, n)
    want = np.minimum(table.max_speed_mps(turn, mu, radius, 0.8), 1.2)
    idx = np.arange(n)
    np.testing.assert_array_equal(table.prepared(mu, radius, 0.8, 1.2)(turn, idx), want)
    bends = table.prepared(mu, radius, 0.8, 1.2, bends_only=True)(turn, idx)
    np.testing.assert_array_equal(bends, np.where(turn <= 0.0, np.nan, want))
