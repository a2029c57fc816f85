"""The ramp trial (section V-C-1): a run-up, a ramp at a signed angle, a run-out, on one
friction and open ground (no walls)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from terrain_speed.control.speed_interface import RAMP_RUN_OUT_M
from terrain_speed.trials.grid import MU_RANGE, SPEED_RANGE_MPS, combinations
from terrain_speed.trials.kind import Row
from terrain_speed.trials.runner import course_kind
from terrain_speed.world.course import Course, build_course
from terrain_speed.world.course_schema import parse_course

INPUT_COLUMNS = ("length_m", "angle_rad", "mu", "speed_mps", "delta_m")


@dataclasses.dataclass(frozen=True)
class RampTrial:
    """Run-up, a ramp of `length_m` along the slope at signed `angle_rad`, run-out."""

    length_m: float
    angle_rad: float
    mu: float
    speed_mps: float
    delta_m: float = 1.0
    run_up_m: float = 1.5
    run_out_m: float = RAMP_RUN_OUT_M

    def course(self) -> Course:
        """Returns the trial's course (starting raised when the ramp descends)."""
        return build_course(parse_course(self.spec()))

    def spec(self) -> dict[str, Any]:
        """Returns the trial's course file contents."""
        run = self.length_m * math.cos(self.angle_rad)
        end = self.run_up_m + run + self.run_out_m
        rise = self.length_m * math.sin(self.angle_rad)
        ramp = {"at_m": self.run_up_m, "length_m": self.length_m, "angle_rad": self.angle_rad}
        return {
            "name": f"ramp_{self.length_m:g}m_{self.angle_rad:+g}rad_mu{self.mu:g}",
            "friction": self.mu,
            "deviation_m": self.delta_m,
            "walls": False,
            "start_elevation_m": max(0.0, -rise),
            "paths": [{"name": "trial", "waypoints": [[0.0, 0.0], [end, 0.0]], "ramps": [ramp]}],
        }


@dataclasses.dataclass(frozen=True)
class RampGrid:
    """Ramp trials (section V-C-1): every length x signed angle x mu x speed."""

    length_m: tuple[float, ...]
    angle_rad: tuple[float, ...]
    mu: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 1.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (length, angle, mu, speed)."""
        return combinations(self)


def ramp_trial(row: Row) -> RampTrial:
    """Returns the ramp trial of a grid row."""
    return RampTrial(row["length_m"], row["angle_rad"], row["mu"], row["speed_mps"], row["delta_m"])


def angle_problems(where: str, values: Mapping[str, Any]) -> list[str]:
    """Returns a line for every grid angle that is zero (no ramp) or steeper than 1 rad."""
    return [
        f"{where}.angle_rad: {v} must be nonzero and within +-1"
        for v in values.get("angle_rad", ())
        if v == 0.0 or abs(v) > 1.0
    ]


RAMP = course_kind(
    "ramp",
    RampTrial,
    RampGrid,
    INPUT_COLUMNS,
    ramp_trial,
    ranges=(("mu", *MU_RANGE), ("speed_mps", *SPEED_RANGE_MPS)),
    check=angle_problems,
    for_models=True,
)


def descent_problems(where: str, values: Mapping[str, Any]) -> list[str]:
    """Returns a line for every grid angle that is not a descent steeper than 0, within 1 rad."""
    return [
        f"{where}.angle_rad: {v} must be a descent, within [-1, 0)"
        for v in values.get("angle_rad", ())
        if not -1.0 <= v < 0.0
    ]


# The ramp trial on descents only, at lengths between the ramp grid's: the descent fast-band
# table's data (`learning.descent_bands`), which the ramp networks are not trained on.
DESCENT = dataclasses.replace(RAMP, name="descent", check=descent_problems)
