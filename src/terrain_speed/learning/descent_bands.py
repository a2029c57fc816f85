"""The descent fast-band table: from which speed the ramp trials crossed a steep descent at
every faster speed.

Short steep descents flip at middle speeds and are crossed slow and fast: a vehicle that
leaves the crest fast enough lands past the slope. The ramp labels keep the slow run (a
descent's bound is a maximum); `data.labels.descent_band_labels` keeps the fast one per grid
descent, robust as the descent labels are (the cell and its next longer and next steeper
neighbours). The table answers a query with the highest label over the grid corners around
it, and nothing (nan) where a corner has no fast band or the query is past the grid on the
harder side (longer, steeper or more slippery than trained); on the easier side (shorter,
shallower, more grip) it is clamped to the grid's edge, as the networks are.

The file is `descent_bands.json` beside the networks, with its sha256; numpy only.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from terrain_speed.artifacts import ProblemError, read_sealed_json, write_sealed_json

DESCENT_FILE = "descent_bands.json"
FORMAT_VERSION = 1
AXES = ("length_m", "angle_rad", "mu")  # angle as a magnitude: descents only
HARDER_UP = (True, True, False)  # per axis: whether a larger value is the harder side


class DescentBandsError(ProblemError):
    """A descent-band file that is missing a field, corrupt or mismatched."""


def _corners(axis: np.ndarray, x: float, harder_up: bool) -> list[int] | None:
    """Returns the grid indices around x on one axis (one where x is on a grid value or
    clamped at the easier end), None past the harder end or for a non-finite x."""
    if not math.isfinite(x):
        return None
    tol = 1e-9 * max(1.0, abs(x))
    if x < axis[0] - tol:
        return None if not harder_up else [0]
    if x > axis[-1] + tol:
        return None if harder_up else [len(axis) - 1]
    k = int(np.searchsorted(axis, x - tol))
    if abs(axis[k] - x) <= tol:
        return [k]
    return [k - 1, k]


@dataclasses.dataclass(frozen=True)
class DescentBands:
    """Lowest speed of a descent's fast band on a (length, |angle|, mu) grid (m/s; nan: none)."""

    axes: tuple[np.ndarray, np.ndarray, np.ndarray]  # ascending, per AXES
    fast_min_mps: np.ndarray  # (n_length, n_angle, n_mu)
    metadata: dict[str, Any]

    @classmethod
    def from_labels(cls, labels: pa.Table, metadata: dict[str, Any]) -> DescentBands:
        """Returns the table of `descent_band_labels` rows, on the product of their lengths,
        angles and mus (a cell without a row has no fast band)."""
        cols = {
            "length_m": np.asarray(labels.column("length_m").to_numpy(), dtype=float),
            "angle_rad": np.abs(np.asarray(labels.column("angle_rad").to_numpy(), dtype=float)),
            "mu": np.asarray(labels.column("mu").to_numpy(), dtype=float),
        }
        axes = tuple(np.unique(cols[c]) for c in AXES)
        fast = np.full(tuple(len(a) for a in axes), np.nan)  # a cell no trial ran: no band
        index = tuple(np.searchsorted(a, cols[c]) for a, c in zip(axes, AXES, strict=True))
        fast[index] = labels.column("fast_min_speed_mps").to_numpy()
        return cls(axes, fast, metadata)  # type: ignore[arg-type]

    def fast_min_speed_mps(self, length_m: float, angle_rad: float, mu: float) -> float:
        """Returns the lowest speed from which the trials around the descent crossed it at
        every faster speed (the highest over the grid corners), nan if none vouch for one."""
        query = (length_m, abs(angle_rad), mu)
        around = [
            _corners(axis, x, up) for axis, x, up in zip(self.axes, query, HARDER_UP, strict=True)
        ]
        if any(a is None for a in around):
            return math.nan
        cell = self.fast_min_mps[np.ix_(*around)]  # type: ignore[arg-type]
        return math.nan if np.isnan(cell).any() else float(cell.max())

    def save(self, models_dir: Path) -> Path:
        """Writes `descent_bands.json` (with the sha256 of its body) atomically."""
        body = {
            "format_version": FORMAT_VERSION,
            "axes": {c: a.tolist() for c, a in zip(AXES, self.axes, strict=True)},
            "fast_min_speed_mps": [
                None if math.isnan(v) else v for v in self.fast_min_mps.ravel().tolist()
            ],
            "metadata": self.metadata,
        }
        return write_sealed_json(Path(models_dir) / DESCENT_FILE, body)


def load_descent_bands(models_dir: Path) -> DescentBands | None:
    """Returns the table in `models_dir`, None if the set has none; raises DescentBandsError
    on a corrupt, edited or mismatched file."""
    path = Path(models_dir) / DESCENT_FILE
    if not path.exists():
        return None
    body = read_sealed_json(path, FORMAT_VERSION, DescentBandsError, "descent-band table")
    try:
        axes = tuple(np.asarray(body["axes"][c], dtype=float) for c in AXES)
        values = [math.nan if v is None else float(v) for v in body["fast_min_speed_mps"]]
        fast = np.asarray(values, dtype=float).reshape(tuple(len(a) for a in axes))
    except (KeyError, TypeError, ValueError) as err:
        raise DescentBandsError(f"{path}: (file): unreadable descent-band table: {err!r}") from None
    finite = fast[np.isfinite(fast)]
    if np.any(finite <= 0.0):
        raise DescentBandsError(f"{path}: fast_min_speed_mps: a speed is not positive")
    return DescentBands(axes, fast, dict(body.get("metadata", {})))  # type: ignore[arg-type]
