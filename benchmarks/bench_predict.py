"""Speed-model speed: one uncertainty-adjusted prediction (K = 10, numpy only) and training time.

(a) Median latency of one call of each `LearnedSpeedModels` method on the shipped models, over
    varied in-domain inputs: timed in blocks of 1000 calls, median over blocks. This part runs
    before anything imports JAX, and checks that nothing did. Target: <= 30 us (issue 4, s. 5)
    for one adjusted prediction. A descent's traversability and downhill maximum between grid
    points also run the corner guard (docs/models.md): the query and up to 8 grid points
    around it, batched; those rows are timed apart (the planner asks once per ramp).
(b) Wall time of training all six networks (`train.train_all`, JIT compilation included,
    fresh process) on a labels directory. Target: <= 60 s.

    .venv/bin/python benchmarks/bench_predict.py [--labels out/data/seed/labels]
    (without real labels it trains on synthetic ones of the seed grid's shape)
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from terrain_speed.learning.speed_models import LearnedSpeedModels

TARGET_PREDICT_US = 30.0
TARGET_TRAIN_S = 60.0
BLOCK = 1000
BLOCKS = 30


def median_call_us(fn: Callable[..., object], args: list[tuple[float, float, float]]) -> float:
    """Returns the median over blocks of the mean time of one call, microseconds."""
    n = len(args)
    per_block = []
    for b in range(BLOCKS):
        block = [args[(b * BLOCK + i) % n] for i in range(BLOCK)]
        t0 = time.perf_counter()
        for a in block:
            fn(*a)
        per_block.append((time.perf_counter() - t0) / BLOCK * 1e6)
    return statistics.median(per_block)


def bench_predict() -> dict[str, float]:
    """Returns the median latency of each prediction method, microseconds."""
    m = LearnedSpeedModels.load()
    rng = np.random.default_rng(0)
    flat = [
        (float(10 ** rng.uniform(-2, 0)), float(rng.uniform(0, 2.8)), float(rng.uniform(0.5, 4)))
        for _ in range(997)
    ]
    ramp = [
        (float(rng.uniform(0.1, 1.0)), float(rng.uniform(0.4, 0.6)), float(rng.uniform(0.5, 3)))
        for _ in range(997)
    ]
    down = [(mu, -a, length) for mu, a, length in ramp]
    trav = [(length, a, mu) for mu, a, length in ramp]
    trav_down = [(length, -a, mu) for mu, a, length in ramp]
    on_grid = [
        (float(rng.choice([0.05, 0.09, 0.2, 0.5, 1.0])), -float(rng.choice([0.3, 0.4, 0.5])), 2.0)
        for _ in range(997)
    ]

    def by_name(fn: Callable[..., object], names: tuple[str, str, str]) -> Callable[..., object]:
        return lambda a, b, c: fn(**dict(zip(names, (a, b, c), strict=True)))

    bound = ("mu", "angle_rad", "length_m")
    trav_names = ("length_m", "angle_rad", "mu")
    out = {
        "flat_max_speed": median_call_us(m.flat_max_speed, flat),
        "flat_feasible": median_call_us(m.flat_feasible, flat),
        "downhill_max_speed (grid point)": median_call_us(
            by_name(m.downhill_max_speed, bound), on_grid
        ),
        "uphill_min_speed": median_call_us(by_name(m.uphill_min_speed, bound), ramp),
        "uphill_max_speed": median_call_us(by_name(m.uphill_max_speed, bound), ramp),
        "ramp_traversable (climb)": median_call_us(by_name(m.ramp_traversable, trav_names), trav),
        "guarded: downhill_max_speed": median_call_us(by_name(m.downhill_max_speed, bound), down),
        "guarded: ramp_traversable (descent)": median_call_us(
            by_name(m.ramp_traversable, trav_names), trav_down
        ),
    }
    assert "jax" not in sys.modules, "the runtime imported jax"
    return out


def bench_train(labels_dir: Path | None) -> tuple[float, str]:
    """Returns (wall seconds to train all six networks, which labels)."""
    from terrain_speed.learning import train  # imports JAX: after the numpy-only part
    from terrain_speed.learning.synthetic_labels import write_synthetic_labels
    from terrain_speed.learning.training_data import FLAT_LABELS

    with tempfile.TemporaryDirectory() as tmp:
        if labels_dir is None or not (labels_dir / FLAT_LABELS).exists():
            labels_dir, which = write_synthetic_labels(Path(tmp) / "labels"), "synthetic"
        else:
            which = str(labels_dir)
        t0 = time.perf_counter()
        train.train_all(labels_dir, Path(tmp) / "models")
        return time.perf_counter() - t0, which


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--labels", type=Path, default=Path("out/data/seed/labels"))
    parser.add_argument("--skip-train", action="store_true")
    args = parser.parse_args()
    print("(a) one adjusted prediction, K = 10, numpy only (median of blocks of 1000 calls)")
    for name, us in bench_predict().items():
        if name.startswith("guarded"):
            print(f"  {name:36s} {us:6.1f} us   (point + 2 corners, once per ramp)")
            continue
        verdict = "ok" if us <= TARGET_PREDICT_US else "OVER TARGET"
        print(f"  {name:36s} {us:6.1f} us   target <= {TARGET_PREDICT_US:g} us  {verdict}")
    if args.skip_train:
        return
    wall_s, which = bench_train(args.labels)
    verdict = "ok" if wall_s <= TARGET_TRAIN_S else "OVER TARGET"
    print(f"(b) training all six networks on {which}: {wall_s:.1f} s (JIT included)")
    print(f"    target <= {TARGET_TRAIN_S:g} s  {verdict}")


if __name__ == "__main__":
    main()
