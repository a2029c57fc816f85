"""The training data: the label files of one labels directory, read and verified, and each
network's rows, inputs, targets, trained box and label grid.

Numpy only (no JAX): the CLI names a bad labels directory without starting the trainer.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from terrain_speed.artifacts import ProblemError, sha256_file
from terrain_speed.data.labels import FLAT_SPEED_MIN_DELTA_M, read_json
from terrain_speed.data.store import StoreError, read_table
from terrain_speed.learning.lookahead import load_lookahead
from terrain_speed.learning.model_files import LOOKAHEAD_FILE, NETWORK_INPUTS, ModelFileError
from terrain_speed.learning.network_specs import RAMP_SIGN, SPECS

FLAT_LABELS = "flat_labels.parquet"
RAMP_LABELS = "ramp_labels.parquet"
LABEL_FILES = (FLAT_LABELS, RAMP_LABELS, LOOKAHEAD_FILE)
# Labels' Parquet metadata keys copied into every model file (provenance of the sweep behind them).
PROVENANCE_KEYS = ("source_provenance_hash", "vehicle_hash", "mujoco_version", "package_version")


class TrainingError(ProblemError):
    """Labels that cannot be trained on: each line is 'file: field: reason'."""


@dataclasses.dataclass(frozen=True)
class Labels:
    """The label tables of one labels directory, with their checksums and provenance."""

    directory: Path
    flat: dict[str, np.ndarray]  # column -> (N,) values
    ramp: dict[str, np.ndarray]
    sha256: dict[str, str]  # file name -> sha256 of its bytes
    provenance: dict[str, dict[str, str]]  # file name -> PROVENANCE_KEYS found in its metadata


_FLAT_COLUMNS = ("turn_rad", "mu", "delta_m", "max_safe_speed_mps")
_RAMP_COLUMNS = (
    "length_m",
    "angle_rad",
    "mu",
    "traversable",
    "min_safe_speed_mps",
    "max_safe_speed_mps",
)


def load_labels(labels_dir: Path) -> Labels:
    """Reads and verifies flat_labels.parquet, ramp_labels.parquet and lookahead.json."""
    labels_dir = Path(labels_dir)
    problems: list[str] = []
    tables: dict[str, dict[str, np.ndarray]] = {}
    provenance: dict[str, dict[str, str]] = {}
    for file, columns in ((FLAT_LABELS, _FLAT_COLUMNS), (RAMP_LABELS, _RAMP_COLUMNS)):
        try:
            table, meta = read_table(labels_dir / file)
        except StoreError as err:
            problems.extend(err.problems)
            continue
        missing = [c for c in columns if c not in table.column_names]
        if missing:
            problems.append(f"{labels_dir / file}: columns: missing {missing}")
            continue
        if table.num_rows == 0:
            problems.append(f"{labels_dir / file}: (rows): the table is empty")
            continue
        tables[file] = {c: table.column(c).to_numpy(zero_copy_only=False) for c in columns}
        provenance[file] = {k: meta[k] for k in PROVENANCE_KEYS if k in meta}
    try:
        look = read_json(labels_dir / LOOKAHEAD_FILE)
        provenance[LOOKAHEAD_FILE] = {k: str(look[k]) for k in PROVENANCE_KEYS if k in look}
        load_lookahead(labels_dir / LOOKAHEAD_FILE)
    except StoreError as err:
        problems.extend(err.problems)
    except ModelFileError as err:
        problems.extend(err.problems)
    if problems:
        raise TrainingError(problems)
    return Labels(
        directory=labels_dir,
        flat=tables[FLAT_LABELS],
        ramp=tables[RAMP_LABELS],
        sha256={f: sha256_file(labels_dir / f) for f in LABEL_FILES},
        provenance=provenance,
    )


def flat_speed_rows(labels: Labels) -> np.ndarray:
    """Returns which flat label rows the flat speed network learns from (delta >=
    FLAT_SPEED_MIN_DELTA_M; below it nearly every bend is 0.0, and only flat_feasible learns)."""
    return labels.flat["delta_m"] >= FLAT_SPEED_MIN_DELTA_M - 1e-9


def network_data(name: str, labels: Labels) -> tuple[np.ndarray, np.ndarray]:
    """Returns a network's raw inputs (N, 3) in NETWORK_INPUTS order and targets (N,)."""
    spec = SPECS[name]
    if name in ("flat", "flat_feasible"):
        t = labels.flat
        x = np.stack([t["mu"], t["turn_rad"], t["delta_m"]], axis=1)
        if name == "flat_feasible":  # 1: some tested speed was safe
            return x.astype(np.float64), (t["max_safe_speed_mps"] > 0.0).astype(np.float64)
        # A label of 0.0 (even the slowest speed failed) becomes the output floor: the closest
        # the network can get; evaluation still counts it against the measured 0.0, and
        # flat_feasible learns it.
        keep = flat_speed_rows(labels)
        y = np.clip(t["max_safe_speed_mps"][keep], *spec.output_range_mps)
        return x[keep].astype(np.float64), y.astype(np.float64)
    r = labels.ramp
    if name == "traversability":
        x = np.stack([r["length_m"], r["angle_rad"], r["mu"]], axis=1)
        return x.astype(np.float64), r["traversable"].astype(np.float64)
    sign = RAMP_SIGN[name]
    keep = (np.sign(r["angle_rad"]) == sign) & r["traversable"].astype(bool)
    keep &= np.isfinite(r[spec.target])
    x = np.stack([r["mu"][keep], r["angle_rad"][keep], r["length_m"][keep]], axis=1)
    return x.astype(np.float64), np.clip(r[spec.target][keep], *spec.output_range_mps).astype(
        np.float64
    )


def domain_of(name: str, x_raw: np.ndarray) -> dict[str, list[float]]:
    """Returns the trained box of a network's raw inputs ("angle_rad_abs" = |angle_rad|)."""
    out: dict[str, list[float]] = {}
    for i, key in enumerate(NETWORK_INPUTS[name]):
        col = x_raw[:, i]
        if key == "angle_rad":
            col = np.abs(col)
            key = "angle_rad_abs"
        out[key] = [float(col.min()), float(col.max())]
    return out


def grid_of(name: str, x_raw: np.ndarray) -> dict[str, list[float]]:
    """Returns the label grid of a ramp network's raw inputs, as the network is queried
    (the bound networks take |angle_rad|), for the corner guard; flat and flat_feasible: none
    (their inputs are queried as they come)."""
    if name in ("flat", "flat_feasible"):
        return {}
    out: dict[str, list[float]] = {}
    for i, key in enumerate(NETWORK_INPUTS[name]):
        col = x_raw[:, i]
        if key == "angle_rad" and name != "traversability":
            col = np.abs(col)
        out[key] = sorted({round(float(v), 10) for v in col})
    return out
