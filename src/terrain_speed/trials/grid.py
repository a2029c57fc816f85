"""What every trial grid shares: exact grid values, the combinations a grid sweeps, and the
value ranges common to several kinds."""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

from terrain_speed.vehicle.jackal import VehicleParams

MU_RANGE = (1e-3, 1.5)
SPEED_RANGE_MPS = (0.01, VehicleParams().top_speed_mps)
TURN_DEG_RANGE = (0, 179)


def exact(x: float) -> float:
    """Returns `x` rounded to 10 decimals, so grid values hash and compare stably."""
    return round(float(x), 10) + 0.0  # + 0.0 turns -0.0 into 0.0


def combinations(grid: Any) -> list[dict[str, float]]:
    """Returns every combination of a grid's list fields, in field order (the first varies
    slowest), each with the grid's single-valued fields; `turn_deg` also gives `turn_rad`."""
    fields = [f.name for f in dataclasses.fields(grid)]
    lists = [n for n in fields if isinstance(getattr(grid, n), tuple)]
    fixed = {n: getattr(grid, n) for n in fields if n not in lists}
    out = []
    for values in itertools.product(*(getattr(grid, n) for n in lists)):
        row = dict(zip(lists, values, strict=True))
        if "turn_deg" in row:
            row = {"turn_rad": exact(math.radians(row["turn_deg"])), **row}
        out.append({**row, **fixed})
    return out
