"""The planner's decision trace: one `TickDecision` per control tick, and the run's events."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from terrain_speed.control.speed_interface import SpeedPrediction

# The bound that set a tick's commanded speed (the trace's `bound` column).
BOUND_FLAT = "flat"  # the flat network's speed, taken as predicted
BOUND_HOLD = "alignment_hold"  # a faster flat speed withheld by the alignment check (eq. 4)
BOUND_UPHILL = "uphill_min"  # raised to the uphill minimum of a ramp ahead
BOUND_UPHILL_MAX = "uphill_max"  # lowered to the uphill maximum of a climb ahead (beyond paper)
BOUND_DOWNHILL = "downhill_max"  # lowered to the downhill maximum of a ramp ahead
BOUND_HALT = "halt"  # stopping for good (no traversable path, or a lasting fault)
BOUND_FALLBACK = "fallback"  # stopping this tick: an input or a prediction was not finite
BOUND_TRACTION = "traction"  # a faster speed approached at the traction-limited rate
BOUND_RAMP_ENTRY = "ramp_entry"  # crawling onto a ramp the vehicle is not lined up with
BOUND_STALE = "stale_pose"  # slowed (or stopped) because the pose is old (odometry dropout)
BOUND_SWITCH = "switch"  # braking to the creep speed before switching paths (beyond paper)
BOUND_RUNAWAY = "runaway"  # stopping: pushed faster than commanded on split mu (beyond paper)


@dataclasses.dataclass(slots=True)
class TickDecision:
    """What the planner decided at one tick, and why (a row of the decision trace)."""

    time_s: float
    path: int  # the active path's index in the course
    s_m: float  # arc length of the vehicle's nearest point on it (nan: a stop)
    speed_mps: float  # measured forward speed
    mu: float  # the friction the flat speed was planned with
    lookahead_m: float  # Table I's look-ahead, or the braking horizon
    theta_rad: float  # the binding turn angle (eq. 3)
    flat_value_mps: float  # the flat prediction: adjusted value, mean and sigma (V-D)
    flat_mean_mps: float
    flat_std_mps: float
    flat_in_domain: bool
    aligned_ticks: int  # eq. 4's count
    bound: str  # which bound set the command (BOUND_*)
    bound_mps: float  # that bound's value
    why: str
    cmd_speed_mps: float
    # The traction belief on the surface under the vehicle (`traction.Belief`):
    mu_surface: float = math.nan  # the mu that surface is planned with
    mu_bound: float = math.nan  # the estimate's lower bound (or the grip proven)
    mu_source: str = ""  # map | felt | proven | unknown ("" without the estimator)

    @classmethod
    def stop(
        cls,
        time_s: float,
        path: int,
        speed_mps: float,
        aligned_ticks: int,
        bound: str,
        why: str,
        belief: tuple[float, float, str] = (math.nan, math.nan, ""),
        command_mps: float = 0.0,
    ) -> TickDecision:
        """Returns the decision to stop, commanding `command_mps` on the way down (no flat
        prediction was made)."""
        nan = math.nan
        return cls(
            time_s, path, nan, speed_mps, nan, nan, nan, nan, nan, nan, True, aligned_ticks,
            bound, 0.0, why, command_mps, *belief,
        )  # fmt: skip

    @staticmethod
    def flat_fields(pred: SpeedPrediction) -> tuple[float, float, float, bool]:
        """Returns a prediction's (value, mean, std, in_domain) for the trace."""
        return pred.value_mps, pred.mean_mps, pred.std_mps, pred.in_domain


COLUMNS = tuple(f.name for f in dataclasses.fields(TickDecision))
_TEXT = ("bound", "why", "mu_source")
_INT = ("path", "aligned_ticks")


class DecisionTrace:
    """The decisions of one run, tick by tick, and its events (path switches, verdicts)."""

    def __init__(self) -> None:
        self.rows: list[TickDecision] = []
        self.events: list[str] = []

    def record(self, decision: TickDecision) -> None:
        """Appends one tick's decision."""
        self.rows.append(decision)

    def event(self, text: str) -> None:
        """Appends one event (a line of the run's story)."""
        self.events.append(text)

    def columns(self) -> dict[str, Any]:
        """Returns the decisions as named columns (arrays; text as lists), plus the events."""
        out: dict[str, Any] = {}
        for name in COLUMNS:
            col = [getattr(r, name) for r in self.rows]
            if name in _TEXT:
                out[name] = col
            elif name == "flat_in_domain":
                out[name] = np.asarray(col, dtype=bool)
            elif name in _INT:
                out[name] = np.asarray(col, dtype=int)
            else:
                out[name] = np.asarray(col, dtype=float)
        out["events"] = list(self.events)
        return out
