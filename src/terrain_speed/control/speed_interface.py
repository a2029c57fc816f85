"""The narrow interface through which the planner sees the learned speed models.

The planner (control layer) depends only on this protocol; `speed_models` (learning layer)
implements it with numpy networks, and tests may implement it with plain functions.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

# The ramp trials run out this far past the ramp's end, straight on the ramp's own mu: what the
# ramp models vouch for past a ramp (trials.RampTrial.run_out_m is this value).
RAMP_RUN_OUT_M = 1.5

# Friction alone holds the vehicle on a slope with this margin when tan|angle| <= margin * mu
# (a block on an incline, mu cos a >= sin a; four driven wheels carry the whole weight). The
# ramp labels put the static limit near tan a / mu ~ 0.85-1.1 (mu 0.5: 0.4 rad climbs at the
# slowest speed at every trained length, 0.5 rad needs more speed the longer it is), so 0.8
# keeps 20% of friction in reserve. The models judge longer ramps than trained by it; the
# planner lets such a climb start from any speed (it can speed up on the slope itself).
STATIC_HOLD_MARGIN = 0.8


def statically_holdable(angle_abs_rad: float, mu: float) -> bool:
    """Returns whether friction alone holds the vehicle on a slope: tan|a| <= margin * mu."""
    return math.tan(angle_abs_rad) <= STATIC_HOLD_MARGIN * mu


@dataclasses.dataclass(frozen=True)
class SpeedPrediction:
    """One uncertainty-adjusted prediction (section V-D).

    `value_mps` is the safe side of the K-sample distribution: mean - k*sigma where
    over-prediction is unsafe (flat, downhill, uphill maximum), mean + k*sigma where
    under-prediction is unsafe (uphill minimum), clipped to the vehicle's speed range.
    `in_domain` is False when an input lay outside the training data; then `value_mps` is
    already made conservative and `note` says which input and how. `vouched` is False when
    no trial vouches for any speed there: extrapolated beyond the data's harder side, the
    speed fell below the slowest one ever tried, and `value_mps` is only that floor (the
    planner treats such a place like an untraversable ramp).
    """

    value_mps: float
    mean_mps: float
    std_mps: float
    in_domain: bool = True
    note: str = ""
    vouched: bool = True


@dataclasses.dataclass(frozen=True)
class SpeedPredictions:
    """Many `SpeedPrediction`s as arrays, one entry per query (notes left out)."""

    value_mps: np.ndarray
    mean_mps: np.ndarray
    std_mps: np.ndarray
    vouched: np.ndarray

    @classmethod
    def stack(cls, preds: Sequence[SpeedPrediction]) -> SpeedPredictions:
        """Returns the predictions of a sequence of single queries as arrays."""
        return cls(
            np.array([q.value_mps for q in preds], dtype=float),
            np.array([q.mean_mps for q in preds], dtype=float),
            np.array([q.std_mps for q in preds], dtype=float),
            np.array([q.vouched for q in preds], dtype=bool),
        )


class SpeedModels(Protocol):
    """What the planner needs from the speed models.

    Optional, used where present: `reseed()` (restart the noise at `reset`) and the batched
    `flat_max_speed_many(mu, turn_rads, delta_m) -> SpeedPredictions` and
    `flat_feasible_many(mu, turn_rads, delta_m) -> np.ndarray`, which must answer what one
    call per turn answers (the planner falls back to those calls).
    """

    def lookahead_m(self, mu: float) -> float:
        """Returns the reaction distance for friction `mu` (Table I, derived from data)."""
        ...

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        """Returns the maximum safe speed for a turn of `turn_rad` on `mu` within `delta_m`."""
        ...

    def flat_feasible(self, mu: float, turn_rad: float, delta_m: float) -> float:
        """Returns the probability that some speed keeps the turn within `delta_m` (< 0.5: none)."""
        ...

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        """Returns the probability that the ramp can be crossed at some speed (< 0.5: no)."""
        ...

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        """Returns the maximum safe speed down the ramp (angle_rad < 0)."""
        ...

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns the minimum safe speed up the ramp (angle_rad > 0)."""
        ...

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns the maximum safe speed up the ramp (angle_rad > 0; faster flips)."""
        ...

    def braking_decel_mps2(self, mu: float) -> float:
        """Returns the deceleration measured when stopping from top speed on `mu` (v^2 / 2 d)."""
        ...
