"""The reaction rules: how far ahead the planner looks and what flat speed that allows.

`TableRule` is the paper's (section V-B-2): the look-ahead L of Table I for the lowest mu
within it, theta = the largest |path heading - vehicle heading| up to L (eq. 3, Fig. 5), the
flat network's speed for it, and the ramp bands from L before a ramp. `EnvelopeRule` (beyond
the paper, the default) brakes to every point's turn speed within the braking horizon at
the measured deceleration (`envelope`), and to a ramp's upper bound by its start.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels, SpeedPrediction
from terrain_speed.planning.envelope import envelope_bound_mps, turn_envelope
from terrain_speed.planning.horizon import mu_and_horizon, mu_and_lookahead
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain, RampAhead
from terrain_speed.planning.trace import BOUND_DOWNHILL, BOUND_UPHILL, BOUND_UPHILL_MAX
from terrain_speed.planning.turn_speed import TurnSpeeds


class Reach(NamedTuple):
    """How far ahead the planner looks from one point, and on which friction."""

    mu: float  # the lowest mu within the distance (the horizon's, under the envelope)
    lookahead_m: float  # Table I's look-ahead (it also sets the sensing range)
    decel_mps2: float  # a_brake on mu (nan under the table rule)
    horizon_m: float  # the braking horizon (nan under the table rule)


class FlatSpeed(NamedTuple):
    """The flat speed the rule allows at one tick, and what set it."""

    speed_mps: float  # in [0, top speed]
    prediction: SpeedPrediction  # the flat network's answer for the binding turn
    theta_rad: float  # the binding turn
    lookahead_m: float  # the distance looked over, for the trace
    why: str


RampBound = tuple[str, float, str]  # (BOUND_* kind, speed, why)


def turn_angle_rad(heading_rad: np.ndarray, yaw_rad: float) -> float:
    """Returns theta of eq. (3): the largest |path heading - vehicle heading| over the points
    given (the path from the vehicle up to the look-ahead, Fig. 5)."""
    if heading_rad.size == 0:
        return 0.0
    diff = np.remainder(heading_rad - yaw_rad + math.pi, 2.0 * math.pi) - math.pi
    return float(np.max(np.abs(diff)))


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _ramp_kind(ramp: RampAhead) -> str:
    return BOUND_UPHILL_MAX if ramp.angle_rad > 0 else BOUND_DOWNHILL


class ReactionRule(Protocol):
    """A reaction rule: the reach from a point, the ramp bounds and the flat speed."""

    def reach(self, terrain: PathTerrain, i: int) -> Reach | str:
        """Returns the reach from point i, or why it cannot be had (a fault)."""
        ...

    def ramp_bounds(
        self, ramp: RampAhead, ahead_m: float, band: tuple[float, float], where: str, r: Reach
    ) -> list[RampBound]:
        """Returns the bounds a ramp `ahead_m` away with safe band `band` sets now."""
        ...

    def flat_speed(
        self, terrain: PathTerrain, i: int, obs: Observation, r: Reach
    ) -> FlatSpeed | str:
        """Returns the flat speed at point i, or why it cannot be had (a fault)."""
        ...


class TableRule:
    """The paper's reaction rule (Table I look-ahead, the largest turn within it)."""

    def __init__(self, models: SpeedModels, speeds: TurnSpeeds, params: PlannerParams):
        self.models, self.speeds, self.params = models, speeds, params

    def reach(self, terrain: PathTerrain, i: int) -> Reach | str:
        """Returns Table I's look-ahead from point i for the lowest mu within it."""
        mu, lookahead = mu_and_lookahead(terrain, i, self.models)
        if not _finite(mu, lookahead) or lookahead < 0.0:
            return f"look-ahead not finite (mu={mu}, L={lookahead})"
        return Reach(mu, lookahead, math.nan, math.nan)

    def ramp_bounds(
        self, ramp: RampAhead, ahead_m: float, band: tuple[float, float], where: str, r: Reach
    ) -> list[RampBound]:
        """Returns the ramp's band, from L before the ramp to its end (V-C-3)."""
        if ahead_m > r.lookahead_m:
            return []
        lo, hi = band
        why = f"{where}, within L={r.lookahead_m:g} m"
        out = []
        if lo > 0.0:
            out.append((BOUND_UPHILL, lo, why))
        if hi < math.inf:
            out.append((_ramp_kind(ramp), hi, why))
        return out

    def flat_speed(
        self, terrain: PathTerrain, i: int, obs: Observation, r: Reach
    ) -> FlatSpeed | str:
        """Returns the flat network's speed for the largest turn up to L (eq. 3)."""
        path = terrain.path
        j = min(len(path), i + 1 + int(r.lookahead_m / path.spacing_m))
        theta = turn_angle_rad(path.heading_rad[i:j], obs.yaw_rad)
        pred = self.speeds.predict(r.mu, theta)
        if not _finite(pred.value_mps, pred.std_mps):
            return f"flat prediction not finite ({pred.value_mps})"
        flat = min(max(pred.value_mps, 0.0), self.params.top_speed_mps)
        why = f"turn {math.degrees(theta):.0f} deg within L={r.lookahead_m:g} m at mu={r.mu:g}"
        return FlatSpeed(flat, pred, theta, r.lookahead_m, why)


class EnvelopeRule(TableRule):
    """The braking envelope (beyond the paper): braked to every turn and ramp bound ahead."""

    def reach(self, terrain: PathTerrain, i: int) -> Reach | str:
        """Returns the braking horizon from point i, and Table I's look-ahead beside it."""
        table = super().reach(terrain, i)
        if isinstance(table, str):
            return table
        mu, decel, horizon = mu_and_horizon(terrain, i, table.mu, self.models, self.params)
        if not (_finite(mu, decel, horizon) and decel > 0.0):
            return f"braking deceleration not usable (a={decel})"
        return Reach(mu, table.lookahead_m, decel, horizon)

    def ramp_bounds(
        self, ramp: RampAhead, ahead_m: float, band: tuple[float, float], where: str, r: Reach
    ) -> list[RampBound]:
        """Returns a lower bound from where accelerating at a_brake from rest would just
        reach it by the ramp's start, and an upper bound braked to by its start."""
        p = self.params
        lo, hi = band
        out = []
        if lo > 0.0 and ahead_m <= lo * lo / (2.0 * r.decel_mps2) + p.envelope_reach_m:
            out.append((BOUND_UPHILL, lo, f"{where}: reach {lo:.2f} m/s by its start"))
        if hi < p.top_speed_mps:
            allowed = envelope_bound_mps(hi, ahead_m, r.decel_mps2, p.ramp_reach_m)
            if allowed < p.top_speed_mps:
                out.append(
                    (_ramp_kind(ramp), allowed, f"{where}: brake to {hi:.2f} m/s by its start")
                )
        return out

    def flat_speed(
        self, terrain: PathTerrain, i: int, obs: Observation, r: Reach
    ) -> FlatSpeed | str:
        """Returns the envelope's speed, and (by default) what still stops at the goal."""
        p = self.params
        path = terrain.path
        reach = (r.mu, r.decel_mps2, r.horizon_m)
        env = turn_envelope(terrain, i, obs.yaw_rad, reach, self.speeds, p)
        if isinstance(env, str):
            return env
        theta = float(env.theta_rad[env.binding])
        mu_turn = env.mu if isinstance(env.mu, float) else float(env.mu[env.binding])
        curve = self.speeds.curve(mu_turn)
        assert curve is not None  # the envelope asked for it
        flat = min(max(env.speed_mps, 0.0), p.top_speed_mps)
        s = float(path.s_m[i])
        if p.envelope.stop_at_goal:
            # ... but never below the creep speed: the run ends inside the goal radius, and
            # a vehicle that believes itself at the path's end while short of it (a noisy
            # pose) would otherwise stop there for good.
            room = self.speeds.delta_m if p.envelope.goal_room == "corridor" else 0.0
            to_goal = max(
                envelope_bound_mps(0.0, path.length_m - s + room, r.decel_mps2, 0.0),
                p.alignment.creep_mps,
            )
            flat = min(flat, to_goal)
        why = (
            f"envelope: turn {math.degrees(theta):.0f} deg {path.s_m[i + env.binding] - s:.1f} m "
            f"ahead at mu={mu_turn:g} (a={r.decel_mps2:.2f} m/s^2 at mu={r.mu:g}, "
            f"horizon {r.horizon_m:.1f} m)"
        )
        return FlatSpeed(flat, curve.prediction_at(theta), theta, r.horizon_m, why)


def reaction_rule(
    models: SpeedModels, speeds: TurnSpeeds, params: PlannerParams
) -> TableRule | EnvelopeRule:
    """Returns the rule `params.reaction.rule` names."""
    rules = {"table": TableRule, "envelope": EnvelopeRule}
    return rules[params.reaction.rule](models, speeds, params)
