"""The look-ahead table at run time: the reaction distance by mu bin (Table I) and the
measured stopping distances behind it, read from `lookahead.json`."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from terrain_speed.artifacts import sha256_file
from terrain_speed.learning.model_files import ModelFileError


@dataclasses.dataclass(frozen=True)
class LookaheadTable:
    """The reaction distance by mu bin (Table I, from measured stopping distances)."""

    mu_min: tuple[float, ...]  # bins sorted by mu_min, descending
    mu_max: tuple[float, ...]  # math.inf for the open top bin
    lookahead_m: tuple[float, ...]
    rule: str
    # The measured stopping distances behind the table: (mu, distance) ascending in mu, from
    # `stop_speed_mps` (the "stopping" list and "speed_mps" of lookahead.json).
    stopping: tuple[tuple[float, float], ...] = ()
    stop_speed_mps: float = 2.0

    def lookahead_m_at(self, mu: float) -> float:
        """Returns the look-ahead of the bin holding `mu` (outside every bin: the nearest end)."""
        for lo, d in zip(self.mu_min, self.lookahead_m, strict=True):
            if mu >= lo:
                return d
        return self.lookahead_m[-1]  # below every bin: the most slippery bin's (longest) distance

    def stopping_distance_m_at(self, mu: float) -> float:
        """Returns the stopping distance from `stop_speed_mps` at `mu`, log-log interpolated.

        Outside the measured mus the nearest end's distance is used, scaled as 1/mu below the
        lowest (d = v^2 / (2 mu g) for a sliding stop): never shorter than measured.
        """
        if not self.stopping:
            raise ModelFileError("lookahead.json: stopping: no measured stopping distances")
        mus = [m for m, _ in self.stopping]
        ds = [d for _, d in self.stopping]
        if mu <= mus[0]:
            return ds[0] * mus[0] / mu
        if mu >= mus[-1]:
            return ds[-1]
        return float(10 ** np.interp(math.log10(mu), np.log10(mus), np.log10(ds)))

    def braking_decel_mps2_at(self, mu: float) -> float:
        """Returns the mean deceleration of a stop from `stop_speed_mps`: v^2 / (2 d_stop)."""
        return self.stop_speed_mps**2 / (2.0 * self.stopping_distance_m_at(mu))


def load_lookahead(path: Path, expected_sha256: str | None = None) -> LookaheadTable:
    """Reads `lookahead.json` (the labels' copy), checking its sha256 when one is given."""
    path = Path(path)
    if not path.exists():
        raise ModelFileError(f"{path}: (file): no such file")
    if expected_sha256 is not None and sha256_file(path) != expected_sha256:
        raise ModelFileError(
            f"{path}: (file): sha256 differs from the one the models were trained with"
        )
    try:
        obj = json.loads(path.read_text())
        bins = sorted(obj["bins"], key=lambda b: -float(b["mu_min"] or 0.0))
        table = LookaheadTable(
            mu_min=tuple(float(b["mu_min"] or 0.0) for b in bins),
            mu_max=tuple(math.inf if b["mu_max"] is None else float(b["mu_max"]) for b in bins),
            lookahead_m=tuple(float(b["lookahead_m"]) for b in bins),
            rule=str(obj.get("rule", "")),
            stopping=tuple(sorted((float(m), float(d)) for m, d in obj.get("stopping", []))),
            stop_speed_mps=float(obj.get("speed_mps", 2.0)),
        )
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as err:
        raise ModelFileError(f"{path}: bins: unreadable look-ahead table: {err!r}") from None
    if not all(m > 0 and d > 0 and math.isfinite(m + d) for m, d in table.stopping):
        raise ModelFileError(f"{path}: stopping: every (mu, distance) must be positive and finite")
    if not table.lookahead_m or not all(d > 0 and math.isfinite(d) for d in table.lookahead_m):
        raise ModelFileError(f"{path}: bins: need at least one bin with a positive lookahead_m")
    return table
