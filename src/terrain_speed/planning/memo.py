"""The speed models as the planner asks them: the two table lookups memoised per mu.

Table I's look-ahead and the braking deceleration are pure functions of mu (the protocol
says so); the planner asks them every tick for the few frictions of a course, so they are
read once per mu. Every other query goes to the models unchanged (the networks' noise draws
stay in the same order).
"""

from __future__ import annotations

from typing import Any

from terrain_speed.control.speed_interface import SpeedModels, SpeedPrediction


class MemoModels:
    """Wraps `SpeedModels`: `lookahead_m` and `braking_decel_mps2` asked once per mu."""

    def __init__(self, models: SpeedModels):
        self.inner = models
        self._lookahead: dict[float, float] = {}
        self._decel: dict[float, float] = {}

    def __getattr__(self, name: str) -> Any:
        """Returns the inner models' optional methods (reseed, the batched queries)."""
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)

    def lookahead_m(self, mu: float) -> float:
        """Returns Table I's look-ahead for `mu` (memoised)."""
        out = self._lookahead.get(mu)
        if out is None:
            out = self._lookahead[mu] = float(self.inner.lookahead_m(mu))
        return out

    def braking_decel_mps2(self, mu: float) -> float:
        """Returns the measured braking deceleration on `mu` (memoised)."""
        out = self._decel.get(mu)
        if out is None:
            out = self._decel[mu] = float(self.inner.braking_decel_mps2(mu))
        return out

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        return self.inner.flat_max_speed(mu, turn_rad, delta_m)

    def flat_feasible(self, mu: float, turn_rad: float, delta_m: float) -> float:
        return self.inner.flat_feasible(mu, turn_rad, delta_m)

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        return self.inner.ramp_traversable(length_m=length_m, angle_rad=angle_rad, mu=mu)

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        return self.inner.downhill_max_speed(mu=mu, angle_rad=angle_rad, length_m=length_m)

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return self.inner.uphill_min_speed(mu=mu, angle_rad=angle_rad, length_m=length_m)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        return self.inner.uphill_max_speed(mu=mu, angle_rad=angle_rad, length_m=length_m)
