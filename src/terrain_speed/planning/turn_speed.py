"""Turn speeds from the flat network (section V-B-2): the only part that asks it.

At one (mu, delta) the network's answer for every turn angle on a grid is a `TurnCurve`,
evaluated once per mu and cached (the course's delta is fixed). Each grid point is the mean
of several K-sample adjusted predictions, and the curve is made non-increasing in the angle.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from terrain_speed.control.speed_interface import SpeedModels, SpeedPrediction, SpeedPredictions
from terrain_speed.planning.settings import PlannerParams


class TurnCurve(NamedTuple):
    """The flat network's turn-speed curve at one (mu, delta), on a grid of turn angles."""

    grid_rad: np.ndarray
    speed_mps: np.ndarray  # adjusted (mean - k sigma), non-increasing in the angle
    mean_mps: np.ndarray
    std_mps: np.ndarray
    vouched: np.ndarray  # bool: some trial vouches for the speed (none sharper once not)
    feasible: np.ndarray  # flat_feasible's probability that some speed is safe (as asked)
    rows: tuple[list[float], ...] = ()  # grid, adjusted, mean, std as lists (`prediction_at`)

    def prediction_at(self, theta_rad: float) -> SpeedPrediction:
        """Returns the curve's (adjusted, mean, std) at `theta_rad`, interpolated as
        `np.interp` does, bit for bit (one search for the three)."""
        if not self.rows:
            return SpeedPrediction(
                float(np.interp(theta_rad, self.grid_rad, self.speed_mps)),
                float(np.interp(theta_rad, self.grid_rad, self.mean_mps)),
                float(np.interp(theta_rad, self.grid_rad, self.std_mps)),
            )
        grid, *values = self.rows
        x = float(theta_rad)
        if x != x:
            return SpeedPrediction(x, x, x)
        if x <= grid[0] or x >= grid[-1]:
            k = 0 if x <= grid[0] else -1
            return SpeedPrediction(values[0][k], values[1][k], values[2][k])
        j = bisect.bisect_right(grid, x) - 1
        if grid[j] == x:
            return SpeedPrediction(values[0][j], values[1][j], values[2][j])
        v, m, sd = (_between(x, grid[j], grid[j + 1], f[j], f[j + 1]) for f in values)
        return SpeedPrediction(v, m, sd)


def _between(x: float, x0: float, x1: float, f0: float, f1: float) -> float:
    """Returns f at x between grid points x0 < x < x1, with `np.interp`'s arithmetic."""
    slope = (f1 - f0) / (x1 - x0)
    out = slope * (x - x0) + f0
    if out != out:  # an infinite slope: from the other end, as numpy does
        out = slope * (x - x1) + f1
        if out != out and f0 == f1:
            out = f0
    return out


class TurnSpeeds:
    """The flat network's answers for one course's corridor `delta_m` (the flat model's)."""

    def __init__(self, models: SpeedModels, params: PlannerParams, delta_m: float):
        self.models = models
        self.params = params
        self.delta_m = delta_m
        self._curves: dict[float, TurnCurve] = {}

    @property
    def cached_mus(self) -> list[float]:
        """Returns the frictions whose curve has been evaluated, in that order."""
        return list(self._curves)

    def predict(self, mu: float, turn_rad: float) -> SpeedPrediction:
        """Returns one K-sample prediction for a turn of `turn_rad` on `mu` (the paper's)."""
        return self.models.flat_max_speed(mu, turn_rad, self.delta_m)

    def curve(self, mu: float) -> TurnCurve | None:
        """Returns the `TurnCurve` at mu, or None where the network's answer is not finite.

        The speed is made non-increasing in theta (a sharper turn never allows more) and is
        clipped to [0, top speed]; a turn is vouched for if most of its repeats were and
        `flat_feasible` says some speed is safe there, and none sharper than an unvouched one
        is (the trials find 150-165 degree turns feasible at delta 0.25 m where 90 degrees is
        not: cutting a hairpin passes near its other leg; a path's heading change over a
        window is not such a hairpin)."""
        curve = self._curves.get(mu)
        if curve is not None:
            return curve
        p = self.params
        step = p.turn_speed.theta_step_rad
        grid = np.linspace(0.0, math.pi, round(math.pi / step) + 1)
        preds = self.repeats(mu, grid, self.delta_m)
        value = preds.value_mps
        if not np.all(np.isfinite(value)):
            return None  # a broken model: the caller falls back (not cached: asked again)
        value = np.minimum.accumulate(np.clip(value, 0.0, p.top_speed_mps))
        many = getattr(self.models, "flat_feasible_many", None)
        if callable(many):
            feasible = np.asarray(many(mu, grid, self.delta_m), dtype=float)
        else:
            feasible = np.array(
                [self.models.flat_feasible(mu, float(t), self.delta_m) for t in grid]
            )
        if not np.all(np.isfinite(feasible)):
            return None
        vouched = (preds.vouched >= 0.5) & (feasible >= p.turn_speed.feasible_probability)
        curve = TurnCurve(
            grid,
            value,
            preds.mean_mps,
            preds.std_mps,
            np.logical_and.accumulate(vouched),
            feasible,
            (grid.tolist(), value.tolist(), preds.mean_mps.tolist(), preds.std_mps.tolist()),
        )
        self._curves[mu] = curve
        return curve

    def arc_speeds(
        self, turn_rad: np.ndarray, mu: np.ndarray | float, radius_m: np.ndarray
    ) -> np.ndarray:
        """Returns the arc trials' max safe speed per (turn, mu, radius) in this corridor,
        clipped to the top speed; nan where the models have no arc table or no trial
        covers the query."""
        many = getattr(self.models, "arc_max_speed_many", None)
        if not callable(many):
            return np.full(np.shape(turn_rad), np.nan)
        v = np.asarray(many(turn_rad, mu, radius_m, self.delta_m), dtype=float)
        return np.minimum(v, self.params.top_speed_mps)

    def arc_query(
        self, mu: np.ndarray | float, radius_m: np.ndarray
    ) -> Callable[[np.ndarray, np.ndarray | slice], np.ndarray]:
        """Returns `arc_speeds` for fixed (mu, radius) points, nan at a turn of 0 (no bend):
        f(turns, idx) answers points idx at `turns` (the models read the points' cells once
        where they can)."""
        top = self.params.top_speed_mps
        prepared = getattr(self.models, "arc_max_speed_prepared", None)
        if callable(prepared):
            return prepared(mu, radius_m, self.delta_m, top, True)  # type: ignore[no-any-return]
        mus = np.broadcast_to(np.asarray(mu, dtype=float), np.shape(radius_m))

        def answer(turns: np.ndarray, idx: np.ndarray | slice) -> np.ndarray:
            v = self.arc_speeds(turns, mus[idx], radius_m[idx])
            return np.where(turns == 0.0, np.nan, v)

        return answer

    def flat_speed(
        self, mu: float, turn_rad: float, delta_m: float, vouched_only: bool = True
    ) -> float | None:
        """Returns the adjusted speed at (mu, theta, delta), the mean of the repeats clipped
        to [0, top speed]; None if it is not finite, or (`vouched_only`) if no trial vouches
        for the turn or `flat_feasible` says no speed is safe."""
        p = self.params
        preds = self.repeats(mu, np.array([turn_rad]), delta_m)
        value = float(preds.value_mps[0])
        if not math.isfinite(value):
            return None
        if vouched_only and not (
            preds.vouched[0] >= 0.5
            and self.models.flat_feasible(mu, turn_rad, delta_m)
            >= p.turn_speed.feasible_probability
        ):
            return None
        return min(max(value, 0.0), p.top_speed_mps)

    def repeats(self, mu: float, turns_rad: np.ndarray, delta_m: float) -> SpeedPredictions:
        """Returns the predictions at (mu, theta, delta) for every theta, each the mean over
        `curve_repeats` draws (`vouched`: the share vouched), asked in one batch where the
        models offer `flat_max_speed_many`."""
        reps = max(1, self.params.turn_speed.curve_repeats)
        turns = np.repeat(np.asarray(turns_rad, dtype=float), reps)
        many = getattr(self.models, "flat_max_speed_many", None)
        if callable(many):
            preds: SpeedPredictions = many(mu, turns, delta_m)
        else:
            preds = SpeedPredictions.stack(
                [self.models.flat_max_speed(mu, float(t), delta_m) for t in turns]
            )
        return SpeedPredictions(
            *(
                np.asarray(a, dtype=float).reshape(-1, reps).mean(axis=1)
                for a in (preds.value_mps, preds.mean_mps, preds.std_mps, preds.vouched)
            )
        )

    def every_turn_vouched(self, mus: np.ndarray) -> dict[float, bool]:
        """Returns, per distinct finite positive mu, whether every turn is vouched for there
        (the last entry of the cumulative `TurnCurve.vouched`; a broken model: True, the
        runtime falls back)."""
        out: dict[float, bool] = {}
        for mu in np.unique(mus):
            if math.isfinite(mu) and mu > 0.0:
                curve = self.curve(float(mu))
                out[float(mu)] = True if curve is None else bool(curve.vouched[-1])
        return out

    def hairpin_vouched(self, mus: np.ndarray) -> dict[float, bool]:
        """Returns, per distinct finite positive mu, whether the network vouches for a 180
        degree turn there (False only below the trained mu, where it extrapolates)."""
        return {
            float(mu): self.predict(float(mu), math.pi).vouched
            for mu in np.unique(mus)
            if math.isfinite(mu) and mu > 0.0
        }
