"""The descent fast bands: labels from ramp trials, the table's corners, its file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from terrain_speed.data.labels import descent_band_labels
from terrain_speed.learning.descent_bands import (
    DESCENT_FILE,
    DescentBands,
    DescentBandsError,
    load_descent_bands,
)
from terrain_speed.learning.speed_models import LearnedSpeedModels

SPEEDS = [0.5, 1.0, 1.5, 2.0]


def _rows(outcomes):  # type: ignore[no-untyped-def]
    """Returns trial rows from {(length, angle, mu): "SFSS"} (one letter per SPEEDS)."""
    return [
        {"length_m": L, "angle_rad": a, "mu": m, "speed_mps": v, "success": ch == "S"}
        for (L, a, m), word in outcomes.items()
        for v, ch in zip(SPEEDS, word, strict=True)
    ]


def test_the_fast_band_starts_where_the_cell_and_its_harder_neighbours_all_cross():
    outcomes = {
        (0.3, -0.8, 0.5): "SFSS",  # crosses slow and fast
        (0.5, -0.8, 0.5): "SFFS",  # its longer neighbour: fast from 2.0 only
        (0.3, -0.9, 0.5): "FSSS",  # its steeper one
        (0.5, -0.9, 0.5): "FFSS",  # both
        (0.3, -0.8, 1.0): "SSSF",  # failed at the fastest speed: no fast band
        (0.3, 0.8, 0.5): "FFFF",  # a climb: not labelled
    }
    got = descent_band_labels(_rows(outcomes)).to_pydict()
    cells = zip(got["length_m"], got["angle_rad"], got["mu"], strict=True)
    fast = dict(zip(cells, got["fast_min_speed_mps"], strict=True))
    assert len(fast) == 5
    assert fast[(0.3, -0.8, 0.5)] == 2.0  # the longer neighbour fails at 1.5
    assert fast[(0.3, -0.9, 0.5)] == 1.5  # no steeper grid angle: itself and the longer one
    assert fast[(0.5, -0.9, 0.5)] == 1.5 and fast[(0.5, -0.8, 0.5)] == 2.0
    assert math.isnan(fast[(0.3, -0.8, 1.0)])


def _table() -> DescentBands:
    axes = (np.array([0.2, 0.5]), np.array([0.5, 0.9]), np.array([0.1, 1.0]))
    fast = np.array([[[1.0, 0.8], [1.6, 1.4]], [[1.2, 1.1], [np.nan, 1.9]]])
    return DescentBands(axes, fast, {"source": "test"})


def test_a_query_takes_the_highest_corner_and_nothing_past_the_harder_side():
    t = _table()
    assert t.fast_min_speed_mps(0.2, -0.5, 0.1) == 1.0  # on a grid point
    assert t.fast_min_speed_mps(0.3, -0.7, 1.0) == 1.9  # between: the highest of 4 corners
    assert t.fast_min_speed_mps(0.1, -0.3, 2.0) == 0.8  # the easier side clamps to the edge
    assert math.isnan(t.fast_min_speed_mps(0.3, -0.7, 0.5))  # a corner has no fast band
    for query in ((0.6, -0.5, 1.0), (0.2, -1.0, 1.0), (0.2, -0.5, 0.05), (math.nan, -0.5, 1.0)):
        assert math.isnan(t.fast_min_speed_mps(*query))  # longer, steeper, more slippery


def test_the_file_round_trips_and_refuses_an_edit(tmp_path):
    t = _table()
    path = t.save(tmp_path)
    back = load_descent_bands(tmp_path)
    assert back is not None
    np.testing.assert_array_equal(back.fast_min_mps, t.fast_min_mps)
    raw = json.loads(path.read_text())
    raw["fast_min_speed_mps"][0] = 0.1
    path.write_text(json.dumps(raw))
    with pytest.raises(DescentBandsError, match="sha256: checksum mismatch"):
        load_descent_bands(tmp_path)
    assert load_descent_bands(tmp_path / "none") is None


def test_the_shipped_table_is_the_seed_ramp_trials():
    models = LearnedSpeedModels.load()
    assert models.descents is not None
    sources = {s["kind"]: s["source_provenance_hash"] for s in models.descents.metadata["sources"]}
    assert sources == {"ramp": "a42e7addd474067b", "descent": "88f23e3fcf9c9a77"}
    assert (models.descents.axes[2] == [0.05, 0.09, 0.2, 0.5, 1.0]).all()
    assert {0.4, 0.6, 0.7, 0.8} <= set(models.descents.axes[0].tolist())
    # 0.5 m at -0.7 rad on mu 0.5 crossed at 0.1-0.6 and 1.4-2.0 m/s, 0.6 m at -0.8 rad
    # (its next longer and steeper neighbour) from 1.6 m/s.
    assert models.descent_fast_min_speed(0.5, -0.7, 0.5) == 1.6
    assert DESCENT_FILE == "descent_bands.json"
