"""Records the planner's golden runs into tests/golden/planner_golden.json.

Run it only when a change to the planner's behaviour is intended (and say so in the commit):

    .venv/bin/python tests/golden/record.py [--workers 2] [--dump DIR]

`--dump DIR` also writes every run's full traces as DIR/<case>.npz, to diff two versions.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from golden import runner  # noqa: E402
from golden.cases import RECORD, Case, cases  # noqa: E402


def _one(case: Case, dump: str | None) -> tuple[str, dict[str, Any]]:
    import numpy as np

    summary, traces = runner.run(case)
    if dump:
        path = Path(dump) / (case.name.replace("/", "__") + ".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **{k: np.asarray(v) for k, v in traces.items()})
    return case.name, {"summary": summary, "traces": runner.digest(traces)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dump", default=None, help="also write full traces here")
    ap.add_argument("--only", default=None, help="record only cases whose name holds this")
    args = ap.parse_args()
    todo = [c for c in cases() if args.only is None or args.only in c.name]
    old = json.loads(RECORD.read_text())["cases"] if RECORD.exists() and args.only else {}
    runs: dict[str, Any] = dict(old)
    with concurrent.futures.ProcessPoolExecutor(args.workers) as pool:
        futures = [pool.submit(_one, c, args.dump) for c in todo]
        for n, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            name, rec = fut.result()
            runs[name] = rec
            print(f"[{n}/{len(todo)}] {name}: {rec['summary']['time_s']} s", flush=True)
    order = [c.name for c in cases()]
    body = {
        "about": "tests/golden/record.py: the adaptive planner's golden runs",
        "chunk_ticks": runner.CHUNK_TICKS,
        "cases": {k: runs[k] for k in order if k in runs},
    }
    RECORD.write_text(json.dumps(body, indent=1, sort_keys=False) + "\n")
    print(f"wrote {RECORD} ({len(body['cases'])} cases)")


if __name__ == "__main__":
    main()
