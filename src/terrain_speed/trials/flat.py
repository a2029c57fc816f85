"""The flat-turn trial (section V-B-1): a straight leg, a turn to the left, a straight leg,
on one friction and open ground (no walls).

A run records its maximum deviation, so one run at delta = 4 m can be judged against any
smaller delta (`data.labels`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from terrain_speed.trials.grid import MU_RANGE, SPEED_RANGE_MPS, TURN_DEG_RANGE, combinations
from terrain_speed.trials.kind import Row
from terrain_speed.trials.runner import course_kind
from terrain_speed.world.course import Course, build_course
from terrain_speed.world.course_schema import parse_course

INPUT_COLUMNS = ("turn_rad", "turn_deg", "mu", "speed_mps", "delta_m")


@dataclasses.dataclass(frozen=True)
class FlatTrial:
    """Straight leg, a turn of `turn_rad` to the left, straight leg to the goal."""

    turn_rad: float
    mu: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        return build_course(parse_course(self.spec()))

    def spec(self) -> dict[str, Any]:
        """Returns the trial's course file contents."""
        corner = (self.leg_m, 0.0)
        goal = (
            self.leg_m + self.leg_m * math.cos(self.turn_rad),
            self.leg_m * math.sin(self.turn_rad),
        )
        return {
            "name": f"flat_turn_{math.degrees(self.turn_rad):.0f}deg_mu{self.mu:g}",
            "friction": self.mu,
            "deviation_m": self.delta_m,
            "walls": False,
            "paths": [{"name": "trial", "waypoints": [[0.0, 0.0], list(corner), list(goal)]}],
        }


@dataclasses.dataclass(frozen=True)
class FlatGrid:
    """Flat-turn trials (section V-B-1): every turn x mu x speed, all run at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, then mu, then speed)."""
        return combinations(self)


def flat_trial(row: Row) -> FlatTrial:
    """Returns the flat trial of a grid row."""
    return FlatTrial(row["turn_rad"], row["mu"], row["speed_mps"], row["delta_m"])


FLAT = course_kind(
    "flat",
    FlatTrial,
    FlatGrid,
    INPUT_COLUMNS,
    flat_trial,
    ranges=(("mu", *MU_RANGE), ("speed_mps", *SPEED_RANGE_MPS), ("turn_deg", *TURN_DEG_RANGE)),
    for_models=True,
)
