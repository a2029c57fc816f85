"""Runs every benchmark in turn (what `make bench` runs); figures go to docs/performance.md.

Each benchmark measures its ratios side by side in one process, so they can run one after
another; run them on an otherwise idle machine.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
BENCHMARKS = ["bench_loop.py", "bench_predict.py", "bench_planner.py", "bench_sweep.py"]


def main() -> int:
    failed = 0
    for name in BENCHMARKS:
        print(f"== {name}", flush=True)
        failed += subprocess.call([sys.executable, str(HERE / name)]) != 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
