"""The patch trial (beyond the paper): a flat trial whose corner lies on a square patch of
lower friction."""

from __future__ import annotations

import dataclasses
import math

from terrain_speed.trials.flat import FlatTrial
from terrain_speed.trials.grid import MU_RANGE, SPEED_RANGE_MPS, TURN_DEG_RANGE, combinations
from terrain_speed.trials.kind import Row
from terrain_speed.trials.runner import course_kind
from terrain_speed.world.course import Course, build_course
from terrain_speed.world.course_schema import parse_course

INPUT_COLUMNS = ("turn_rad", "turn_deg", "mu", "floor_mu", "patch_m", "speed_mps", "delta_m")


@dataclasses.dataclass(frozen=True)
class PatchTrial:
    """A flat trial whose corner lies on a patch of lower friction (beyond the paper).

    `FlatTrial`'s leg, turn of `turn_rad` and leg on `floor_mu`, with a square of `mu` and
    half-size `patch_m` centred on the corner, its sides along the first leg: the vehicle
    meets the patch `patch_m` before the corner and is off it within `patch_m` of the corner
    along the first leg's heading. The flat trials have one mu everywhere; these measure
    what a corner on a small patch does, for study (no model trains on them; few corners
    of random courses lie on such a patch, docs/reliability.md "the patch trials").
    """

    turn_rad: float
    mu: float
    floor_mu: float
    patch_m: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        flat = FlatTrial(self.turn_rad, self.floor_mu, self.speed_mps, self.delta_m, self.leg_m)
        spec = flat.spec()
        h, x = self.patch_m, self.leg_m
        spec["name"] = (
            f"patch_turn_{math.degrees(self.turn_rad):.0f}deg_mu{self.mu:g}_"
            f"floor{self.floor_mu:g}_{2 * h:g}m"
        )
        spec["zones"] = [
            {"friction": self.mu, "polygon": [[x - h, -h], [x + h, -h], [x + h, h], [x - h, h]]}
        ]
        return build_course(parse_course(spec))


@dataclasses.dataclass(frozen=True)
class PatchGrid:
    """Patch trials (`PatchTrial`): every turn x patch mu x floor mu x patch size x speed,
    all run at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    floor_mu: tuple[float, ...]
    patch_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, mu, floor mu, patch, speed)."""
        return combinations(self)


def patch_trial(row: Row) -> PatchTrial:
    """Returns the patch trial of a grid row."""
    return PatchTrial(
        row["turn_rad"], row["mu"], row["floor_mu"], row["patch_m"], row["speed_mps"],
        row["delta_m"],
    )  # fmt: skip


PATCH = course_kind(
    "patch",
    PatchTrial,
    PatchGrid,
    INPUT_COLUMNS,
    patch_trial,
    ranges=(
        ("mu", *MU_RANGE),
        ("floor_mu", *MU_RANGE),
        ("patch_m", 0.05, 20.0),
        ("speed_mps", *SPEED_RANGE_MPS),
        ("turn_deg", *TURN_DEG_RANGE),
    ),
)
