"""Sweep speed: the paper's flat + ramp wall time, and per-worker throughput vs raw `mj_step`.

(a) Runs the `paper` flat and ramp presets (the paper's whole data collection, the issue's
    workload) with 2 workers into a scratch directory and prints the wall time against the
    3-minute target (issue 3, section 6). The `seed` preset's wider ramp grid (10800 trials,
    3.75x) is timed by its own sweep summary (docs/performance.md).
(b) In this one process, for a sample of the paper's trials: the physics steps per second of the
    sweep's own trial code (`rows.run_one`: model build, control loop, verdicts) against
    raw `mujoco.mj_step` replaying the same trial's own wheel commands open-loop on its own
    model (benchmarks/replay.py: same trajectory, same solver work), interleaved trial by
    trial so background load hits both alike. Target: >= 85 %.

    .venv/bin/python benchmarks/bench_sweep.py            # both (a few minutes)
    .venv/bin/python benchmarks/bench_sweep.py --skip-seed  # (b) only (~1-2 min)
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import mujoco
from replay import replay_steps_per_s

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.data.grids import load_grid
from terrain_speed.data.rows import run_one
from terrain_speed.data.sweep import SweepSettings, run_sweep
from terrain_speed.sim.loop import LoopParams, Simulation
from terrain_speed.trials import FlatTrial, RampTrial

TARGET_WALL_S = 180.0
TARGET_RATIO = 0.85


def seed_wall_time(workers: int) -> dict[str, float]:
    """Returns wall seconds of the seed flat and ramp sweeps (fresh, no resume)."""
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        settings = SweepSettings(workers=workers, progress=False)
        for kind in ("flat", "ramp"):
            t0 = time.perf_counter()
            s = run_sweep(kind, load_grid(kind, preset="paper"), Path(tmp), settings)
            times[kind] = time.perf_counter() - t0
            print(f"  {kind}: {s.trials} trials in {times[kind]:.1f} s ({s.trials_per_s:.1f}/s)")
    return times


def raw_steps_per_s(kind: str, inputs: dict[str, float]) -> float:
    """Returns the mj_step rate of an open-loop replay of the trial's own trajectory."""
    if kind == "flat":
        trial: FlatTrial | RampTrial = FlatTrial(
            inputs["turn_rad"], inputs["mu"], inputs["speed_mps"]
        )
        loop = LoopParams(record_traces=True)
    else:
        trial = RampTrial(
            inputs["length_m"], inputs["angle_rad"], inputs["mu"], inputs["speed_mps"]
        )
        loop = LoopParams(record_traces=True)
    sim = Simulation(trial.course(), loop=loop)
    traced = sim.run(ConstantSpeed(trial.speed_mps), initial_speed_mps=trial.speed_mps)
    return replay_steps_per_s(sim, traced, trial.speed_mps)


def throughput(sample_every: int) -> None:
    """Prints sweep vs raw steps/s over a sample of the seed trials."""
    ratios, sweep_total, raw_total, steps_total = [], 0.0, 0.0, 0
    for kind in ("flat", "ramp"):
        grid = load_grid(kind, preset="paper")
        # Every n-th course with all its speeds, in grid order: a worker's batch runs one
        # course's speeds back to back (and reuses its built model).
        courses: dict[tuple[tuple[str, float], ...], list[dict[str, float]]] = {}
        for t in grid.trials():
            key = tuple((k, v) for k, v in t.items() if k != "speed_mps")
            courses.setdefault(key, []).append(t)
        trials = [t for group in list(courses.values())[::sample_every] for t in group]
        for inputs in trials:
            t0 = time.perf_counter()
            row = run_one(kind, inputs, grid)  # everything a sweep worker does per trial
            sweep_s = time.perf_counter() - t0
            steps = int(row["sim_steps"])
            if steps == 0:
                continue
            raw = raw_steps_per_s(kind, inputs)
            ratios.append((steps / sweep_s) / raw)
            sweep_total += sweep_s
            raw_total += steps / raw
            steps_total += steps
    print(f"  {len(ratios)} trials, {steps_total} physics steps")
    print(f"  sweep worker: {steps_total / sweep_total:,.0f} steps/s (incl. model build, loop)")
    print(f"  raw mj_step:  {steps_total / raw_total:,.0f} steps/s (same models, same steps)")
    overall = raw_total / sweep_total
    q = statistics.quantiles(ratios, n=4)
    med = statistics.median(ratios)
    print(
        f"  ratio sweep/raw: overall {overall:.1%}, median per trial {med:.1%}"
        f" (quartiles {q[0]:.1%} .. {q[2]:.1%}); target >= {TARGET_RATIO:.0%}"
    )


def main() -> None:
    """Runs the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-seed", action="store_true", help="only the throughput ratio")
    ap.add_argument("--sample-every", type=int, default=8, help="every n-th seed course in (b)")
    args = ap.parse_args()
    print(f"(b) per-worker throughput vs raw mj_step (mujoco {mujoco.__version__})")
    throughput(args.sample_every)
    if not args.skip_seed:
        print(f"(a) seed flat + ramp sweeps, {args.workers} workers")
        times = seed_wall_time(args.workers)
        total = sum(times.values())
        print(f"  total {total:.1f} s; target <= {TARGET_WALL_S:.0f} s: "
              f"{'met' if total <= TARGET_WALL_S else 'NOT met'}")  # fmt: skip


if __name__ == "__main__":
    main()
