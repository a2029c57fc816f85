"""Data collection at scale: running a trial grid into a resumable Parquet sweep.

A sweep runs every trial of a grid (section V-B-1: 600 flat turns; V-C-1: 2880 ramps; plus
stopping distances for Table I) and writes one row per trial to `DIR/<kind>.parquet`.
Completed rows go to `DIR/.partial/<kind>/chunk-XXXX.parquet` as the sweep runs (each written
atomically), so a sweep killed at any moment resumes with the same command, redoing no
finished trial. Every trial is deterministic (MuJoCo is); results do not depend on the
executor or the number of workers.

The grids are in `grids`, the store in `store`, provenance in `provenance`, one trial's row
in `rows` and the executors in `executors`; this module re-exports the names the sweep's
callers import from it.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import mujoco
import pyarrow as pa

import terrain_speed
from terrain_speed.data.executors import local_results, ray_results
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
from terrain_speed.data.provenance import (
    SWEEP_LOOP,
    provenance,
    provenance_hash,
    trial_key,
    trial_seed,
)
from terrain_speed.data.rows import column_types, failure_counts, is_failure, run_one
from terrain_speed.data.store import StoreError, load_sweep, read_table, write_table
from terrain_speed.trials.kind import Grid
from terrain_speed.trials.registry import KINDS as TRIAL_KINDS

__all__ = [
    "KINDS",
    "MODEL_KINDS",
    "PRESETS",
    "SWEEP_LOOP",
    "GridError",
    "StoreError",
    "SweepSettings",
    "SweepSummary",
    "failure_counts",
    "grid_dict",
    "load_grid",
    "load_sweep",
    "parse_grid",
    "preset_path",
    "provenance",
    "provenance_hash",
    "read_table",
    "run_one",
    "run_sweep",
    "trial_key",
    "trial_seed",
    "write_table",
]

Rows = list[dict[str, Any]]


@dataclasses.dataclass(frozen=True)
class SweepSettings:
    """How a sweep runs (none of these change its results)."""

    workers: int = max(1, os.cpu_count() or 1)
    executor: str = "local"  # "local" (process pool) or "ray"
    ray_address: str | None = None  # None: start a local Ray instance
    chunk_trials: int = 200  # write a chunk after this many new rows ...
    chunk_interval_s: float = 10.0  # ... or after this long, whichever comes first
    batch_trials: int = 4  # trials per task handed to a worker
    progress: bool | None = None  # None: a progress bar when stderr is a terminal


@dataclasses.dataclass
class SweepSummary:
    """What a sweep did."""

    kind: str
    path: Path
    provenance_hash: str
    trials: int  # in the grid
    ran: int  # run by this invocation
    skipped: int  # already done (resumed from chunks, or the final file was up to date)
    failures: dict[str, int]  # by kind, over the whole table
    wall_time_s: float
    sim_time_s: float  # simulated seconds of the trials run now
    interrupted: bool = False

    @property
    def trials_per_s(self) -> float:
        """Returns trials run now per wall second."""
        return self.ran / self.wall_time_s if self.wall_time_s > 0 else 0.0

    @property
    def sim_speedup(self) -> float:
        """Returns simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else 0.0


class _Chunks:
    """The resumable part of a sweep: completed rows in DIR/.partial/<kind>/chunk-*.parquet."""

    def __init__(self, directory: Path, kind: str, meta: dict[str, Any], schema: pa.Schema):
        self.dir = directory / ".partial" / kind
        self.kind, self.meta, self.schema = kind, meta, schema
        self.pending: Rows = []
        self.last_flush = time.monotonic()

    def load(self) -> Rows:
        """Returns the rows of every completed chunk of this same sweep."""
        rows: Rows = []
        if not self.dir.exists():
            return rows
        for tmp in self.dir.glob(".*.tmp"):  # a write cut short: its rows were never counted
            tmp.unlink(missing_ok=True)
        for chunk in sorted(self.dir.glob("chunk-*.parquet")):
            table, meta = read_table(chunk)
            if meta.get("provenance_hash") != self.meta["provenance_hash"]:
                raise StoreError(
                    f"{self.dir}: (partial sweep): from a different grid or settings "
                    f"(provenance {meta.get('provenance_hash')} != "
                    f"{self.meta['provenance_hash']}); delete it or use another --out"
                )
            rows.extend(table.to_pylist())
        return rows

    def add(self, rows: Rows, settings: SweepSettings) -> None:
        """Buffers rows and writes a chunk when enough rows or time have accumulated."""
        self.pending.extend(rows)
        due = time.monotonic() - self.last_flush >= settings.chunk_interval_s
        if len(self.pending) >= settings.chunk_trials or (due and self.pending):
            self.flush()

    def flush(self) -> None:
        """Writes the buffered rows as one chunk (atomically)."""
        self.last_flush = time.monotonic()
        if not self.pending:
            return
        existing = sorted(self.dir.glob("chunk-*.parquet"))
        index = int(existing[-1].stem.split("-")[1]) + 1 if existing else 0
        table = pa.Table.from_pylist(self.pending, schema=self.schema)
        write_table(self.dir / f"chunk-{index:04d}.parquet", table, self.meta)
        self.pending = []

    def clean(self) -> None:
        """Removes the partial state once the final table is written."""
        for f in self.dir.glob("*"):
            f.unlink(missing_ok=True)
        self.dir.rmdir()
        with_parent = self.dir.parent
        if with_parent.exists() and not any(with_parent.iterdir()):
            with_parent.rmdir()


def _progress(enabled: bool) -> Any:
    """Returns a rich progress bar on stderr (disabled: it draws nothing)."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[failed]} failed"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
    )


def _check_settings(settings: SweepSettings) -> None:
    if settings.executor not in ("local", "ray"):
        raise GridError(f"--executor: {settings.executor!r} is not one of local, ray")
    if settings.workers < 1:
        raise GridError(f"--workers: {settings.workers} must be at least 1")


def _sweep_meta(kind: str, grid: Grid) -> dict[str, Any]:
    """Returns the metadata every chunk and the final table of a sweep carry."""
    prov = provenance(kind, grid)
    return {
        "kind": kind,
        "grid": grid_dict(grid),
        "vehicle_params": prov["vehicle"],
        "vehicle_hash": prov["vehicle_hash"],
        "provenance": prov,
        "provenance_hash": provenance_hash(kind, grid),
        "package_version": terrain_speed.__version__,
        "mujoco_version": mujoco.__version__,
    }


def _final_rows(final: Path, phash: str) -> Rows | None:
    """Returns the rows of the final table if it holds this same sweep (else None)."""
    if not final.exists():
        return None
    try:
        table, old = read_table(final)
    except StoreError:
        return None
    return table.to_pylist() if old.get("provenance_hash") == phash else None


def _results(
    kind: str, todo: Sequence[dict[str, Any]], grid: Grid, settings: SweepSettings
) -> Iterator[Rows]:
    """Returns the executor's row batches for the trials to do."""
    if settings.executor == "ray":
        return ray_results(
            kind, todo, grid, settings.workers, settings.batch_trials, settings.ray_address
        )
    return local_results(kind, todo, grid, settings.workers, settings.batch_trials)


def _collect(
    kind: str,
    results: Iterator[Rows],
    chunks: _Chunks,
    settings: SweepSettings,
    done: int,
    total: int,
) -> tuple[Rows, bool]:
    """Saves and counts the rows as batches arrive; returns (new rows, interrupted by Ctrl-C)."""
    enabled = sys.stderr.isatty() if settings.progress is None else settings.progress
    new_rows: Rows = []
    interrupted = False
    with _progress(enabled) as bar:
        task = bar.add_task(kind, total=total, completed=done, failed=0)
        failed = 0
        try:
            for rows in results:
                new_rows.extend(rows)
                chunks.add(rows, settings)
                failed += sum(1 for r in rows if is_failure(kind, r))
                bar.update(task, advance=len(rows), failed=failed)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            close = getattr(results, "close", None)
            if close is not None:
                close()  # stops the pool or Ray before the last chunk is saved
            chunks.flush()
    return new_rows, interrupted


def _write_final(
    final: Path, kind: str, rows: Rows, order: dict[tuple[float, ...], int], meta: dict[str, Any]
) -> None:
    """Writes the final table, rows in grid order, with the sweep's metadata."""
    missing = len(order) - len(rows)
    if missing:  # cannot happen unless an executor dropped results; never write a gap
        raise StoreError(f"{final.parent}: {kind}: {missing} trials missing after the sweep")
    rows_sorted = sorted(rows, key=lambda r: order[trial_key(kind, r)])
    table = pa.Table.from_pylist(rows_sorted, schema=column_types(kind))
    write_table(final, table, meta)


def run_sweep(
    kind: str,
    grid: Grid,
    out_dir: Path,
    settings: SweepSettings | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> SweepSummary:
    """Runs every trial of `grid` not done yet and writes `out_dir/<kind>.parquet`.

    `on_start(todo, skipped)` is called once the resumable state is loaded. On Ctrl-C the
    completed rows are saved and the summary comes back with `interrupted` set.
    """
    settings = settings or SweepSettings()
    _check_settings(settings)
    out_dir, t_start = Path(out_dir), time.perf_counter()
    final, meta = out_dir / f"{kind}.parquet", _sweep_meta(kind, grid)
    phash, all_inputs = meta["provenance_hash"], grid.trials()
    order = {trial_key(kind, t): i for i, t in enumerate(all_inputs)}
    summary = functools.partial(SweepSummary, kind, final, phash, len(all_inputs))
    if (up_to_date := _final_rows(final, phash)) is not None:
        if on_start:
            on_start(0, len(up_to_date))
        wall = time.perf_counter() - t_start
        return summary(0, len(up_to_date), failure_counts(kind, up_to_date), wall, 0.0)

    chunks = _Chunks(out_dir, kind, meta, column_types(kind))
    done_rows = {trial_key(kind, r): r for r in chunks.load()}
    done_rows = {k: r for k, r in done_rows.items() if k in order}
    todo = [t for t in all_inputs if trial_key(kind, t) not in done_rows]
    skipped = len(done_rows)
    if on_start:
        on_start(len(todo), skipped)
    t_run = time.perf_counter()
    results = _results(kind, todo, grid, settings)
    new_rows, interrupted = _collect(kind, results, chunks, settings, skipped, len(all_inputs))
    wall = time.perf_counter() - t_run
    sim_key = TRIAL_KINDS[kind].sim_time_column
    sim_time = sum(float(r[sim_key]) for r in new_rows if r[sim_key] == r[sim_key])
    done_rows |= {trial_key(kind, r): r for r in new_rows}
    if not interrupted:
        meta["summary"] = {
            "ran": len(new_rows),
            "skipped": skipped,
            "wall_time_s": round(wall, 3),
            "workers": settings.workers,
            "executor": settings.executor,
        }
        _write_final(final, kind, list(done_rows.values()), order, meta)
        chunks.clean()
    failures = failure_counts(kind, done_rows.values())
    return summary(len(new_rows), skipped, failures, wall, sim_time, interrupted)
