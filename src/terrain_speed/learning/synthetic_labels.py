"""Synthetic labels for tests and benchmarks: plausible shapes on the seed grid, not physics.

Written in the labels directory's layout (`training_data.LABEL_FILES`), so `train` and
`evaluate` run on them as on real labels, without a sweep.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from terrain_speed.data.labels import write_json
from terrain_speed.data.store import write_table
from terrain_speed.learning.model_files import LOOKAHEAD_FILE
from terrain_speed.learning.training_data import FLAT_LABELS, RAMP_LABELS
from terrain_speed.vehicle.jackal import VehicleParams


def write_synthetic_labels(out_dir: Path, seed: int = 0) -> Path:
    """Writes plausible seed-grid labels: speed falls with turn and low mu, rises with delta."""
    out_dir = Path(out_dir)
    meta = {
        "source": "synthetic",
        "source_provenance_hash": f"synthetic-{seed}",
        "vehicle_hash": VehicleParams().hash(),
    }
    flat = synthetic_flat_rows(np.random.default_rng(seed))
    write_table(out_dir / FLAT_LABELS, pa.Table.from_pylist(flat), meta)
    write_table(out_dir / RAMP_LABELS, pa.Table.from_pylist(synthetic_ramp_rows()), meta)
    bins = [(0.2, None, 2.5), (0.04, 0.2, 5.0), (0.009, 0.04, 10.0), (0.0, 0.009, 15.0)]
    write_json(
        out_dir / LOOKAHEAD_FILE,
        {
            "rule": "synthetic: the paper's Table I",
            "bins": [
                {"mu_min": lo, "mu_max": hi, "lookahead_m": d, "paper_lookahead_m": d}
                for lo, hi, d in bins
            ],
            "stopping": [[1.0, 1.0], [0.009, 20.0]],
            **meta,
        },
    )
    return out_dir


def synthetic_flat_rows(rng: np.random.Generator) -> list[dict[str, Any]]:
    """Returns flat label rows: speed falls with the turn and low mu, rises with delta."""
    flat_rows = []
    for turn_deg in range(0, 166, 15):
        turn = math.radians(turn_deg)
        for mu in (1.0, 0.5, 0.09, 0.05, 0.009):
            for delta in (0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0):
                grip = math.sqrt(mu)
                v = 0.2 + 1.8 * math.exp(-2.0 * turn * (1.05 - grip) / (0.5 + delta / 2))
                v = math.floor((v + rng.uniform(-0.1, 0.1)) / 0.2 + 1e-9) * 0.2
                v = round(min(max(v, 0.2), 2.0), 1)
                if delta < 0.4 and turn_deg >= 60:
                    v = 0.0  # pure pursuit's corner cut alone exceeds delta: no speed is safe
                flat_rows.append(
                    {
                        "turn_rad": turn,
                        "mu": mu,
                        "delta_m": delta,
                        "max_safe_speed_mps": v,
                        "n_speeds": 10,
                    }
                )
    return flat_rows


def synthetic_ramp_rows() -> list[dict[str, Any]]:
    """Returns ramp label rows: climbs need grip and speed, descents slow down with angle."""
    ramp_rows = []
    for length in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0):
        for angle in (0.4, 0.5, 0.55, 0.6, -0.4, -0.5, -0.55, -0.6):
            for mu in (0.09, 0.5, 1.0):
                a = abs(angle)
                if angle > 0:
                    ok = mu > math.tan(a) * 0.9 - 0.04 * length
                    lo = min(0.1 + 0.25 * length * math.tan(a) / mu, 2.0)
                    hi = 2.0
                else:
                    ok = not (mu < 0.1 and length > 1.5)
                    lo = 0.1
                    hi = max(0.1, 2.0 - 1.5 * math.tan(a) * (1.1 - mu) - 0.1 * length)
                lo, hi = (
                    round(math.ceil(lo / 0.1 - 1e-9) * 0.1, 1),
                    round(math.floor(hi / 0.1 + 1e-9) * 0.1, 1),
                )
                ramp_rows.append(
                    {
                        "length_m": length, "angle_rad": angle, "mu": mu, "traversable": ok,
                        "min_safe_speed_mps": lo if ok else math.nan,
                        "max_safe_speed_mps": hi if ok else math.nan, "n_speeds": 20,
                    }
                )  # fmt: skip
    return ramp_rows
