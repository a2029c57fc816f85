"""One trial as one row of a sweep table: running it, the table's columns, and counting the
rows that failed.

A row is the trial's inputs (its kind's input columns), its seed where the kind has one, its
metric columns and `error` ("" unless the trial raised; a trial that raises becomes a row of
the kind's failure metrics, so one bad trial never ends a sweep).
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any

import pyarrow as pa

from terrain_speed.data.provenance import SWEEP_LOOP, trial_seed
from terrain_speed.trials.kind import Grid
from terrain_speed.trials.registry import KINDS


def run_one(kind: str, inputs: dict[str, Any], grid: Grid) -> dict[str, Any]:
    """Runs one trial and returns its row; a trial that raises becomes an error row."""
    trial_kind = KINDS[kind]
    row: dict[str, Any] = dict(inputs)
    if trial_kind.seeded:
        row["seed"] = trial_seed(kind, inputs)
    t0 = time.perf_counter()
    try:
        row.update(trial_kind.run_row(inputs, grid, SWEEP_LOOP))
        row["error"] = ""
    except Exception as err:  # a trial that raises must not end the sweep
        row.update(trial_kind.failed())
        row["wall_time_s"] = time.perf_counter() - t0
        row["error"] = f"{type(err).__name__}: {err}"[:2000] or type(err).__name__
    return row


def run_batch(kind: str, batch: list[dict[str, Any]], grid: Grid) -> list[dict[str, Any]]:
    """Returns the rows of a batch of trials, run one after another."""
    return [run_one(kind, inputs, grid) for inputs in batch]


def _arrow_type(value: Any) -> pa.DataType:
    """Returns the column type of a metric, from the value a failed trial records."""
    if isinstance(value, bool):
        return pa.bool_()
    if isinstance(value, int):
        return pa.int64()
    if isinstance(value, float):
        return pa.float64()
    return pa.string()


def column_types(kind: str) -> pa.Schema:
    """Returns the Arrow schema of a sweep table (fixed, so error rows and chunks agree)."""
    trial_kind = KINDS[kind]
    cols = [(c, pa.float64()) for c in trial_kind.input_columns]
    if trial_kind.seeded:
        cols.append(("seed", pa.int64()))
    metrics = {**trial_kind.failed(), "wall_time_s": 0.0}  # timing, if the kind's lacks it
    cols += [(key, _arrow_type(value)) for key, value in metrics.items()]
    cols.append(("error", pa.string()))
    return pa.schema(cols)


def is_failure(kind: str, row: dict[str, Any]) -> bool:
    """Returns whether a finished row failed (raised, or its outcome column is False)."""
    return bool(row["error"]) or not row[KINDS[kind].outcome_column]


def failure_counts(kind: str, rows: Iterable[dict[str, Any]]) -> dict[str, int]:
    """Counts failed trials by cause (a trial counts once, under its first cause)."""
    trial_kind = KINDS[kind]
    counts = dict.fromkeys(trial_kind.failure_causes, 0)
    for r in rows:
        cause = "error" if r["error"] else trial_kind.failure_cause(r)
        if cause is not None:
            counts[cause] += 1
    return counts
