"""The planner's cost: one tick (uncertainty included) and its share of a closed-loop run.

Run: .venv/bin/python benchmarks/bench_planner.py [--models DIR] [--repeats 5]

1. Per tick: the adaptive planner with the learned models (K noisy samples per prediction,
   section V-D) is called on recorded observations of a case-study run; the median and the
   99th percentile of single calls are printed against the issue's 100 us target.
2. Share: the same closed-loop run with the planner timed inside the loop; the planner's
   share is its time over the run's wall time.
3. Reset (once per run: the mu map, ramp sensing and the search for unvouched turns), on the
   same course at mu 0.09 and at mu 0.005 (below the trained mu: every turn is checked), for
   both route costs; then with the turn-speed curves' flat queries batched (the default) and
   asked one at a time, side by side, also under the mu-noise fault (`--noise-repeats`),
   where every sensed point has its own mu and so its own curve.
All in one process, on the same course (case study, mu = 0.09, walls variant, or `--course
FILE`), for each reaction rule (`--rule`, default both: "envelope", the default, and the
paper's "table") and, for the envelope, each `--friction` (`envelope_friction`; default
"per_point"; give both to compare: on a uniform course the two differ only in bookkeeping,
on a course with friction zones "per_point" does the per-point braking work). With
`--param NAME=VALUE` (repeatable, as `terrain-speed run` takes it) every setting is benched
twice, without and with the overrides, side by side: the cost of an option.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.case_study import VARIANTS, course_path, with_variant
from terrain_speed.studies.faults import SensedMap
from terrain_speed.world.course import Course, load_course


class Timed:
    """Wraps a controller, adds up the wall time of its calls and keeps what it observed."""

    def __init__(self, inner: AdaptivePlanner):
        self.inner = inner
        self.spent_s = 0.0
        self.calls = 0
        self.seen: list[Observation] = []

    @property
    def active_path(self) -> int:
        return self.inner.active_path

    @active_path.setter
    def active_path(self, k: int) -> None:
        self.inner.active_path = k

    @property
    def halted(self) -> str | None:
        return self.inner.halted

    @halted.setter
    def halted(self, why: str | None) -> None:
        self.inner.halted = why

    def reset(self, course, paths) -> None:  # type: ignore[no-untyped-def]
        self.inner.reset(course, paths)

    def __call__(self, obs: Observation) -> tuple[float, float]:
        t0 = time.perf_counter()
        out = self.inner(obs)
        self.spent_s += time.perf_counter() - t0
        self.calls += 1
        self.seen.append(obs)
        return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", type=Path, default=None)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--noise-repeats", type=int, default=1, help="resets under mu-noise 0.5")
    ap.add_argument("--tick-passes", type=int, default=5, help="replays of the ticks (median)")
    ap.add_argument("--mu", type=float, default=0.09)
    ap.add_argument("--rule", choices=("envelope", "table"), action="append", default=None)
    ap.add_argument("--friction", choices=("per_point", "lowest"), action="append", default=None)
    ap.add_argument("--course", type=Path, default=None, help="a course file instead")
    ap.add_argument(
        "--param", action="append", default=[], help="NAME=VALUE: also bench with these set"
    )
    ap.add_argument(
        "--reset-dir", type=Path, default=None, help="only time reset on every course of DIR"
    )
    args = ap.parse_args()
    models = LearnedSpeedModels.load(args.models)
    if args.reset_dir is not None:
        bench_reset_dir(models, args.reset_dir)
        return
    if args.course is None:
        bench_reset(models, args.repeats)
        bench_reset_batching(models, args.repeats, args.noise_repeats)
        course = with_variant(load_course(course_path()), VARIANTS["walls"], args.mu)
    else:
        course = load_course(args.course)
    for rule in args.rule or ["envelope", "table"]:
        for friction in (args.friction or ["per_point"]) if rule == "envelope" else ["-"]:
            print(f"--- reaction rule {rule!r}" + (f", {friction}" if rule == "envelope" else ""))
            params = params_with([f"reaction.rule={rule}"])
            if rule == "envelope":
                params = params_with([f"envelope.friction={friction}"], params)
            bench(models, course, args.repeats, params, args.tick_passes)
            if args.param:
                print(f"    ... with {' '.join(args.param)}")
                bench(
                    models, course, args.repeats, params_with(args.param, params), args.tick_passes
                )


def bench_reset(models: LearnedSpeedModels, repeats: int) -> None:
    """Prints the median time of `AdaptivePlanner.reset` on the case study at two mu, for
    both route costs (by predicted time, reset also estimates every path's time)."""
    for mu in (0.09, 0.005):
        course = with_variant(load_course(course_path()), VARIANTS["walls"], mu)
        paths = Simulation(course).paths
        for route_cost in ("distance", "time"):
            times = []
            for _ in range(repeats):
                planner = AdaptivePlanner(models, params_with([f"routing.cost={route_cost}"]))
                t0 = time.perf_counter()
                planner.reset(course.robot_map(), paths)
                times.append(time.perf_counter() - t0)
            events = planner.decision_trace()["events"]
            refused = sum("not vouched" in e or "unvouched" in e for e in events)
            print(
                f"reset ({course.name}, mu={mu:g}, {sum(len(q) for q in paths)} path points, "
                f"route cost {route_cost}): median {statistics.median(times) * 1e3:.1f} ms "
                f"over {repeats}; {refused} unvouched stretch(es) found"
            )


class OneQueryAtATime:
    """Speed models without their batched flat queries: the planner falls back to one call
    per query (what every turn-speed curve cost before `flat_max_speed_many`)."""

    def __init__(self, models: LearnedSpeedModels):
        self.models = models

    def __getattr__(self, name: str) -> Any:
        if name.endswith("_many"):
            raise AttributeError(name)
        return getattr(self.models, name)


def bench_reset_batching(models: LearnedSpeedModels, repeats: int, noise_repeats: int) -> None:
    """Prints the median time of `reset` with the flat queries batched and one at a time,
    run alternately, on the case study at mu 0.09 and 0.005 and under mu-noise 0.5."""
    base = load_course(course_path())
    courses = {f"mu={mu:g}": with_variant(base, VARIANTS["walls"], mu) for mu in (0.09, 0.005)}
    for label, course in [*courses.items(), ("mu=0.09, mu-noise 0.5", None)]:
        n = repeats if course is not None else noise_repeats
        paths = Simulation(course or courses["mu=0.09"]).paths
        times: dict[str, list[float]] = {"batched": [], "one at a time": []}
        curves = {}
        for _ in range(n):
            for how, spent in times.items():
                # Under mu-noise each reset reads the same noisy map (a fresh, same-seed one).
                sensed = (course or courses["mu=0.09"]).robot_map()
                if course is None:
                    sensed = SensedMap(sensed, 0.5, np.random.default_rng(0))  # type: ignore[assignment]
                planner = AdaptivePlanner(
                    models if how == "batched" else OneQueryAtATime(models), PlannerParams()
                )
                t0 = time.perf_counter()
                planner.reset(sensed, paths)  # type: ignore[arg-type]
                spent.append(time.perf_counter() - t0)
                curves[how] = len(planner.turn_speeds.cached_mus)
        print(
            f"reset ({label}): batched {statistics.median(times['batched']) * 1e3:.1f} ms, "
            f"one at a time {statistics.median(times['one at a time']) * 1e3:.1f} ms, "
            f"median of {n}; {curves['batched']} / {curves['one at a time']} turn-speed curves"
        )


def bench_reset_dir(models: LearnedSpeedModels, folder: Path) -> None:
    """Prints the median, p90 and max time of `reset` over the courses of a folder, for both
    corner rules, run alternately course by course."""
    times: dict[str, list[float]] = {"disc": [], "patch_distance": []}
    for f in sorted(folder.glob("*.yaml")):
        course = load_course(f)
        paths = Simulation(course).paths
        for rule, spent in times.items():
            planner = AdaptivePlanner(models, params_with([f"corners.rule={rule}"]))
            t0 = time.perf_counter()
            planner.reset(course.robot_map(), paths)
            spent.append(time.perf_counter() - t0)
    for rule, spent in times.items():
        ms = sorted(1e3 * t for t in spent)
        print(
            f"reset, corner rule {rule!r}, {len(ms)} courses of {folder}: median "
            f"{statistics.median(ms):.1f} ms, p90 {ms[int(0.9 * (len(ms) - 1))]:.1f} ms, "
            f"max {ms[-1]:.1f} ms"
        )


def bench(
    models: LearnedSpeedModels,
    course: Course,
    repeats: int,
    params: PlannerParams,
    tick_passes: int = 5,
) -> None:
    """Prints the closed-loop share and the single-tick times of one planner setting."""
    sim = Simulation(course)

    shares, runs, seen = [], [], []
    for _ in range(repeats):
        timed = Timed(AdaptivePlanner(models, params))
        r = sim.run(timed)
        shares.append(timed.spent_s / r.wall_time_s)
        runs.append(r)
        seen = timed.seen
    r = runs[-1]
    tr = r.traces
    print(
        f"closed loop ({course.name}): {r.time_s:.1f} s simulated, "
        f"success={r.success}, {len(tr['time_s'])} ticks, wall {r.wall_time_s:.2f} s"
    )
    print(
        f"planner share of the run's wall time: median {statistics.median(shares):.1%} "
        f"(min {min(shares):.1%}, max {max(shares):.1%}, {repeats} runs)"
    )

    # Single ticks on the observations of the last run (pose, encoders, IMU), replayed
    # through a fresh planner on the path the run ended on.
    last = int(tr["path"][-1])
    obs = [o for o, k in zip(seen, tr["path"], strict=False) if int(k) == last]
    passes = []  # each pass replays every tick through a fresh planner
    for _ in range(tick_passes):
        planner = AdaptivePlanner(models, params)
        planner.reset(course.robot_map(), sim.paths)
        planner.active_path = last
        times = np.empty(len(obs))
        for k, o in enumerate(obs):
            t0 = time.perf_counter_ns()
            planner(o)
            times[k] = (time.perf_counter_ns() - t0) / 1e3
        passes.append(times)
    meds = [float(np.median(t)) for t in passes]
    med = statistics.median(meds)
    p99 = statistics.median(float(np.percentile(t, 99)) for t in passes)
    mean = statistics.median(float(np.mean(t)) for t in passes)
    print(
        f"one planner tick (K={models.settings.samples} samples per prediction): median "
        f"{med:.1f} us (passes {min(meds):.1f}-{max(meds):.1f}), mean {mean:.1f} us, p99 "
        f"{p99:.1f} us over {len(obs)} ticks x {tick_passes} passes; target <= 100 us "
        f"median: {'met' if med <= 100.0 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
