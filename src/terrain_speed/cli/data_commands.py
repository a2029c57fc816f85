"""Commands over the data sets: sweep, labels, plot-labels."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from terrain_speed.cli._app import InputError, app, fail, user_errors
from terrain_speed.data.grids import KINDS, GridError, load_grid
from terrain_speed.data.store import StoreError
from terrain_speed.data.sweep import SweepSettings, SweepSummary, run_sweep

EXIT_INTERRUPTED = 130  # the shell's code for a command ended by Ctrl-C


@contextlib.contextmanager
def _data_errors() -> Iterator[None]:
    """Adds the data layer's errors to the CLI's error contract."""
    with user_errors():
        try:
            yield
        except (GridError, StoreError) as err:
            fail(err.problems)


def _print_summary(s: SweepSummary) -> None:
    fails = ", ".join(f"{k} {v}" for k, v in s.failures.items())
    print(f"{s.kind}: {s.trials} trials in the grid; ran {s.ran}, skipped {s.skipped} already done")
    print(f"  failures: {sum(s.failures.values())} ({fails})")
    print(
        f"  wall time {s.wall_time_s:.1f} s, {s.trials_per_s:.1f} trials/s, "
        f"{s.sim_speedup:.0f} simulated s per wall s"
    )
    print(f"  provenance {s.provenance_hash} -> {s.path}")


@app.command()
def sweep(
    kind: str = typer.Argument(..., help=f"Which sweep: {', '.join(KINDS)}."),
    out: Path = typer.Option(..., "--out", help="Data directory (DIR/<kind>.parquet)."),
    preset: str | None = typer.Option(
        None, help="Grid preset: seed (the shipped models'), paper (the paper's grids) or quick."
    ),
    grid: Path | None = typer.Option(None, "--grid", help="Grid YAML file (see docs/data.md)."),
    workers: int = typer.Option(SweepSettings.workers, help="Worker processes (default: cores)."),
    executor: str = typer.Option("local", help="local (process pool) or ray."),
    ray_address: str | None = typer.Option(None, help="Ray cluster address (default: local)."),
    chunk_trials: int = typer.Option(
        SweepSettings.chunk_trials, help="Save completed rows after this many trials."
    ),
    chunk_interval_s: float = typer.Option(
        SweepSettings.chunk_interval_s, help="... or after this many seconds."
    ),
) -> None:
    """Run a trial grid (resumable: rerun the same command after a kill)."""
    with _data_errors():
        if kind not in KINDS:
            raise InputError(f"KIND: {kind!r} is not one of {', '.join(KINDS)}")
        if chunk_trials < 1 or not chunk_interval_s > 0:
            raise InputError("--chunk-trials and --chunk-interval-s must be positive")
        g = load_grid(kind, preset=preset, path=grid)
        settings = SweepSettings(
            workers=workers,
            executor=executor,
            ray_address=ray_address,
            chunk_trials=chunk_trials,
            chunk_interval_s=chunk_interval_s,
        )

        def started(todo: int, skipped: int) -> None:
            print(f"{kind}: {todo} trials to run, skipped {skipped} already done", flush=True)

        summary = run_sweep(kind, g, out, settings, on_start=started)
    if summary.interrupted:
        print(
            f"interrupted: {summary.skipped + summary.ran} of {summary.trials} trials saved "
            f"under {out}/.partial/{kind}; rerun the same command to resume",
            file=sys.stderr,
        )
        raise typer.Exit(EXIT_INTERRUPTED)
    _print_summary(summary)


@app.command()
def labels(
    directory: Path = typer.Argument(..., help="Data directory holding the sweeps."),
    out: Path | None = typer.Option(None, "--out", help="Where to write (default DIR/labels)."),
) -> None:
    """Derive training labels: max safe speeds per delta, ramp bands, look-ahead table."""
    from terrain_speed.data.labels import write_labels

    with _data_errors():
        written = write_labels(directory, out or directory / "labels")
    console = Console()
    for path in written.files:
        console.print(f"wrote {path}")
    if written.lookahead is not None:
        table = Table(title="Look-ahead distance by mu (cf. the paper's Table I)")
        for col in ("mu bin", "stopping from top speed at bin's lowest mu", "look-ahead", "paper"):
            table.add_column(col)
        for b in written.lookahead["bins"]:
            hi = "" if b["mu_max"] is None else f" < {b['mu_max']:g}"
            lo = f"{b['mu_min']:g} <= mu" if b["mu_min"] > 0 else "mu"
            table.add_row(
                f"{lo}{hi}",
                f"{b['stopping_distance_m']:.2f} m at mu={b['at_mu']:g}",
                f"{b['lookahead_m']:g} m",
                f"{b['paper_lookahead_m']:g} m",
            )
        console.print(table)
        console.print(f"rule: {written.lookahead['rule']}")


@app.command("plot-labels")
def plot_labels(
    directory: Path = typer.Argument(..., help="Data directory holding the sweeps."),
    out: Path = typer.Option(..., "--out", help="Folder for the figures."),
) -> None:
    """Figures: max safe speed vs turn angle (paper Fig. 4) and the ramp outcome map."""
    from terrain_speed.data.label_figures import plot_all

    with _data_errors():
        paths = plot_all(directory, out)
    for p in paths:
        print(f"wrote {p}")
