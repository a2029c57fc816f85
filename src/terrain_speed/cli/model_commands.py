"""Commands over the speed models: train, evaluate, export.

JAX is imported only inside `train` and `evaluate` (evaluate retrains for cross-validation), so
every other command starts without it.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from terrain_speed.cli._app import InputError, app, print_json, user_errors
from terrain_speed.data.store import StoreError
from terrain_speed.learning.model_files import ModelFileError
from terrain_speed.learning.training_data import TrainingError


@contextmanager
def _model_errors() -> Iterator[None]:
    """Turns model-file, label and store errors into the CLI's error contract."""
    with user_errors():
        try:
            yield
        except (ModelFileError, TrainingError, StoreError) as err:
            raise InputError(err.problems) from None


@app.command()
def train(
    labels_dir: Path = typer.Argument(
        ..., help="Labels directory (flat_labels.parquet, ramp_labels.parquet, lookahead.json)."
    ),
    out: Path = typer.Option(..., "--out", help="Models directory to write."),
    seed: int = typer.Option(0, "--seed", help="Seed of the initial weights and training noise."),
    steps: int = typer.Option(4000, "--steps", help="Full-batch Adam steps per network."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Train the six speed networks (sections V-B-2, V-C-2, V-C-3, + uphill max, flat feasible)."""
    with _model_errors():
        from terrain_speed.learning.train import TrainSettings, train_all

        t0 = time.perf_counter()
        if steps < 1:
            raise InputError(f"--steps: {steps} must be >= 1")
        trained = train_all(labels_dir, out, TrainSettings(seed=seed, steps=steps))
        wall_s = time.perf_counter() - t0
    summary = {
        "models_dir": str(out),
        "wall_s": round(wall_s, 2),
        "networks": {
            n: {"wall_s": round(t.wall_s, 2), **t.metadata["metrics"]} for n, t in trained.items()
        },
    }
    if json_out:
        print_json(summary)
        return
    table = Table(title=f"trained {len(trained)} networks into {out} in {wall_s:.1f} s")
    table.add_column("network")
    table.add_column("rows")
    table.add_column("wall s")
    table.add_column("metrics")
    for n, t in trained.items():
        m = dict(t.metadata["metrics"])
        rows = m.pop("rows")
        table.add_row(n, str(rows), f"{t.wall_s:.1f}", ", ".join(f"{k}={v}" for k, v in m.items()))
    Console().print(table)


@app.command()
def evaluate(
    models_dir: Path = typer.Argument(..., help="Models directory (as written by train)."),
    labels_dir: Path = typer.Argument(..., help="Labels directory to evaluate against."),
    out: Path = typer.Option(
        Path("out/evaluate"), "--out", help="Where to write evaluation.json and the figures."
    ),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Unsafe shares before/after the 2-sigma adjustment, traversability errors and CV, Fig. 7/8."""
    with _model_errors():
        from terrain_speed.learning.evaluate import evaluate as run_evaluation

        report = run_evaluation(models_dir, labels_dir, out)
    if json_out:
        print_json(report)
        return
    table = Table(title=f"evaluation of {models_dir} on {labels_dir}", show_header=False)
    for key, value in report.items():
        if key != "figures":
            table.add_row(key, str(value))
    Console().print(table)
    print(f"wrote {out}/evaluation.json and {len(report.get('figures', []))} figures")


@app.command("export")
def export_models(
    models_dir: Path = typer.Argument(..., help="Models directory (as written by train)."),
    out: Path = typer.Option(..., "--out", help="Directory to write the exported files into."),
    fmt: str = typer.Option("onnx", "--format", help="Export format: onnx."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Export every network as ONNX (scaling, MLP, output transform, metadata); docs/deploy.md."""
    with _model_errors():
        from terrain_speed.learning.onnx_export import FORMATS, export_onnx

        if fmt not in FORMATS:
            raise InputError(f"--format: {fmt!r} is unknown; choose one of: {', '.join(FORMATS)}")
        t0 = time.perf_counter()
        written = export_onnx(models_dir, out)
        wall_s = time.perf_counter() - t0
    if json_out:
        print_json(
            {
                "out": str(out),
                "wall_s": round(wall_s, 3),
                "files": [
                    {"path": str(f.path), "kind": f.kind, "bytes": f.size_bytes, "sha256": f.sha256}
                    for f in written
                ],
            }
        )
        return
    for f in written:
        print(f"wrote {f.path} ({f.kind}, {f.size_bytes} bytes)")
