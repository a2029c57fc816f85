"""The ramps within sensing range, tick by tick: their speed bounds, or a refusal.

Every ramp in range is judged once (`RampJudge`); an untraversable one, or a climb whose
lower bound the vehicle can no longer reach by its start, is refused (the planner replans).
The reaction rule turns each band into bounds now; beyond the paper, the ramp trials'
set-up adds two: within `entry_window_m` of a ramp a vehicle not lined up with it crawls
onto and over it, and on a ramp the command is held (no speed-up on a slope). The speed
decision block (V-C-3) then combines the bounds with the flat speed.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.horizon import mu_and_decel_over
from terrain_speed.planning.ramps import RampJudge
from terrain_speed.planning.reaction import Reach, ReactionRule
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain, RampAhead
from terrain_speed.planning.trace import BOUND_DOWNHILL, BOUND_RAMP_ENTRY, BOUND_UPHILL
from terrain_speed.world.geometry import wrap_angle


class Refusal(NamedTuple):
    """Something ahead on the active path the vehicle must not drive onto."""

    label: str  # "ramp 0", "turn at s=12.3 m"
    detail: str  # what it is
    verdict: str  # why it is refused ("not traversable (...)")
    at_m: float = -math.inf  # where it starts along the path (-inf: under the vehicle)


class RampBounds(NamedTuple):
    """The speed bounds the ramps in range set now, nearest ramp first."""

    bounds: list[tuple[str, float]]  # (BOUND_* kind, speed)
    why: dict[str, str]  # per kind, why (the nearest ramp's)


def speed_decision(
    speed_mps: float, bounds: list[tuple[str, float]]
) -> tuple[float, str | None, float]:
    """Returns (speed, bound kind or None, bound value): the speed decision block (V-C-3).

    `bounds` lists (kind, value) of the ramps whose reaction window holds the vehicle, the
    nearest ramp first. An uphill minimum raises the speed; an uphill or downhill maximum
    lowers it; where two bounds cannot both hold, the nearer one (earlier in the list) wins.
    """
    lo, hi = 0.0, math.inf
    lo_kind, hi_kind = BOUND_UPHILL, BOUND_DOWNHILL
    for kind, value in bounds:
        if kind == BOUND_UPHILL:
            if value > hi:
                continue  # conflicts with a nearer maximum: the nearer one wins
            if value > lo:
                lo, lo_kind = value, kind
        else:
            if value < lo:
                continue
            if value < hi:
                hi, hi_kind = value, kind
    if speed_mps < lo:
        return lo, lo_kind, lo
    if speed_mps > hi:
        return hi, hi_kind, hi
    return speed_mps, None, math.nan


def near_ramp(ramps: list[RampAhead], s_m: float, before_m: float, after_m: float) -> bool:
    """Returns whether s_m lies on a ramp, within `before_m` before one or `after_m` after."""
    return any(r.s_start_m - before_m <= s_m <= r.s_end_m + after_m for r in ramps)


class RampWatch:
    """The ramps ahead of the vehicle: their bounds this tick, with what it remembers of
    each (the command it came onto a ramp with, whether it came in off-heading, how many
    ticks in a row it has been short of a climb's minimum)."""

    def __init__(self, judge: RampJudge, models: SpeedModels, params: PlannerParams):
        self.judge = judge
        self.models = models
        self.params = params
        self._entry_mps: dict[tuple[int, int], float] = {}
        self._crawl: set[tuple[int, int]] = set()
        self._short: dict[tuple[int, int], int] = {}

    def bounds(
        self,
        k: int,
        i: int,
        obs: Observation,
        reach: Reach,
        rule: ReactionRule,
        previous_mps: float,
    ) -> RampBounds | Refusal | str:
        """Returns the bounds of path k's ramps within sensing range of point i, a refusal,
        or why a bound is not finite (a fault). `previous_mps` is the last command."""
        p = self.params
        terrain = self.judge.terrains[k]
        s = float(terrain.path.s_m[i])
        sensing = max(p.sensing.range_m, reach.lookahead_m)
        out: list[tuple[str, float]] = []
        why: dict[str, str] = {}
        for ramp in terrain.ramps:
            if ramp.s_end_m + p.ramps.exit_margin_m < s or ramp.s_start_m - s > sensing:
                continue
            judgement = self.judge.judge(k, ramp, s, obs.speed_mps)
            label = f"ramp {ramp.index}"
            if not judgement.traversable:
                verdict = f"not traversable ({judgement.reason})"
                return Refusal(label, ramp.describe(), verdict, ramp.s_start_m)
            lo, hi = judgement.band_mps()
            if not math.isfinite(lo) or math.isnan(hi):
                return f"ramp {ramp.index} bound not finite"
            short = self._short_of_climb(terrain, k, i, ramp, lo, obs.speed_mps)
            if short:
                return Refusal(label, ramp.describe(), f"not reachable ({short})", ramp.s_start_m)
            ahead = max(0.0, ramp.s_start_m - s)
            where = (
                f"ramp {ramp.index} ({ramp.length_m:g} m at {ramp.angle_rad:+.2f} rad) "
                f"{ahead:.1f} m ahead"
            )
            entry = self._entry_bound(k, ramp, s, obs, lo, previous_mps, where)
            for kind, value, reason in rule.ramp_bounds(ramp, ahead, (lo, hi), where, reach):
                out.append((kind, value))
                why.setdefault(kind, reason)
            if entry is not None:
                out.append(entry[:2])
                why.setdefault(BOUND_RAMP_ENTRY, entry[2])
        return RampBounds(out, why)

    def _entry_bound(
        self,
        k: int,
        ramp: RampAhead,
        s: float,
        obs: Observation,
        lo: float,
        previous_mps: float,
        where: str,
    ) -> tuple[str, float, str] | None:
        """Returns the ramp-entry bound: a crawl onto a ramp the vehicle is not lined up
        with, and the command held on a ramp (its band was measured at a steady speed, and
        full torque on a steep climb pitches the nose up); None off both."""
        p = self.params.ramps
        key = (k, ramp.index)
        crawl = max(lo, p.entry_crawl_mps)
        if 0.0 < ramp.s_start_m - s <= p.entry_window_m:
            off = abs(wrap_angle(obs.yaw_rad - ramp.heading_rad))
            if off <= p.entry_eps_rad:
                self._crawl.discard(key)
                return None
            self._crawl.add(key)
            return (
                BOUND_RAMP_ENTRY,
                crawl,
                f"{where}: heading {math.degrees(off):.0f} deg off the ramp's: "
                f"at most {crawl:.2f} m/s onto and over it",
            )
        if ramp.s_start_m <= s:
            entry = self._entry_mps.setdefault(key, previous_mps)
            cap = crawl if key in self._crawl else max(lo, entry)
            return BOUND_RAMP_ENTRY, cap, f"on ramp {ramp.index}: held at {cap:.2f} m/s to its end"
        return None

    def _short_of_climb(
        self, terrain: PathTerrain, k: int, i: int, ramp: RampAhead, lo_mps: float, speed_mps: float
    ) -> str:
        """Returns why the vehicle, between the braking margin and the entry window before a
        climb, has been unable to reach its lower bound by the ramp's start (at a_brake, or
        the traction limit if less, from its measured speed) for `climb_short_ticks` ticks in
        a row, or "". The check ends the margin before the ramp: the envelope's allowance for
        the speed's lag behind the command."""
        p = self.params
        key = (k, ramp.index)
        ahead = ramp.s_start_m - float(terrain.path.s_m[i])
        if not (
            lo_mps > 0.0
            and p.braking.margin_m < ahead <= p.ramps.entry_window_m
            and math.isfinite(speed_mps)
        ):
            self._short.pop(key, None)
            return ""
        i_ramp = int(np.searchsorted(terrain.path.s_m, ramp.s_start_m))
        mu, decel = mu_and_decel_over(terrain, i, i_ramp - 1, self.models, p)  # the approach
        accel = min(decel, p.traction.accel_share * mu * GRAVITY_MPS2)
        reach = math.sqrt(max(speed_mps, 0.0) ** 2 + 2.0 * max(accel, 0.0) * ahead)
        if reach >= lo_mps or not math.isfinite(reach):
            self._short.pop(key, None)
            return ""
        self._short[key] = self._short.get(key, 0) + 1
        if self._short[key] < p.ramps.climb_short_ticks:
            return ""
        return (
            f"climb needs {lo_mps:.2f} m/s but at {max(speed_mps, 0.0):.2f} m/s "
            f"{ahead:.1f} m before it the vehicle reaches only {reach:.2f} m/s"
        )
