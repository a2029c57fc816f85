"""The arc-speed table: how fast the arc trials took a bend and kept within delta.

A bend of the path (an arc of radius R turning by theta) is no sharp corner: the arc trials
(`trials.arc`, radius 0 the sharp corner) measured, per (theta, mu, R) and every delta up to
the runs' own, the largest speed at which it and every slower speed kept the vehicle within
delta (`data.labels.arc_labels`). The table answers a query with the least label over the
corners of the grid cell around it (no interpolation past what a trial drove), and nothing
(nan) outside the grid: below its lowest mu, radius or delta, or past its sharpest turn.
Above the highest mu, radius and delta the last row stands (more grip, a wider bend, more
room are no harder); below the gentlest turn the gentlest row stands.

The file is `arc_speeds.json` beside the networks, with its sha256; numpy only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from terrain_speed.artifacts import ProblemError, write_atomic

ARC_FILE = "arc_speeds.json"
FORMAT_VERSION = 1
AXES = ("turn_rad", "mu", "radius_m", "delta_m")


class ArcTableError(ProblemError):
    """An arc-speed file that is missing a field, corrupt or mismatched."""


def _cell(
    axis: np.ndarray, q: np.ndarray, below_stands: bool
) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray]:
    """Returns the grid indices bracketing each query (both the point's own on a grid value;
    the ends past the grid) and whether it lies below the grid where nothing stands there."""
    k = np.searchsorted(axis, q)  # axis[k-1] < q <= axis[k]
    hi = np.minimum(k, len(axis) - 1)
    on_grid = np.abs(axis[hi] - q) <= 1e-12 + 1e-9 * np.abs(q)
    lo = np.where(on_grid, hi, np.maximum(k - 1, 0))
    below = q < axis[0] * (1.0 - 1e-9)
    return (lo, hi), (np.zeros(q.shape, dtype=bool) if below_stands else below)


def _digest(body: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


@dataclasses.dataclass(frozen=True)
class ArcTable:
    """Max safe speed on a (turn, mu, radius, delta) grid (m/s; 0: no speed kept it)."""

    axes: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # ascending, per AXES
    speed_mps: np.ndarray  # (n_turn, n_mu, n_radius, n_delta)
    metadata: dict[str, Any]

    @classmethod
    def from_labels(cls, labels: pa.Table, metadata: dict[str, Any]) -> ArcTable:
        """Returns the table of `arc_labels` rows (every grid cell must be labelled)."""
        cols = {c: np.asarray(labels.column(c).to_numpy(), dtype=float) for c in AXES}
        axes = tuple(np.unique(cols[c]) for c in AXES)
        speed = np.full(tuple(len(a) for a in axes), np.nan)
        index = tuple(np.searchsorted(a, cols[c]) for a, c in zip(axes, AXES, strict=True))
        speed[index] = labels.column("max_safe_speed_mps").to_numpy()
        if np.isnan(speed).any():
            raise ArcTableError("arc labels: not every (turn, mu, radius, delta) is labelled")
        return cls(axes, speed, metadata)  # type: ignore[arg-type]

    def max_speed_mps(
        self, turn_rad: np.ndarray, mu: np.ndarray, radius_m: np.ndarray, delta_m: float
    ) -> np.ndarray:
        """Returns the least label over the grid cell around each query (nan outside)."""
        asked = (np.asarray(q, dtype=float) for q in (turn_rad, mu, radius_m))
        t, m, r = np.broadcast_arrays(*asked)
        table = self._at_delta(float(delta_m))
        if table is None:
            return np.full(t.shape, np.nan)
        (t_lo, t_hi), t_out = _cell(self.axes[0], t, below_stands=True)
        (m_lo, m_hi), m_out = _cell(self.axes[1], m, below_stands=False)
        (r_lo, r_hi), r_out = _cell(self.axes[2], r, below_stands=False)
        t_out |= t > self.axes[0][-1] * (1.0 + 1e-9)  # sharper than any trial
        n_mu, n_r = table.shape[1], table.shape[2]
        flat = table.ravel()
        least = np.full(t.shape, np.inf)
        for ti in (t_lo, t_hi):
            for mi in (m_lo, m_hi):
                row = (ti * n_mu + mi) * n_r
                np.minimum(least, flat.take(row + r_lo), out=least)
                np.minimum(least, flat.take(row + r_hi), out=least)
        bad = t_out | m_out | r_out | ~(np.isfinite(t) & np.isfinite(m) & np.isfinite(r))
        return np.where(bad, np.nan, least)

    def _at_delta(self, delta_m: float) -> np.ndarray | None:
        """Returns the table's least over the delta cell around `delta_m` (a 3-D table, cached
        per delta: a planner asks one), or None outside the grid."""
        cache: dict[float, np.ndarray | None] = self.__dict__.setdefault("_delta_cache", {})
        if delta_m not in cache:
            (lo, hi), out = _cell(self.axes[3], np.array([delta_m]), below_stands=False)
            ok = np.isfinite(delta_m) and not bool(out[0])
            cache[delta_m] = (
                np.ascontiguousarray(
                    np.minimum(self.speed_mps[..., int(lo[0])], self.speed_mps[..., int(hi[0])])
                )
                if ok
                else None
            )
        return cache[delta_m]

    def save(self, models_dir: Path) -> Path:
        """Writes `arc_speeds.json` (with the sha256 of its body) atomically."""
        body = {
            "format_version": FORMAT_VERSION,
            "axes": {c: a.tolist() for c, a in zip(AXES, self.axes, strict=True)},
            "max_safe_speed_mps": self.speed_mps.tolist(),
            "metadata": self.metadata,
        }
        path = Path(models_dir) / ARC_FILE
        write_atomic(path, json.dumps({**body, "sha256": _digest(body)}, indent=1) + "\n")
        return path


def load_arc_table(models_dir: Path) -> ArcTable | None:
    """Returns the table in `models_dir`, None if the set has none; raises ArcTableError on a
    corrupt, edited or mismatched file."""
    path = Path(models_dir) / ARC_FILE
    if not path.exists():
        return None
    try:
        raw = json.loads(path.read_text())
        body = {k: v for k, v in raw.items() if k != "sha256"}
        if raw.get("sha256") != _digest(body):
            raise ArcTableError(f"{path}: sha256: checksum mismatch; edited or corrupt")
        if body["format_version"] != FORMAT_VERSION:
            raise ArcTableError(f"{path}: format_version: {body['format_version']}, "
                                f"this code reads {FORMAT_VERSION}")  # fmt: skip
        axes = tuple(np.asarray(body["axes"][c], dtype=float) for c in AXES)
        speed = np.asarray(body["max_safe_speed_mps"], dtype=float)
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as err:
        raise ArcTableError(f"{path}: (file): unreadable arc-speed table: {err!r}") from None
    if speed.shape != tuple(len(a) for a in axes) or not np.all(np.isfinite(speed)):
        raise ArcTableError(f"{path}: max_safe_speed_mps: shape or values do not fit the axes")
    return ArcTable(axes, speed, dict(body.get("metadata", {})))  # type: ignore[arg-type]
