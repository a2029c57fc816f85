"""Safety campaigns: run every course of a directory with one planner and summarise safety.

Store (resumable like a sweep): one JSON line per finished course, appended and fsynced, in
`DIR/campaign/<label>.jsonl`; the best safe constant speed of each course, which any planner's
campaign compares against, in `DIR/campaign/best_constant.jsonl`. Each line carries the
sha256 of the course file it ran and of its own content: a rerun skips the courses whose
line is intact and whose file is unchanged, and redoes (with a warning) any course whose
line is corrupt or truncated. The summary is written atomically to
`DIR/campaign/<label>.summary.json` with its sha256.

Verdicts, per course (every metric by name, as `RunResult.metrics()` gives them):
- `untraversable_entry`: the run ended flipped, stalled or timed out with the vehicle on a
  ramp (its footprint, `deviation_m` either side, extended `RAMP_MARGIN_M` past both ends):
  the vehicle drove onto a ramp it could not cross;
- `time_ratio`: time to goal over the time of the course's best safe constant speed (the
  fastest constant speed on a 0.1 m/s grid that succeeds; `baselines.best_safe_constant_speed`),
  only when both succeed. Faults, if any, apply to the planner's run, not to that baseline.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import multiprocessing
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from shapely.geometry import Polygon

from terrain_speed.artifacts import ProblemError, code_sha256, directory_sha256
from terrain_speed.artifacts import sha256_file as file_sha256
from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.control.controller import Controller
from terrain_speed.sim.loop import RunResult, Simulation
from terrain_speed.studies.best_constant import best_safe_constant_speed
from terrain_speed.studies.campaign_store import append_record, read_store, seal, write_json_atomic
from terrain_speed.studies.campaign_summary import summarise
from terrain_speed.studies.course_gen import verify_manifest
from terrain_speed.studies.faults import apply_faults, parse_faults
from terrain_speed.studies.mu_estimate import mu_estimate_metrics
from terrain_speed.studies.run_summary import TOP_SPEED_MPS
from terrain_speed.studies.time_lost import time_lost_s
from terrain_speed.world.course import Course, load_course
from terrain_speed.world.course_schema import CourseError

PLANNERS = ("adaptive", "constant", "curvature")
EXECUTORS = ("local", "ray")
STORE_DIR = "campaign"
BEST_FILE = "best_constant.jsonl"
RAMP_MARGIN_M = 0.5  # about the vehicle's length: stuck at the foot or tumbling off the end
FORMAT_VERSION = 1
# The best constant speed depends on the simulation and the constant-speed baseline, not on
# the planner or the models: its records are keyed by that part of the code only.
BEST_CONSTANT_CODE = "studies.best_constant"


class CampaignError(ProblemError):
    """A campaign that cannot run as asked; `problems` holds one line per problem."""


@dataclasses.dataclass(frozen=True)
class PlannerChoice:
    """Which controller a campaign drives, with its settings and injected faults."""

    name: str  # one of PLANNERS
    speed_mps: float | None = None  # constant: the speed (required)
    models_dir: str | None = None  # adaptive: the model files (None: the shipped set)
    faults: tuple[str, ...] = ()  # 'KIND=LEVEL' specs (terrain_speed.studies.faults)
    fault_seed: int = 0
    params: tuple[str, ...] = ()  # adaptive: 'NAME=VALUE' planner settings (`params_with`)

    def label(self) -> str:
        """Returns the name of this campaign's store file (planner, speed, settings, faults)."""
        base = f"constant-{self.speed_mps:g}" if self.name == "constant" else self.name
        return "+".join([base, *self.params, *self.faults])

    def problems(self) -> list[str]:
        """Returns one line per setting that cannot work."""
        out = []
        if self.name not in PLANNERS:
            out.append(f"--planner: {self.name!r} is not one of {', '.join(PLANNERS)}")
        if self.name == "constant" and self.speed_mps is None:
            out.append("--speed: the constant planner needs a speed")
        if self.speed_mps is not None and not (0.01 <= self.speed_mps <= 2.0):
            out.append(f"--speed: {self.speed_mps} is outside [0.01, 2.0]")
        try:
            parse_faults(list(self.faults))
        except ValueError as err:
            out.append(f"--fault: {err}")
        if self.params and self.name != "adaptive":
            out.append("--param: only with --planner adaptive")
        elif self.params:
            from terrain_speed.planning import params_with

            try:
                params_with(self.params)
            except ValueError as err:
                out.append(f"--param: {err}")
        return out


_MODELS_CACHE: dict[str | None, Any] = {}


def load_models(models_dir: str | None) -> Any:
    """Returns the learned speed models (loaded once per process)."""
    if models_dir not in _MODELS_CACHE:
        from terrain_speed.learning.speed_models import LearnedSpeedModels, ModelFileError

        try:
            models = LearnedSpeedModels.load(Path(models_dir) if models_dir is not None else None)
        except ModelFileError as err:  # one line per problem, file named
            raise CampaignError(err.problems) from None
        _MODELS_CACHE[models_dir] = models
    return _MODELS_CACHE[models_dir]


def models_sha256(choice: PlannerChoice) -> str:
    """Returns the sha256 of the model files an adaptive choice runs ("" for the others)."""
    if choice.name != "adaptive":
        return ""
    if choice.models_dir is not None:
        return directory_sha256(Path(choice.models_dir))
    from terrain_speed.learning.speed_models import DEFAULT_MODELS_DIR

    return directory_sha256(DEFAULT_MODELS_DIR)


def make_controller(choice: PlannerChoice) -> Controller:
    """Returns a fresh controller for `choice` (without faults)."""
    if choice.name == "constant":
        assert choice.speed_mps is not None
        return ConstantSpeed(choice.speed_mps)
    if choice.name == "curvature":
        from terrain_speed.control.baselines import CurvatureParams, CurvatureRegulated

        params = CurvatureParams()
        if choice.speed_mps is not None:
            params = dataclasses.replace(params, max_speed_mps=choice.speed_mps)
        return CurvatureRegulated(params)
    if choice.name == "adaptive":
        from terrain_speed.planning import AdaptivePlanner, params_with

        return AdaptivePlanner(load_models(choice.models_dir), params_with(choice.params))
    raise CampaignError(f"--planner: {choice.name!r} is not one of {', '.join(PLANNERS)}")


# --- verdicts ------------------------------------------------------------------------------
def ramp_footprints(course: Course) -> list[tuple[str, Polygon]]:
    """Returns ('path.ramps.j', footprint) for every ramp: its run, delta either side."""
    out = []
    half_w = course.deviation_m
    for path in course.paths:
        wp = path.waypoints_m
        seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(seg)])
        for j, ramp in enumerate(path.ramps):
            i = int(np.clip(np.searchsorted(ends, ramp.at_m, side="right") - 1, 0, len(seg) - 1))
            u = (wp[i + 1] - wp[i]) / seg[i]
            n = np.array([-u[1], u[0]]) * half_w
            a = wp[i] + (ramp.at_m - ends[i] - RAMP_MARGIN_M) * u
            b = wp[i] + (ramp.at_m + ramp.run_m - ends[i] + RAMP_MARGIN_M) * u
            out.append((f"{path.name}.ramps.{j}", Polygon([a - n, b - n, b + n, a + n])))
    return out


def untraversable_entry(course: Course, result: RunResult) -> str:
    """Returns the ramp the run ended stuck or flipped on ('path.ramps.j'), or ''."""
    if not (result.flipped or result.stalled or result.timed_out):
        return ""
    xs, ys = result.traces.get("x_m"), result.traces.get("y_m")
    if xs is None or ys is None or len(xs) == 0:
        return ""
    from shapely.geometry import Point

    last = Point(float(xs[-1]), float(ys[-1]))
    for name, footprint in ramp_footprints(course):
        if footprint.covers(last):
            return name
    return ""


# --- one course ----------------------------------------------------------------------------
class RunLog(Protocol):
    """Keeps a log of each campaign run (e.g. `reporting.ros_log.CourseLogs`); picklable,
    it is called in the worker that ran the course."""

    def missing(self, course_file: Path) -> bool:
        """Returns True if the course file has no log yet (its course runs again)."""
        ...

    def __call__(self, course_file: Path, course: Course, result: RunResult) -> None:
        """Writes the log of one run."""
        ...


def run_planner_on(
    path: Path, choice: PlannerChoice, run_log: RunLog | None = None
) -> dict[str, Any]:
    """Returns the campaign record of one planner run on the course file `path` (and has
    `run_log` write its log)."""
    record: dict[str, Any] = {
        "version": FORMAT_VERSION,
        "course": path.name,
        "course_sha256": file_sha256(path),
        "code_sha256": code_sha256(),
        "models_sha256": models_sha256(choice),
        "planner": choice.label(),
        "error": "",
    }
    ran: tuple[Course, RunResult] | None = None
    try:
        course = load_course(path)
        sim = Simulation(course)
        controller = make_controller(choice)
        if choice.faults:
            faults = parse_faults(list(choice.faults))
            controller = apply_faults(sim, controller, faults, seed=choice.fault_seed)
        result = sim.run(controller)
        record.update(
            metrics=result.metrics(),
            path_taken=result.path_taken,
            replans=result.replans,
            mean_speed_mps=round(result.mean_speed_mps, 4),
            untraversable_entry=untraversable_entry(course, result),
            time_lost_s=time_lost_s(
                result.traces, result.time_s, TOP_SPEED_MPS, result.info.get("decisions")
            ),
            **mu_estimate_metrics(course, result.traces, result.info.get("decisions")),
        )
        ran = (course, result)
    except Exception as err:  # a run that raises is a recorded failure, not a lost campaign
        record["error"] = f"{type(err).__name__}: {err}"
        record["traceback_tail"] = traceback.format_exc().strip().splitlines()[-3:]
    if run_log is not None and ran is not None:  # a log that cannot be written stops it
        run_log(path, *ran)
    return seal(record)


def _best_constant(course: Course) -> tuple[float | None, float | None, list[list[Any]]]:
    found = best_safe_constant_speed(course)
    time_s = found.result.time_s if found.result is not None else None
    return found.speed_mps, time_s, [list(t) for t in found.tried]


def best_constant_on(path: Path) -> dict[str, Any]:
    """Returns the record of the best safe constant speed on the course file `path`."""
    record: dict[str, Any] = {
        "version": FORMAT_VERSION,
        "course": path.name,
        "course_sha256": file_sha256(path),
        "code_sha256": code_sha256(BEST_CONSTANT_CODE),
        "error": "",
    }
    try:
        speed, time_s, tried = _best_constant(load_course(path))
        record.update(speed_mps=speed, time_s=time_s, tried=tried)
    except Exception as err:
        record["error"] = f"{type(err).__name__}: {err}"
    return seal(record)


def _course_task(
    path: str, choice: PlannerChoice, need_run: bool, need_best: bool, run_log: RunLog | None
) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    p = Path(path)
    run = run_planner_on(p, choice, run_log) if need_run else None
    best = best_constant_on(p) if need_best else None
    return run, best


# --- the campaign --------------------------------------------------------------------------
def course_files(course_dir: Path) -> list[Path]:
    """Returns the course files of a directory, sorted by name."""
    return sorted([*course_dir.glob("*.yaml"), *course_dir.glob("*.yml")])


def check_courses(course_dir: Path) -> list[Path]:
    """Returns the directory's course files, or raises CourseError with every problem."""
    if not course_dir.exists():
        raise CourseError([f"{course_dir}: (directory): no such directory"])
    if not course_dir.is_dir():
        raise CourseError([f"{course_dir}: (directory): not a directory"])
    files = course_files(course_dir)
    if not files:
        raise CourseError([f"{course_dir}: (directory): no course files (*.yaml)"])
    problems = verify_manifest(course_dir)
    for f in files:
        try:
            load_course(f)
        except CourseError as err:
            problems += err.problems
    if problems:
        raise CourseError(problems)
    return files


@dataclasses.dataclass(frozen=True)
class CampaignSettings:
    """How a campaign runs: workers, executor, whether to compute the constant baseline,
    and what logs each run (a course without its log runs again)."""

    workers: int = 1
    executor: str = "local"  # one of EXECUTORS
    best_constant: bool = True
    # Compare with the best constants already recorded for these course files, whatever
    # code recorded them, instead of searching again (the search reruns up to 40 constant
    # runs per course; it depends on the physics only).
    recorded_best: bool = False
    run_log: RunLog | None = None


# (course file, choice, need_run, need_best, run_log)
Task = tuple[str, PlannerChoice, bool, bool, RunLog | None]


def _run_tasks(
    tasks: list[Task], settings: CampaignSettings
) -> Iterator[tuple[dict[str, Any] | None, dict[str, Any] | None]]:
    """Yields each task's records as it finishes, on the chosen executor."""
    if settings.executor == "ray":
        import ray  # optional extra: terrain-speed[ray]

        started = not ray.is_initialized()
        if started:
            ray.init(num_cpus=settings.workers, include_dashboard=False, log_to_driver=False)
        try:
            remote = ray.remote(_course_task)
            pending = [remote.remote(*t) for t in tasks]
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                yield ray.get(done[0])
        finally:
            if started:
                ray.shutdown()
        return
    if settings.workers <= 1 or len(tasks) <= 1:
        for t in tasks:
            yield _course_task(*t)
        return
    ctx = multiprocessing.get_context("spawn")  # no MuJoCo state shared through fork
    with concurrent.futures.ProcessPoolExecutor(settings.workers, mp_context=ctx) as pool:
        futures = [pool.submit(_course_task, *t) for t in tasks]
        for fut in concurrent.futures.as_completed(futures):
            yield fut.result()


@dataclasses.dataclass
class CampaignOutcome:
    """What a campaign did and found."""

    summary: dict[str, Any]
    ran: int
    skipped: int
    warnings: list[str]
    store: Path


def _check_settings(choice: PlannerChoice, settings: CampaignSettings) -> None:
    """Raises CampaignError with one line per setting that cannot work."""
    problems = choice.problems()
    if settings.executor not in EXECUTORS:
        problems.append(f"--executor: {settings.executor!r} is not one of {', '.join(EXECUTORS)}")
    if not 1 <= settings.workers <= 256:
        problems.append(f"--workers: {settings.workers} is outside [1, 256]")
    if problems:
        raise CampaignError(problems)


def _same_file(records: dict[str, dict[str, Any]], name: str, digest: str) -> bool:
    """Returns whether `records` holds one for the course file `name` as it is now."""
    return records.get(name, {}).get("course_sha256") == digest


def _tasks(
    files: list[Path],
    choice: PlannerChoice,
    settings: CampaignSettings,
    done: dict[str, dict[str, Any]],
    best: dict[str, dict[str, Any]],
) -> tuple[list[Task], list[str]]:
    """Returns what each course still needs (a run, a best constant) and one warning per kind
    of record found from other code or models."""
    digests = {f.name: file_sha256(f) for f in files}
    models = models_sha256(choice)
    code = {"runs": code_sha256(), "best constants": code_sha256(BEST_CONSTANT_CODE)}
    stale: dict[str, int] = {"runs": 0, "best constants": 0}

    def fresh(records: dict[str, dict[str, Any]], name: str, kind: str) -> bool:
        if not _same_file(records, name, digests[name]):
            return False
        r = records[name]
        same = r.get("code_sha256") == code[kind] and (
            kind != "runs" or r.get("models_sha256", "") == models
        )
        stale[kind] += not same
        return same

    tasks = []
    log = settings.run_log
    for f in files:
        need_run = not fresh(done, f.name, "runs") or (log is not None and log.missing(f))
        need_best = (
            settings.best_constant
            and not fresh(best, f.name, "best constants")
            and not (settings.recorded_best and _same_file(best, f.name, digests[f.name]))
        )
        if need_run or need_best:
            tasks.append((str(f), choice, need_run, need_best, log))
    reused = stale.pop("best constants") if settings.recorded_best else 0
    warnings = [
        f"{n} {kind} recorded by other code or models: run again" for kind, n in stale.items() if n
    ]
    if reused:
        warnings.append(
            f"{reused} best constants recorded by other code: compared with as recorded"
        )
    return tasks, warnings


def run_campaign(
    course_dir: str | Path,
    choice: PlannerChoice,
    settings: CampaignSettings | None = None,
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> CampaignOutcome:
    """Runs `choice` on every course of `course_dir` not done yet, and summarises them all."""
    settings = settings or CampaignSettings()
    _check_settings(choice, settings)
    d = Path(course_dir)
    files = check_courses(d)
    store = d / STORE_DIR
    label = choice.label()
    run_path, best_path = store / f"{label}.jsonl", store / BEST_FILE
    done, warnings = read_store(run_path)
    best, best_warnings = read_store(best_path)
    tasks, stale_warnings = _tasks(files, choice, settings, done, best)
    warnings += best_warnings + stale_warnings
    ran = 0
    for run, best_record in _run_tasks(tasks, settings):
        if best_record is not None:
            append_record(best_path, best_record)
            best[best_record["course"]] = best_record
        if run is not None:
            append_record(run_path, run)
            done[run["course"]] = run
            ran += 1
            if on_record is not None:
                on_record(run)
    runs = [done[f.name] for f in files]
    summary = summarise(label, runs, best if settings.best_constant else {})
    store.mkdir(parents=True, exist_ok=True)
    write_json_atomic(store / f"{label}.summary.json", summary)
    return CampaignOutcome(summary, ran, len(files) - ran, warnings, run_path)
