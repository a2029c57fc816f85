"""One planner tick, this checkout against another commit, side by side.

Run: .venv/bin/python benchmarks/bench_tick_ab.py --against REF [--course FILE] [--passes 10]

Each side runs in its own process on its own source tree (REF checked out in a temporary git
worktree): it drives the course once, then replays the run's observations through a fresh
planner once per pass. The passes alternate between the two sides (ABBA...), so background
load hits both alike; the per-pass medians are compared pair by pair. The fastest pass per
side is the least disturbed by other load. Default course: the case study's walls cell at
mu 0.09.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKER = """
import sys, time
import numpy as np
from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, PlannerParams
from terrain_speed.sim.loop import Simulation
from terrain_speed.world.course import load_course

class Recorder:
    def __init__(self, inner):
        self.inner, self.seen = inner, []
    def __getattr__(self, name):
        return getattr(self.inner, name)
    def __setattr__(self, name, value):
        if name in ("inner", "seen"):
            object.__setattr__(self, name, value)
        else:
            setattr(self.inner, name, value)
    def reset(self, course, paths):
        self.inner.reset(course, paths)
    def __call__(self, obs):
        self.seen.append(obs)
        return self.inner(obs)

course = load_course(sys.argv[1])
models, params = LearnedSpeedModels.load(None), PlannerParams()
sim = Simulation(course)
rec = Recorder(AdaptivePlanner(models, params))
path = sim.run(rec).traces["path"]
last = int(path[-1])
obs = [o for o, k in zip(rec.seen, path) if int(k) == last]
print("ready", flush=True)
for _ in sys.stdin:
    planner = AdaptivePlanner(models, params)
    planner.reset(course.robot_map(), sim.paths)
    planner.active_path = last
    t = np.empty(len(obs))
    for k, o in enumerate(obs):
        t0 = time.perf_counter_ns()
        planner(o)
        t[k] = (time.perf_counter_ns() - t0) / 1e3
    print(f"{np.median(t)} {np.mean(t)} {np.percentile(t, 99)} {len(t)}", flush=True)
"""


def start(src: Path, course: Path) -> subprocess.Popen[str]:
    """Starts a worker on the source tree `src`; returns once it has driven the course."""
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.Popen(
        [sys.executable, "-c", WORKER, str(course)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    return proc


def one_pass(proc: subprocess.Popen[str]) -> list[float]:
    assert proc.stdin is not None and proc.stdout is not None
    proc.stdin.write("go\n")
    proc.stdin.flush()
    return [float(x) for x in proc.stdout.readline().split()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--against", required=True, help="the git commit to compare with")
    ap.add_argument("--course", type=Path, default=None)
    ap.add_argument("--passes", type=int, default=10)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        course = args.course
        if course is None:
            subprocess.run(
                [
                    str(Path(sys.executable).with_name("terrain-speed")),
                    "courses",
                    "case-study",
                    "--out",
                    tmp,
                ],
                check=True,
                capture_output=True,
            )
            course = Path(tmp) / "case_walls_mu0.09.yaml"
        tree = Path(tmp) / "against"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree),
                        args.against], check=True, capture_output=True)  # fmt: skip
        try:
            sides = {args.against: start(tree / "src", course), "this": start(ROOT / "src", course)}
            res: dict[str, list[list[float]]] = {name: [] for name in sides}
            names = list(sides)
            for k in range(args.passes):
                for name in names if k % 2 == 0 else names[::-1]:
                    res[name].append(one_pass(sides[name]))
            for proc in sides.values():
                proc.terminate()
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           check=False, capture_output=True)  # fmt: skip
    ticks = int(res["this"][0][3])
    print(f"one planner tick on {course.name}, {ticks} ticks x {args.passes} passes per side:")
    for name, rows in res.items():
        print(
            f"  {name}: median {statistics.median(r[0] for r in rows):.1f} us, mean "
            f"{statistics.median(r[1] for r in rows):.1f} us, p99 "
            f"{statistics.median(r[2] for r in rows):.1f} us (medians over passes); fastest "
            f"pass's median {min(r[0] for r in rows):.1f} us"
        )
    ratios = [a[0] / b[0] for a, b in zip(res[args.against], res["this"], strict=True)]
    print(
        f"  {args.against} / this, median tick, pass by pass: median "
        f"{statistics.median(ratios):.2f} (range {min(ratios):.2f}-{max(ratios):.2f})"
    )


if __name__ == "__main__":
    main()
