"""How far ahead the planner looks: Table I's look-ahead and the braking horizon.

Both are fixed points over the friction ahead: a lower mu within the distance asks for a
longer one, so the distance can only grow, at most once per bin.
"""

from __future__ import annotations

import math

from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain

_BINS = 4  # Table I's bins: the distance grows at most three times


def braking_decel_mps2(models: SpeedModels, params: PlannerParams, mu: float) -> float:
    """Returns the deceleration the planner assumes on `mu`: the safety factor times the
    stopping trials' mean deceleration."""
    return params.braking.safety_factor * float(models.braking_decel_mps2(mu))


def mu_and_lookahead(terrain: PathTerrain, i: int, models: SpeedModels) -> tuple[float, float]:
    """Returns (lowest mu within the look-ahead from point i, the look-ahead), Table I."""
    mus = terrain.mu
    spacing = terrain.path.spacing_m
    mu = float(mus[i])
    lookahead = float(models.lookahead_m(mu))
    for _ in range(_BINS):
        if not math.isfinite(lookahead):
            break
        j = min(len(mus), i + 1 + int(lookahead / spacing))
        mu_ahead = float(mus[i:j].min())
        if mu_ahead >= mu:
            break
        mu = mu_ahead
        lookahead = float(models.lookahead_m(mu))
    return mu, lookahead


def mu_and_horizon(
    terrain: PathTerrain,
    i: int,
    mu: float,
    models: SpeedModels,
    params: PlannerParams,
    behind: bool = False,
) -> tuple[float, float, float]:
    """Returns (lowest mu within the braking horizon from point i, a_brake there, the
    horizon), starting from `mu`; with `behind`, over the horizon that ends at point i (the
    ground the vehicle comes over to reach it).

    The horizon is the distance to stop from top speed at a_brake plus the envelope's reach
    (or the sensing range, if longer).
    """
    mus = terrain.mu
    spacing = terrain.path.spacing_m
    decel = horizon = math.nan
    for _ in range(_BINS):
        decel = braking_decel_mps2(models, params, mu)
        if not (math.isfinite(decel) and decel > 0.0):
            break
        horizon = max(
            params.sensing.range_m,
            params.top_speed_mps**2 / (2.0 * decel) + params.envelope_reach_m,
        )
        n = int(horizon / spacing)
        window = mus[max(0, i - n) : i + 1] if behind else mus[i : min(len(mus), i + 1 + n)]
        mu_window = float(window.min())
        if mu_window >= mu:
            break
        mu = mu_window
    return mu, decel, horizon


def mu_and_decel_over(
    terrain: PathTerrain, i0: int, i1: int, models: SpeedModels, params: PlannerParams
) -> tuple[float, float]:
    """Returns (lowest mu over points i0..i1, a_brake there): the ground a stretch is driven
    on, such as the approach the vehicle speeds up over before a climb."""
    lo, hi = sorted((max(0, i0), min(len(terrain.mu) - 1, i1)))
    mu = float(terrain.mu[lo : hi + 1].min())
    return mu, braking_decel_mps2(models, params, mu)
