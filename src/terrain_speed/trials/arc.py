"""The arc trial (beyond the paper): a flat trial whose turn is an arc of a given radius."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from terrain_speed.trials.flat import FlatTrial
from terrain_speed.trials.grid import MU_RANGE, SPEED_RANGE_MPS, TURN_DEG_RANGE, combinations
from terrain_speed.trials.kind import Row
from terrain_speed.trials.runner import course_kind
from terrain_speed.world.course import Course, build_course
from terrain_speed.world.course_schema import parse_course
from terrain_speed.world.geometry import arc_points

INPUT_COLUMNS = ("turn_rad", "turn_deg", "mu", "radius_m", "speed_mps", "delta_m")


@dataclasses.dataclass(frozen=True)
class ArcTrial:
    """A flat trial whose turn is an arc (beyond the paper): a leg, an arc of `radius_m`
    turning by `turn_rad` to the left (waypoints 0.2 m apart on it), a leg; radius 0 is
    `FlatTrial`'s sharp corner. Paths from a path planner round their corners so; the arc
    trials' labels are the planner's arc-speed table."""

    turn_rad: float
    mu: float
    radius_m: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        flat = FlatTrial(self.turn_rad, self.mu, self.speed_mps, self.delta_m, self.leg_m)
        spec = flat.spec()
        if self.radius_m > 0.0:
            arc = arc_points(np.array([self.leg_m, 0.0]), np.array([1.0, 0.0]), self.turn_rad,
                             self.radius_m, 0.2)  # fmt: skip
            out = np.array([math.cos(self.turn_rad), math.sin(self.turn_rad)])
            waypoints = [[0.0, 0.0], *arc.tolist(), (arc[-1] + self.leg_m * out).tolist()]
            spec["paths"][0]["waypoints"] = waypoints
        spec["name"] = (
            f"arc_turn_{math.degrees(self.turn_rad):.0f}deg_r{self.radius_m:g}_mu{self.mu:g}"
        )
        return build_course(parse_course(spec))


@dataclasses.dataclass(frozen=True)
class ArcGrid:
    """Arc trials (`ArcTrial`): every turn x mu x radius x speed, at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    radius_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, mu, radius, speed)."""
        return combinations(self)


def arc_trial(row: Row) -> ArcTrial:
    """Returns the arc trial of a grid row."""
    return ArcTrial(row["turn_rad"], row["mu"], row["radius_m"], row["speed_mps"], row["delta_m"])


ARC = course_kind(
    "arc",
    ArcTrial,
    ArcGrid,
    INPUT_COLUMNS,
    arc_trial,
    ranges=(
        ("mu", *MU_RANGE),
        ("radius_m", 0.0, 50.0),
        ("speed_mps", *SPEED_RANGE_MPS),
        ("turn_deg", *TURN_DEG_RANGE),
    ),
    for_models=True,  # the arc-speed table (`learning.arc_table`)
)


# The arc trial at the crawl: sharp corners on ice below the flat grid's mu, at speeds up to
# its slowest, where the flat network's speed scales under it (`learning.arc_table`'s crawl
# table). Its own sweep, so that its slower speeds do not enter the arc labels: a corner
# taken slower is cut deeper (pure pursuit turns inside it), so "every slower speed held"
# would fail at narrow delta for speeds no bend is taken at.
CRAWL = dataclasses.replace(ARC, name="crawl")
