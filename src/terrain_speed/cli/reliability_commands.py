"""Commands for reliability: random courses and safety campaigns over them."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer

from terrain_speed.cli._app import InputError, app, fail, print_json, user_errors
from terrain_speed.studies.campaign import (
    EXECUTORS,
    PLANNERS,
    STORE_DIR,
    CampaignError,
    CampaignSettings,
    PlannerChoice,
    RunLog,
    run_campaign,
)
from terrain_speed.studies.course_gen import PROFILES, generate_courses

courses_app = typer.Typer(
    help="Course files for campaigns: random ones, or the case study's cells.",
    no_args_is_help=True,
    add_completion=False,
)
app.add_typer(courses_app, name="courses")

MAX_COURSES = 100_000


@contextlib.contextmanager
def _campaign_errors() -> Iterator[None]:
    """Adds the campaign's errors (settings, model files) to the CLI's error contract."""
    with user_errors():
        try:
            yield
        except CampaignError as err:
            fail(err.problems)
        except OSError as err:  # e.g. the store's folder is not writable
            fail(f"{err.filename or '(file)'}: (file): cannot write ({err.strerror})")


@courses_app.command("random")
def courses_random(
    n: int = typer.Option(..., "--n", help="How many courses to write."),
    seed: int = typer.Option(..., "--seed", help="Seed: the same seed gives the same files."),
    out: Path = typer.Option(..., "--out", help="Directory for course_NNNN.yaml + manifest."),
    profile: str = typer.Option(
        "default",
        "--profile",
        help="Parameter set: default; wide (further into the format); full (all of it); "
        "smooth (corners rounded by arcs).",
    ),
    map_error: str | None = typer.Option(
        None,
        "--map-error",
        help="Write a map that differs from the ground: over (surfaces over-estimated "
        "1.5-2.5x), unmapped (low-mu patches on corners the map lacks), unknown (no mu known).",
    ),
) -> None:
    """Write N random valid course files (turns, ramps, zones, walls or open, alternatives)."""
    from terrain_speed.studies.map_errors import MAP_ERRORS

    with user_errors():
        problems = []
        if profile not in PROFILES:
            problems.append(f"--profile: {profile!r} is not one of {sorted(PROFILES)}")
        if map_error is not None and map_error not in MAP_ERRORS:
            problems.append(f"--map-error: {map_error!r} is not one of {', '.join(MAP_ERRORS)}")
        if not 1 <= n <= MAX_COURSES:
            problems.append(f"--n: {n} is outside [1, {MAX_COURSES}]")
        if seed < 0:
            problems.append(f"--seed: {seed} is negative")
        if out.exists() and not out.is_dir():
            problems.append(f"{out}: --out: exists and is not a directory")
        if problems:
            raise InputError(problems)
        try:
            files = generate_courses(n, seed, out, PROFILES[profile], map_error)
        except OSError as err:
            raise InputError(f"{out}: --out: cannot write ({err.strerror})") from None
    print(f"wrote {len(files)} course(s) and manifest.json to {out}")


@courses_app.command("case-study")
def courses_case_study(
    out: Path = typer.Option(..., "--out", help="Directory for the 10 cells' course files."),
) -> None:
    """Write the case study's 10 cells (walls / open x 5 mu) as course files, for campaigns."""
    from terrain_speed.studies.case_study import write_cells

    with user_errors():
        if out.exists() and not out.is_dir():
            raise InputError(f"{out}: --out: exists and is not a directory")
        try:
            files = write_cells(out)
        except OSError as err:
            raise InputError(f"{out}: --out: cannot write ({err.strerror})") from None
    print(f"wrote {len(files)} course file(s) to {out}")


def _progress(record: dict[str, Any]) -> None:
    m = record.get("metrics", {})
    if record["error"]:
        verdict = f"error: {record['error']}"
    elif m.get("success"):
        verdict = f"success in {m['time_s']:.1f} s on {record['path_taken']}"
    else:
        verdict = f"failed: {m.get('abort_reason', '')}"
    print(f"{record['course']}: {verdict}", file=sys.stderr)


def _run_logs(log_dir: Path | None, title: str) -> RunLog | None:
    """Returns the campaign's log writer for `--log-dir` (made if its parent exists), or None."""
    if log_dir is None:
        return None
    from terrain_speed.reporting.ros_log import CourseLogs

    if log_dir.exists() and not log_dir.is_dir():
        raise InputError(f"{log_dir}: --log-dir: exists and is not a directory")
    if not log_dir.parent.is_dir():
        raise InputError(f"{log_dir}: --log-dir: folder {log_dir.parent} does not exist")
    log_dir.mkdir(exist_ok=True)
    return CourseLogs(str(log_dir), title=title)


@app.command()
def campaign(
    course_dir: Path = typer.Argument(..., help="Directory of course files (*.yaml)."),
    planner: str = typer.Option(..., help=f"One of {', '.join(PLANNERS)}."),
    speed: float | None = typer.Option(
        None, help="constant: its speed; curvature: v_max (default 2.0), m/s."
    ),
    models: Path | None = typer.Option(None, help="adaptive: model directory (default shipped)."),
    fault: list[str] = typer.Option([], "--fault", help="KIND=LEVEL, repeatable (see faults)."),
    fault_seed: int = typer.Option(0, help="Seed of the fault noise."),
    param: list[str] = typer.Option(
        [], "--param", help="adaptive: NAME=VALUE planner setting, repeatable (ablations)."
    ),
    workers: int = typer.Option(
        min(4, os.cpu_count() or 1), help="Worker processes (1: in this process)."
    ),
    executor: str = typer.Option("local", help=f"One of {', '.join(EXECUTORS)}."),
    no_best_constant: bool = typer.Option(
        False, "--no-best-constant", help="Skip the best-safe-constant search (no time ratio)."
    ),
    best_constant_recorded: bool = typer.Option(
        False,
        "--best-constant-recorded",
        help="Compare with the best constants recorded for these files, whatever code "
        "recorded them (search only where none is).",
    ),
    json_out: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    log_dir: Path | None = typer.Option(
        None, "--log-dir", help="Write each run as an MCAP log, COURSE.mcap (docs/logs.md)."
    ),
) -> None:
    """Run a planner on every course of a directory (resumable) and summarise its safety."""
    with _campaign_errors():
        choice = PlannerChoice(
            planner,
            speed_mps=speed,
            models_dir=str(models) if models is not None else None,
            faults=tuple(fault),
            fault_seed=fault_seed,
            params=tuple(param),
        )
        settings = CampaignSettings(
            workers=workers,
            executor=executor,
            best_constant=not no_best_constant,
            recorded_best=best_constant_recorded,
            run_log=_run_logs(log_dir, planner),
        )
        if planner == "adaptive":
            from terrain_speed.studies.campaign import load_models

            load_models(choice.models_dir)  # a missing or corrupt model set fails here, cleanly
        outcome = run_campaign(course_dir, choice, settings, on_record=_progress)
    for w in outcome.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if json_out:
        print_json({**outcome.summary, "ran": outcome.ran, "skipped": outcome.skipped})
    else:
        _print_outcome(outcome)


def _print_outcome(outcome: Any) -> None:
    """Prints a campaign's summary as a few lines."""
    s = outcome.summary
    print(f"{s['planner']}: {s['courses']} course(s), ran {outcome.ran}, skipped {outcome.skipped}")
    print(
        f"  succeeded {s['succeeded']}; flips {s['flips']}, wall contacts {s['wall_contacts']}, "
        f"deviation violations {s['deviation_violations']}, stalls {s['stalls']}, "
        f"untraversable entries {s['untraversable_entries']}, halted {s['halted']}, "
        f"errors {s['errors']}"
    )
    ratio = s["median_time_ratio_vs_best_constant"]
    print(
        f"  median time / best safe constant: "
        f"{'n/a' if ratio is None else f'{ratio:.3f}'} over {s['time_ratio_n']} course(s)"
    )
    print(f"  records in {outcome.store}")


@app.command("campaign-table")
def campaign_table(
    course_dirs: list[Path] = typer.Argument(..., help="Campaign directories (DIR of campaign)."),
    planner: list[str] = typer.Option(
        [], "--planner", help="Only these store labels (e.g. adaptive+mu-bias=2); repeatable."
    ),
    unsafe: bool = typer.Option(
        False,
        "--unsafe",
        help="A row per unsafe run instead: where it came onto ground more slippery than "
        "planned, and the stop and turn that mu allows from its speed, against delta.",
    ),
) -> None:
    """Print the campaigns' results as one Markdown table (a row per directory and label)."""
    from terrain_speed.studies.campaign_summary import markdown_table, unsafe_table

    with user_errors():
        rows = []
        problems = []
        for d in course_dirs:
            files = sorted((d / STORE_DIR).glob("*.summary.json"))
            if not files:
                problems.append(f"{d}: (dir): no {STORE_DIR}/*.summary.json (run campaign first)")
            for f in files:
                try:
                    summary = json.loads(f.read_text())
                except (OSError, json.JSONDecodeError) as err:
                    problems.append(f"{f}: (file): unreadable summary ({err})")
                    continue
                if not planner or summary.get("planner") in planner:
                    rows.append((d.name, summary))
        if problems:
            raise InputError(problems)
    print(unsafe_table(rows, _deltas(course_dirs)) if unsafe else markdown_table(rows))


def _deltas(course_dirs: list[Path]) -> dict[tuple[str, str], float]:
    """Returns each course file's allowed deviation, keyed (directory name, file name)."""
    from terrain_speed.world.course_schema import load_course_spec

    out = {}
    for d in course_dirs:
        for f in sorted(d.glob("*.yaml")):
            out[(d.name, f.name)] = load_course_spec(f).deviation_m
    return out
