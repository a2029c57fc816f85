"""Commands over the planner: run (one course, one planner) and demo (the whole pipeline)."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from terrain_speed.cli._app import InputError, app, print_json, user_errors
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course, load_course
from terrain_speed.world.course_schema import MU_MAX, MU_MIN

if TYPE_CHECKING:
    from terrain_speed.control.controller import Controller
    from terrain_speed.planning import PlannerParams
    from terrain_speed.sim.loop import RunResult
    from terrain_speed.studies.case_study import Cell
    from terrain_speed.studies.faults import Fault

_VEHICLE = VehicleParams()
PLANNER_NAMES = ("adaptive", "constant", "curvature")


def load_models(models_dir: Path | None) -> SpeedModels:
    """Returns the learned speed models of a directory (default: the packaged set)."""
    from terrain_speed.learning.speed_models import LearnedSpeedModels

    return LearnedSpeedModels.load(models_dir)


def _check(problems: list[str], flag: str, value: float, lo: float, hi: float) -> None:
    if not (math.isfinite(value) and lo <= value <= hi):
        problems.append(f"{flag}: {value} is outside [{lo}, {hi}]")


@app.command()
def run(
    course_file: Path = typer.Argument(..., metavar="COURSE", help="Course YAML file."),
    planner: str = typer.Option("adaptive", help="adaptive | constant | curvature."),
    speed: float | None = typer.Option(None, help="Constant speed, m/s (--planner constant)."),
    mu: float | None = typer.Option(None, help="Override every surface's friction."),
    delta: float | None = typer.Option(None, help="Override the allowed deviation, m."),
    models: Path | None = typer.Option(None, help="Models directory (default: packaged set)."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Path | None = typer.Option(
        None, help="Write the track coloured by speed and the speed by bound (PNG)."
    ),
    fault: list[str] = typer.Option([], help="Inject a fault, KIND=LEVEL (repeatable)."),
    seed: int = typer.Option(0, help="Seed of the injected faults' noise."),
    param: list[str] = typer.Option(
        [], "--param", help="adaptive: NAME=VALUE planner setting, repeatable (ablations)."
    ),
    video: Path | None = typer.Option(
        None, help="Write a video of the run (MP4): chase camera, ground by mu, overlay."
    ),
    log: Path | None = typer.Option(
        None, "--log", help="Write the run as an MCAP log of ROS 2 messages (docs/logs.md)."
    ),
) -> None:
    """Drive a course with a planner (paper section VI) and report the outcome."""
    from terrain_speed.studies.run_summary import run_summary

    with user_errors():
        faults, params = _run_settings(planner, speed, mu, delta, plot, fault, param)
        _check_log(log)
        course: Course = load_course(course_file)
        if mu is not None or delta is not None:
            course = course.with_overrides(friction=mu, deviation_m=delta)
        controller = _controller(planner, speed, models, params)
        if video is not None:
            _check_video(video)
        result = _drive(course, controller, faults, seed)
    out = run_summary(course, planner, speed, faults, result)
    if video is not None:
        from terrain_speed.reporting.video import write_video

        with user_errors():
            write_video(video, course, result, f"{planner} on {course.name}, mu={out['mu']:g}")
    if plot is not None:
        from terrain_speed.reporting.run_figure import save_run_figure

        save_run_figure(plot, course, result, f"{planner} on {course.name}, mu={out['mu']:g}")
    if log is not None:
        _write_log(log, course, result, f"{planner} on {course.name}, mu={out['mu']:g}")
    if json_out:
        print_json(out)
        return
    for key, value in out.items():
        print(f"{key:>20}: {value}")


def _check_video(video: Path) -> None:
    """Raises InputError unless `video` names an .mp4 and offscreen rendering works here
    (checked before the run, not after it)."""
    from terrain_speed.reporting.video import check_rendering

    if video.suffix.lower() != ".mp4":
        raise InputError(f"--video: {video} must end in .mp4")
    check_rendering()


def _check_log(log: Path | None) -> None:
    """Raises InputError if `--log` cannot take a log (suffix, folder)."""
    if log is not None:
        from terrain_speed.reporting.ros_log import log_path_problems

        problems = log_path_problems(log, "--log")
        if problems:
            raise InputError(problems)


def _write_log(log: Path, course: Course, result: RunResult, title: str) -> None:
    """Writes the run's MCAP log, or fails with one line if the file cannot be written."""
    from terrain_speed.reporting.ros_log import foxglove_layout_path, write_run_log

    with user_errors():
        try:
            written = write_run_log(log, course, result, title=title)
        except OSError as err:
            raise InputError(f"{log}: --log: cannot write ({err.strerror})") from None
    n = sum(written.messages.values())
    print(
        f"wrote {log}: {n} messages, {written.size_bytes / 1e6:.2f} MB in {written.write_s:.2f} s "
        f"(Foxglove layout: {foxglove_layout_path()})",
        file=sys.stderr,
    )


def _run_settings(
    planner: str,
    speed: float | None,
    mu: float | None,
    delta: float | None,
    plot: Path | None,
    fault: list[str],
    param: list[str],
) -> tuple[list[Fault], PlannerParams]:
    """Returns the faults and planner settings `run` was given, or raises InputError with
    one line per bad flag."""
    from terrain_speed.planning import PlannerParams, params_with

    problems: list[str] = []
    if planner not in PLANNER_NAMES:
        problems.append(f"--planner: {planner!r} is not one of {', '.join(PLANNER_NAMES)}")
    if planner == "constant" and speed is None:
        problems.append("--speed: required with --planner constant")
    if speed is not None:
        if planner != "constant":
            problems.append("--speed: only with --planner constant")
        _check(problems, "--speed", speed, 0.01, _VEHICLE.top_speed_mps)
    if mu is not None:
        _check(problems, "--mu", mu, MU_MIN, MU_MAX)
    if delta is not None:
        _check(problems, "--delta", delta, 0.01, 20.0)
    if plot is not None and plot.suffix.lower() != ".png":
        problems.append(f"--plot: {plot} must end in .png")
    faults = _parse_faults(fault, problems)
    params = PlannerParams()
    if param and planner != "adaptive":
        problems.append("--param: only with --planner adaptive")
    elif param:
        try:
            params = params_with(param)
        except ValueError as err:
            problems.append(f"--param: {err}")
    if problems:
        raise InputError(problems)
    return faults, params


def _controller(
    planner: str, speed: float | None, models: Path | None, params: PlannerParams
) -> Controller:
    """Returns the controller `run` drives: a planner name with its settings."""
    from terrain_speed.control.baselines import ConstantSpeed, CurvatureRegulated
    from terrain_speed.planning import AdaptivePlanner

    if planner == "adaptive":
        return AdaptivePlanner(load_models(models), params)
    if planner == "constant":
        assert speed is not None
        return ConstantSpeed(speed)
    return CurvatureRegulated()


def _drive(course: Course, controller: Controller, faults: list[Fault], seed: int) -> RunResult:
    """Returns the run of `controller` on `course`, sensing through `faults` (noise `seed`)."""
    from terrain_speed.sim.loop import Simulation
    from terrain_speed.studies.faults import apply_faults

    sim = Simulation(course)
    if faults:
        controller = apply_faults(sim, controller, faults, seed)
    return sim.run(controller)


def _parse_faults(specs: list[str], problems: list[str]) -> list[Fault]:
    if not specs:
        return []
    from terrain_speed.studies.faults import parse_faults

    try:
        return list(parse_faults(specs))
    except ValueError as err:
        problems.extend(f"--fault: {line}" for line in str(err).splitlines())
        return []


@app.command()
def demo(
    out: Path = typer.Option(Path("out/demo"), "--out", help="Report folder to write."),
    quick: bool = typer.Option(False, help="Quick sweep preset and a subset of the study."),
    workers: int = typer.Option(2, help="Worker processes for the sweeps."),
) -> None:
    """Sweeps (cached), labels, training, then the case study and its report (section VI)."""
    from terrain_speed.artifacts import directory_sha256
    from terrain_speed.reporting import report
    from terrain_speed.studies import case_study as casestudy

    with user_errors():
        t0 = time.perf_counter()
        models = _build_models(out, quick, workers)
        mus = (1.0, 0.09) if quick else casestudy.MUS
        planners = casestudy.PLANNERS
        variants = tuple(casestudy.VARIANTS)
        base = load_course(casestudy.course_path())

        def show(cell: casestudy.Cell) -> None:
            r = cell.row
            print(
                f"  mu={r['mu']:<6g} {r['variant']:<6} {r['planner']:<13} "
                f"{'ok  ' if r['success'] else 'FAIL'} "
                f"t={r['time_s'] if r['time_s'] is not None else '-':<8} "
                f"{r.get('abort_reason') or ''}",
                flush=True,
            )

        print(f"case study: {len(mus)} mu x {len(variants)} variants x {len(planners)} planners")
        cells = casestudy.run_case_study(
            models,
            mus,
            variants,
            planners,
            base,
            on_cell=show,
            cache_dir=out / "cache" / "cells",
            models_id=directory_sha256(out / "models"),
        )
        courses = {
            (mu, v): casestudy.with_variant(base, casestudy.VARIANTS[v], mu)
            for mu in mus
            for v in variants
        }
        files = report.write_report(out, cells, courses)
        files += _demo_video_and_html(out, files, cells, courses, base, models)
    rows = [c.row for c in cells]
    print(report.markdown_table(rows))
    for line in report.verdicts(rows):
        print(f"- {line}")
    print(f"wrote {', '.join(str(f) for f in files)} in {time.perf_counter() - t0:.0f} s")


def _demo_video_and_html(
    out: Path,
    files: list[Path],
    cells: list[Cell],
    courses: dict[tuple[float, str], Course],
    base: Course,
    models: SpeedModels,
) -> list[Path]:
    """Writes the video of the most instructive cell (where GL renders) and report.html."""
    from terrain_speed.reporting.html_report import write_html_report
    from terrain_speed.reporting.video import VideoError, write_cell_video

    written: list[Path] = []
    clip = None
    try:
        made = write_cell_video(out, cells, courses, base, models)
    except VideoError as err:
        print(f"no video: {err}", flush=True)
        made = None
    if made is not None:
        caption, stats = made
        print(f"video: {caption}; {stats.frames} frames in {stats.write_s:.0f} s", flush=True)
        clip = (caption, stats.path)
        written.append(stats.path)
    figures = [f for f in files if f.suffix == ".png"]
    written.append(write_html_report(out / "report.html", out / "results.md", figures, clip))
    return written


def _build_models(out: Path, quick: bool, workers: int) -> SpeedModels:
    """Runs (or reuses) the sweeps, labels and training, and loads the models trained."""
    from terrain_speed.data.labels import write_labels
    from terrain_speed.data.sweep import MODEL_KINDS, SweepSettings, load_grid, run_sweep
    from terrain_speed.learning.speed_models import LearnedSpeedModels, ModelFileError
    from terrain_speed.learning.train import load_labels, train_all, write_tables

    preset = "quick" if quick else "seed"
    data_dir = out / "data" / preset
    settings = SweepSettings(workers=workers)
    for kind in MODEL_KINDS:
        t = time.perf_counter()
        summary = run_sweep(kind, load_grid(kind, preset=preset), data_dir, settings)
        print(
            f"sweep {kind}: {summary.trials} trials, {summary.ran} run, {summary.skipped} "
            f"cached ({summary.provenance_hash[:12]}) in {time.perf_counter() - t:.0f} s",
            flush=True,
        )
    labels_dir = data_dir / "labels"
    write_labels(data_dir, labels_dir)
    models_dir = out / "models"
    wanted = dict(load_labels(labels_dir).sha256)
    if models_dir.is_dir():
        try:
            models = LearnedSpeedModels.load(models_dir)
        except ModelFileError:
            models = None  # corrupt or partial: retrain
        if models is not None and models.networks["flat"].metadata.get("labels_sha256") == wanted:
            write_tables(labels_dir, models_dir)  # the tables are no training: written anew
            print(f"speed models in {models_dir} are trained on these labels: reused")
            return LearnedSpeedModels.load(models_dir)
    t = time.perf_counter()
    train_all(labels_dir, models_dir)
    print(f"trained the speed models into {models_dir} in {time.perf_counter() - t:.0f} s")
    return LearnedSpeedModels.load(models_dir)
