"""Writes tests/data/golden_trials.json: a sample of the sweeps the shipped models came from.

    .venv/bin/python tests/data/golden_sample.py out/data/seed

Run it after re-running the seed sweeps and retraining the shipped models: it draws, with a
fixed seed, successes, flips, stalls and other failures of the flat and ramp tables, so that
tests/test_golden_trials.py notices any change to the physics that would move the labels.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

PER_OUTCOME = {"flat": 3, "ramp": 4}  # rows per outcome class (success/flipped/stalled/other)
FIELDS = {
    "flat": ("turn_deg", "mu", "speed_mps", "delta_m"),
    "ramp": ("length_m", "angle_rad", "mu", "speed_mps", "delta_m"),
}


def outcome(row: dict) -> str:
    if row["success"]:
        return "success"
    return "flipped" if row["flipped"] else "stalled" if row["stalled"] else "other"


def sample(kind: str, rows: list[dict], rng: np.random.Generator) -> list[dict]:
    out = []
    for cls in ("success", "flipped", "stalled", "other"):
        pool = [r for r in rows if outcome(r) == cls and not r.get("error")]
        pick = rng.choice(len(pool), size=min(PER_OUTCOME[kind], len(pool)), replace=False)
        for k in sorted(pick):
            r = pool[int(k)]
            out.append(
                {f: r[f] for f in FIELDS[kind]}
                | {
                    "success": bool(r["success"]),
                    "max_deviation_m": round(float(r["max_deviation_m"]), 4),
                    "flipped": bool(r["flipped"]),
                    "stalled": bool(r["stalled"]),
                }
            )
    return out


def main() -> None:
    data = Path(sys.argv[1])
    rng = np.random.default_rng(0)
    golden = {"source": f"{data} (the sweeps the shipped models were trained on)"}
    for kind in ("flat", "ramp"):
        golden[kind] = sample(kind, pq.read_table(data / f"{kind}.parquet").to_pylist(), rng)
    target = Path(__file__).with_name("golden_trials.json")
    target.write_text(json.dumps(golden, indent=1) + "\n")
    print(f"wrote {target}: {len(golden['flat'])} flat, {len(golden['ramp'])} ramp trials")


if __name__ == "__main__":
    main()
