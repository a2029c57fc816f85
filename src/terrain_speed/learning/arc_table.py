"""The arc-speed table: how fast the arc trials took a bend and kept within delta.

A bend of the path (an arc of radius R turning by theta) is no sharp corner: the arc trials
(`trials.arc`, radius 0 the sharp corner) measured, per (theta, mu, R) and every delta up to
the runs' own, the largest speed at which it and every slower speed kept the vehicle within
delta (`data.labels.arc_labels`). The table answers a query with the least label over the
corners of the grid cell around it (no interpolation past what a trial drove), and nothing
(nan) outside the grid: below its lowest mu, radius or delta, or past its sharpest turn.
Above the highest mu, radius and delta the last row stands (more grip, a wider bend, more
room are no harder); below the gentlest turn the gentlest row stands.

The file is `arc_speeds.json` beside the networks, with its sha256; numpy only. The crawl
trials' table (`crawl_speeds.json`) is the same table over the speeds up to the slowest flat
speed, on ice below the flat grid: it vouches for the turns there the flat network cannot.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from terrain_speed.artifacts import ProblemError, read_sealed_json, write_sealed_json

ARC_FILE = "arc_speeds.json"
CRAWL_FILE = "crawl_speeds.json"  # the same table of the crawl trials (`trials.arc.CRAWL`)
FORMAT_VERSION = 1
AXES = ("turn_rad", "mu", "radius_m", "delta_m")


class ArcTableError(ProblemError):
    """An arc-speed file that is missing a field, corrupt or mismatched."""


def _dual_edges(axis: np.ndarray) -> np.ndarray:
    """Returns the edges of the axis's dual grid: each value's own cell (within a rounding
    tolerance) and the gaps between them, in order; `np.searchsorted` against them gives
    1 + 2k on value k, 2k between values k - 1 and k, 0 below the grid, 2n above it."""
    tol = 1e-12 + 1e-9 * np.abs(axis)
    return np.column_stack((axis - tol, axis + tol)).ravel()


def _dual_least(table: np.ndarray) -> np.ndarray:
    """Returns the least label over each dual-grid cell of a 3-D table (a value's own, or the
    two values around a gap, per axis), with one more cell per axis holding nan: a query is
    then one lookup."""
    brackets = []
    for n in table.shape:
        d = np.arange(2 * n - 1)
        brackets.append((d // 2, (d + 1) // 2))
    least = np.full(tuple(2 * n for n in table.shape), np.nan)
    inner = least[:-1, :-1, :-1]
    inner[...] = np.inf
    for a in brackets[0]:
        for b in brackets[1]:
            for c in brackets[2]:
                np.minimum(inner, table[np.ix_(a, b, c)], out=inner)
    return np.ascontiguousarray(least)


def _dual_cells(n: int, below_stands: bool, above_stands: bool) -> np.ndarray:
    """Returns the dual cell of each `searchsorted` answer on an n-value axis: the gentlest
    or last value's own past an end where it stands, the nan cell (2n - 1) where not."""
    cells = np.arange(-1, 2 * n)  # 2k + 1 -> 2k, 2k -> 2k - 1
    cells[0] = 0 if below_stands else 2 * n - 1
    cells[-1] = 2 * n - 2 if above_stands else 2 * n - 1
    return cells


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
        self, turn_rad: np.ndarray, mu: np.ndarray | float, radius_m: np.ndarray, delta_m: float
    ) -> np.ndarray:
        """Returns the least label over the grid cell around each query (nan outside)."""
        t, m, r = (np.asarray(q, dtype=float) for q in (turn_rad, mu, radius_m))
        dual = self._at_delta(float(delta_m))
        if dual is None:
            return np.full(np.broadcast(t, m, r).shape, np.nan)
        (te, tc), (me, mc), (re_, rc) = self._dual_lookups(dual.shape)
        cell = (
            tc.take(np.searchsorted(te, t))
            + mc.take(np.searchsorted(me, m))
            + rc.take(np.searchsorted(re_, r))
        )
        least = dual.ravel().take(cell)  # the queries broadcast (one mu for many turns)
        finite = np.isfinite(t + m + r)
        return least if finite.all() else np.where(finite, least, np.nan)

    def prepared(
        self,
        mu: np.ndarray | float,
        radius_m: np.ndarray,
        delta_m: float,
        cap_mps: float = math.inf,
        bends_only: bool = False,
    ) -> Callable[[np.ndarray, np.ndarray | slice], np.ndarray]:
        """Returns `max_speed_mps` for fixed (mu, radius) points, capped at `cap_mps`:
        f(turn_rad, idx) answers points idx at turns turn_rad (as many), as
        min(`max_speed_mps`, cap) would, bit for bit, but nan at turns <= 0 if `bends_only`
        (no bend). Each point's answer is a step function of the turn, tabled once: a query
        is one search and one lookup."""
        m, r = np.asarray(mu, dtype=float), np.asarray(radius_m, dtype=float)
        steps = self._turn_steps(float(delta_m), float(cap_mps), bends_only)
        if steps is None:
            return lambda turn, idx: np.full(np.shape(turn), np.nan)
        edges, flat, width = steps
        _, (me, mc), (re_, rc) = self._dual_lookups(tuple(2 * len(a) for a in self.axes[:3]))
        row = mc.take(np.searchsorted(me, m)) + rc.take(np.searchsorted(re_, r))
        nan_row = len(flat) // width - 1
        offsets = np.where(np.isfinite(m + r), row, nan_row) * width  # one mu broadcasts

        def answer(turn_rad: np.ndarray, idx: np.ndarray | slice) -> np.ndarray:
            return flat.take(offsets[idx] + np.searchsorted(edges, turn_rad))

        return answer

    def _turn_steps(
        self, delta_m: float, cap_mps: float, bends_only: bool
    ) -> tuple[np.ndarray, np.ndarray, int] | None:
        """Returns (edges, table, width): the answer at (mu, radius) dual cell f and turn t is
        table[f * width + searchsorted(edges, t)], capped at `cap_mps`; the last row and the
        end columns (turns of -inf, +inf or nan; with `bends_only` every turn <= 0) are nan
        (cached per delta, cap and bends_only), or None outside the grid."""
        cache: dict[tuple[float, float, bool], Any] = self.__dict__.setdefault("_steps_cache", {})
        key = (delta_m, cap_mps, bends_only)
        if key not in cache:
            dual = self._at_delta(delta_m)
            if dual is None:
                cache[key] = None
            else:
                (te, tc), _, _ = self._dual_lookups(dual.shape)
                cells = dual.reshape(dual.shape[0], -1)  # (turn cell, mu cell x radius cell)
                low = [-math.inf, 0.0] if bends_only else [-math.inf]
                table = np.full((cells.shape[1] + 1, len(tc) + len(low) + 1), np.nan)
                table[:-1, len(low) : -1] = np.minimum(cells[tc // cells.shape[1]].T, cap_mps)
                edges = np.concatenate((low, te, [math.inf]))  # nan sorts past inf
                cache[key] = (edges, table.ravel(), table.shape[1])
        return cache[key]  # type: ignore[no-any-return]

    def _dual_lookups(self, shape: tuple[int, ...]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Returns per axis (turn, mu, radius) the dual edges and the flat offset of each
        `searchsorted` answer's cell: below the gentlest turn its row stands, below the
        lowest mu or radius nothing does (nan), above them the last stands, and a turn
        sharper than any trial has none (built once: the grid is fixed)."""
        cached: list[tuple[np.ndarray, np.ndarray]] | None = self.__dict__.get("_lookups")
        if cached is not None:
            return cached
        strides = (shape[1] * shape[2], shape[2], 1)
        stands = ((True, False), (False, True), (False, True))
        out = []
        for axis, stride, (below, above) in zip(self.axes[:3], strides, stands, strict=True):
            cells = _dual_cells(len(axis), below, above)
            out.append((_dual_edges(axis), cells * stride))
        self.__dict__["_lookups"] = out
        return out

    def _at_delta(self, delta_m: float) -> np.ndarray | None:
        """Returns the least label over each dual-grid cell of (turn, mu, radius) at the delta
        cell around `delta_m` (cached per delta: a planner asks one), or None outside the
        grid."""
        cache: dict[float, np.ndarray | None] = self.__dict__.setdefault("_delta_cache", {})
        if delta_m not in cache:
            axis = self.axes[3]
            i = int(np.searchsorted(_dual_edges(axis), delta_m))
            d = int(_dual_cells(len(axis), False, True)[i])
            if np.isfinite(delta_m) and d < 2 * len(axis) - 1:  # not below the grid
                lo, hi = d // 2, (d + 1) // 2
                cache[delta_m] = _dual_least(
                    np.minimum(self.speed_mps[..., lo], self.speed_mps[..., hi])
                )
            else:
                cache[delta_m] = None
        return cache[delta_m]

    def save(self, models_dir: Path, file: str = ARC_FILE) -> Path:
        """Writes `file` (`arc_speeds.json`; with the sha256 of its body) atomically."""
        body = {
            "format_version": FORMAT_VERSION,
            "axes": {c: a.tolist() for c, a in zip(AXES, self.axes, strict=True)},
            "max_safe_speed_mps": self.speed_mps.tolist(),
            "metadata": self.metadata,
        }
        return write_sealed_json(Path(models_dir) / file, body)


def load_arc_table(models_dir: Path, file: str = ARC_FILE) -> ArcTable | None:
    """Returns the table `file` in `models_dir`, None if the set has none; raises
    ArcTableError on a corrupt, edited or mismatched file."""
    path = Path(models_dir) / file
    if not path.exists():
        return None
    body = read_sealed_json(path, FORMAT_VERSION, ArcTableError, "arc-speed table")
    try:
        axes = tuple(np.asarray(body["axes"][c], dtype=float) for c in AXES)
        speed = np.asarray(body["max_safe_speed_mps"], dtype=float)
    except (KeyError, TypeError, ValueError) as err:
        raise ArcTableError(f"{path}: (file): unreadable arc-speed table: {err!r}") from None
    if speed.shape != tuple(len(a) for a in axes) or not np.all(np.isfinite(speed)):
        raise ArcTableError(f"{path}: max_safe_speed_mps: shape or values do not fit the axes")
    return ArcTable(axes, speed, dict(body.get("metadata", {})))  # type: ignore[arg-type]
