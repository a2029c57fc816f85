"""Ramp judgement (sections V-C-2, V-C-3): can a ramp be crossed, and in which speed band.

The traversability network decides first; a traversable climb is bounded by [uphill minimum,
uphill maximum] (the maximum goes beyond the paper: steep climbs flip when fast) and a
descent by the downhill maximum. Beyond the paper, a ramp the networks pass is still refused
when its band is empty, when a climb's minimum is above the top speed or its energy floor, or
cannot be reached, or clashes with the turns around it, and when a descent friction cannot
hold is left faster than the turns after it (or the grip it runs out onto) allow. A descent
the network refuses is crossed in its fast band where the trials around it vouch for one
(from the speed at which they crossed at every faster one, up to the top speed), checked as
a climb's band is.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from terrain_speed.control.speed_interface import SpeedModels, SpeedPrediction, statically_holdable
from terrain_speed.planning.corner_friction import MU_TOL
from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.horizon import mu_and_decel_over, mu_and_horizon
from terrain_speed.planning.ramp_turns import turns_after_clash, turns_before_clash
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain, RampAhead
from terrain_speed.planning.trace import DecisionTrace
from terrain_speed.planning.turn_speed import TurnSpeeds


@dataclasses.dataclass(frozen=True)
class RampJudgement:
    """The models' verdict on one ramp, made once when it first came into sensing range."""

    probability: float  # traversability (section V-C-2)
    traversable: bool
    bound: SpeedPrediction | None  # uphill minimum or downhill maximum; None if untraversable
    upper: SpeedPrediction | None = None  # a climb's uphill maximum (beyond the paper)
    reason: str = ""  # why a ramp the network passes is still not traversable

    def band_mps(self) -> tuple[float, float]:
        """Returns (lowest, highest) safe speed on the ramp (0 and inf where unbounded)."""
        lo, hi = 0.0, math.inf
        if self.bound is not None and self.upper is not None:  # a climb
            lo, hi = self.bound.value_mps, self.upper.value_mps
        elif self.bound is not None:  # a descent
            hi = self.bound.value_mps
        return lo, hi


def climb_energy_speed_mps(angle_rad: float, mu: float, length_m: float, factor: float) -> float:
    """Returns sqrt(factor * 2 g L (sin a - mu cos a)): the entry speed whose kinetic energy
    covers what traction cannot lift up the slope (0 where friction holds the vehicle)."""
    deficit = GRAVITY_MPS2 * (math.sin(angle_rad) - mu * math.cos(angle_rad))
    return math.sqrt(factor * 2.0 * deficit * length_m) if deficit > 0.0 else 0.0


_ENTRY_BISECTIONS = 12  # a descent's slower entry to within 2 m/s / 4096


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class RampJudge:
    """Judges the ramps of a course's paths against the models and the terrain around them."""

    def __init__(
        self,
        terrains: list[PathTerrain],
        models: SpeedModels,
        speeds: TurnSpeeds,
        params: PlannerParams,
        names: list[str],
        trace: DecisionTrace,
    ):
        self.terrains = terrains
        self.models = models
        self.speeds = speeds
        self.params = params
        self.names = names  # the paths' names, for the events
        self.trace = trace
        self.judged: dict[tuple[int, int], RampJudgement] = {}

    def judge(
        self, k: int, ramp: RampAhead, s_m: float = math.nan, speed_mps: float = math.nan
    ) -> RampJudgement:
        """Returns the verdict on a ramp, asked once per ramp and recorded (the terrain is
        static, and a verdict that flickered with the networks' noise would make the plan
        flicker)."""
        key = (k, ramp.index)
        judged = self.judged.get(key)
        if judged is not None:
            return judged
        judged = self.verdict(k, ramp, s_m, speed_mps)
        self.judged[key] = judged
        band = judged.band_mps()
        self.trace.event(
            f"path {self.names[k]} ramp {ramp.index} ({ramp.length_m:g} m at "
            f"{ramp.angle_rad:+.2f} rad, mu={ramp.mu:g}): p={judged.probability:.2f}, "
            + (
                f"band {band[0]:.2f}-{band[1]:.2f} m/s"
                if judged.traversable
                else f"not traversable: {judged.reason}"
            )
        )
        return judged

    def verdict(
        self, k: int, ramp: RampAhead, s_m: float = math.nan, speed_mps: float = math.nan
    ) -> RampJudgement:
        """Returns the verdict on a ramp of path k judged from s_m at speed_mps (the reach
        check needs both; nan skips it), asked afresh."""
        p = self.params
        prob = float(
            self.models.ramp_traversable(
                length_m=ramp.length_m, angle_rad=ramp.angle_rad, mu=ramp.mu
            )
        )
        # Not finite: treat as untraversable (never drive onto a ramp on a broken verdict).
        ok = math.isfinite(prob) and prob >= p.ramps.traversable_probability
        if not ok:
            refused = RampJudgement(prob, False, None, None, f"traversability p={prob:.2f}")
            if ramp.angle_rad < 0 and p.ramps.descent_fast_band:
                return self.fast_descent(k, ramp, s_m, speed_mps, refused)
            return refused
        upper = None
        if ramp.angle_rad > 0:
            bound = self.models.uphill_min_speed(
                mu=ramp.mu, angle_rad=ramp.angle_rad, length_m=ramp.length_m
            )
            upper = self.models.uphill_max_speed(
                mu=ramp.mu, angle_rad=ramp.angle_rad, length_m=ramp.length_m
            )
        else:
            bound = self.models.downhill_max_speed(
                mu=ramp.mu, angle_rad=ramp.angle_rad, length_m=ramp.length_m
            )
        lo = bound.value_mps if ramp.angle_rad > 0 else 0.0
        hi = upper.value_mps if upper is not None else bound.value_mps
        if ramp.angle_rad > 0 and math.isfinite(lo):
            floor = climb_energy_speed_mps(
                ramp.angle_rad, ramp.mu, ramp.length_m, p.ramps.climb_energy_factor
            )
            if floor > lo:
                bound = dataclasses.replace(
                    bound,
                    value_mps=floor,
                    note=(bound.note + "; " if bound.note else "")
                    + f"raised to the energy floor {floor:.2f} m/s",
                )
                lo = floor
        reason = self._band_problem(lo, hi)
        if not reason and lo > 0.0:
            reason = self.reach_conflict(k, ramp, lo, s_m, speed_mps)
        if not reason and lo > 0.0:
            reason = self.climb_conflict(k, ramp, lo)
        if not reason and ramp.angle_rad < 0 and self.descent_conflict(k, ramp, hi):
            bound, reason = self._slower_entry(k, ramp, bound, p.ramps.entry_crawl_mps, hi)
        return RampJudgement(prob, not reason, bound, upper, reason)

    def _slower_entry(
        self, k: int, ramp: RampAhead, cap: SpeedPrediction, lo_mps: float, hi_mps: float
    ) -> tuple[SpeedPrediction, str]:
        """Returns (`cap` lowered to the fastest entry in [lo_mps, hi_mps] whose exit the
        turns, grip and ramps after the descent allow, "") or (`cap`, why even lo_mps does
        not fit). A descent friction cannot brake on is left faster than it is entered;
        entered slower, it is left slower, and the downhill labels vouch for every speed
        under the cap (not so a fast band: below it the trials flip)."""
        why = self.descent_conflict(k, ramp, lo_mps)
        if why:
            return cap, f"{why} (entered at {lo_mps:.2f} m/s)"
        fits, fails = lo_mps, hi_mps
        for _ in range(_ENTRY_BISECTIONS):
            mid = 0.5 * (fits + fails)
            fits, fails = (fits, mid) if self.descent_conflict(k, ramp, mid) else (mid, fails)
        note = f"entry lowered to {fits:.2f} m/s: its exit must fit what follows"
        note = f"{cap.note}; {note}" if cap.note else note
        return dataclasses.replace(cap, value_mps=fits, note=note), ""

    def fast_descent(
        self, k: int, ramp: RampAhead, s_m: float, speed_mps: float, refused: RampJudgement
    ) -> RampJudgement:
        """Returns the verdict on a descent the network refuses from its fast band: at or
        above the speed from which the trials around it crossed at every faster speed, up to
        the top speed, checked as a climb's band is (reach, the turns around it, the exit);
        `refused` where the trials vouch for no such band or it clashes."""
        ask = getattr(self.models, "descent_fast_min_speed", None)
        lo = (
            float(ask(length_m=ramp.length_m, angle_rad=ramp.angle_rad, mu=ramp.mu))
            if callable(ask)
            else math.nan
        )
        if not math.isfinite(lo):
            return refused
        top = self.params.top_speed_mps
        note = "fast band of the descent trials"
        bound = SpeedPrediction(lo, lo, 0.0, True, note)
        upper = SpeedPrediction(top, top, 0.0, True, note)
        reason = (
            self._band_problem(lo, top)
            or self.reach_conflict(k, ramp, lo, s_m, speed_mps)
            or self.climb_conflict(k, ramp, lo, what="descent's fast band")
            or self.descent_conflict(k, ramp, top)
        )
        if reason:
            reason = f"{refused.reason}; fast band from {lo:.2f} m/s: {reason}"
        return RampJudgement(refused.probability, not reason, bound, upper, reason)

    def _band_problem(self, lo: float, hi: float) -> str:
        """Returns why the band [lo, hi] admits no speed, or ""."""
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return f"bound not finite ({lo}, {hi})"
        if lo > self.params.top_speed_mps:
            return f"needs {lo:.2f} m/s, more than the vehicle's top speed"
        if lo > hi:
            # The climb's safe band is empty once both bounds carry their uncertainty.
            return f"empty safe band: uphill min {lo:.2f} > uphill max {hi:.2f} m/s"
        return ""

    def reach_conflict(
        self, k: int, ramp: RampAhead, lo_mps: float, s_m: float, speed_mps: float
    ) -> str:
        """Returns why the vehicle, judging a climb from s_m at speed_mps, cannot reach its
        uphill minimum the envelope's reach before the ramp, accelerating at a_brake (or the
        traction limit, if less), or "". (A climb 2.2 m from the start that needed 1.94 m/s
        on mu 0.1 was otherwise taken at once after a replan, and the vehicle hit the wall.)"""
        if not _finite(s_m, speed_mps):
            return ""
        if statically_holdable(abs(ramp.angle_rad), ramp.mu):
            return ""  # friction holds the vehicle on it: it can speed up on the slope itself
        p = self.params
        terrain = self.terrains[k]
        i, i_ramp = np.searchsorted(terrain.path.s_m, [s_m, ramp.s_start_m])
        # The vehicle speeds up over the approach, not over the ground past the ramp.
        mu, decel = mu_and_decel_over(terrain, int(i), int(i_ramp) - 1, self.models, p)
        if not (_finite(mu, decel) and decel > 0.0):
            return "acceleration to the climb not finite"
        room = max(ramp.s_start_m - s_m - p.envelope_reach_m, 0.0)
        accel = min(decel, p.traction.accel_share * mu * GRAVITY_MPS2)
        reach = math.sqrt(max(speed_mps, 0.0) ** 2 + 2.0 * accel * room)
        if reach < lo_mps:
            return (
                f"climb needs {lo_mps:.2f} m/s but from {max(speed_mps, 0.0):.2f} m/s the "
                f"{ramp.s_start_m - s_m:.1f} m left reach only {reach:.2f} m/s"
            )
        return ""

    def descent_conflict(self, k: int, ramp: RampAhead, hi_mps: float) -> str:
        """Returns why a descent steeper than friction can hold cannot be left safely, or "".

        With tan a > mu the vehicle cannot brake on the slope: it leaves it at up to
        sqrt(v^2 + 2 g L (sin a - mu cos a)), entering at the downhill maximum v. The ramp
        trials vouch for that exit onto their run-out, straight on the ramp's mu. Past it,
        the turns after the ramp must allow the exit speed, and above the top speed (which no
        flat trial drove) no other ramp may start before the vehicle has braked back to it.
        """
        a = abs(ramp.angle_rad)
        excess = math.sin(a) - ramp.mu * math.cos(a)
        if excess <= 0.0 or not math.isfinite(hi_mps):
            return ""
        p = self.params
        exit_mps = math.sqrt(max(hi_mps, 0.0) ** 2 + 2.0 * GRAVITY_MPS2 * ramp.length_m * excess)
        if exit_mps > p.top_speed_mps:
            why = self._fast_exit_problem(k, ramp, exit_mps)
            if why:
                return why
        return self.climb_conflict(k, ramp, exit_mps, sides=("after",), what="descent exit")

    def _fast_exit_problem(self, k: int, ramp: RampAhead, exit_mps: float) -> str:
        """Returns why a descent left above the top speed cannot be run out, or ""."""
        p = self.params
        terrain = self.terrains[k]
        path = terrain.path
        i0, i1 = np.searchsorted(path.s_m, [ramp.s_end_m, ramp.s_end_m + p.ramps.descent_runout_m])
        mu_out = float(terrain.mu[i0 : max(i1, i0 + 1)].max())
        if mu_out > ramp.mu * (1.0 + MU_TOL):
            return (
                f"slides off the descent at {exit_mps:.2f} m/s (tan a > mu) onto mu "
                f"{mu_out:g}, more grip than the ramp's {ramp.mu:g} that trials ran out on"
            )
        i = min(len(path) - 1, int(i0))
        mu, decel, _ = mu_and_horizon(terrain, i, float(terrain.mu[i]), self.models, p)
        if not (_finite(mu, decel) and decel > 0.0):
            return "braking after the descent not finite"
        settle_m = (exit_mps**2 - p.top_speed_mps**2) / (2.0 * decel) + p.envelope_reach_m
        for other in terrain.ramps:
            if ramp.s_end_m < other.s_start_m < ramp.s_end_m + settle_m:
                return (
                    f"slides off the descent at {exit_mps:.2f} m/s (tan a > mu), faster "
                    f"than the top speed {p.top_speed_mps:g} m/s, {settle_m:.1f} m of "
                    f"braking before ramp {other.index}"
                )
        return ""

    def climb_conflict(
        self,
        k: int,
        ramp: RampAhead,
        lo_mps: float,
        sides: tuple[str, ...] = ("before", "after"),
        what: str = "climb",
    ) -> str:
        """Returns why a speed of at least lo_mps on the ramp clashes with the turns around
        it, or "": a turn just before it (the vehicle cannot be at lo there and make the
        turn) or just after it (it cannot brake from lo to the turn's speed in the room
        left), judged with the braking envelope against the ramp's heading."""
        terrain = self.terrains[k]
        path = terrain.path
        n = len(path)
        i0 = min(n - 1, int(np.searchsorted(path.s_m, ramp.s_start_m)))
        heading = float(path.heading_rad[i0])
        for side in sides:
            if side == "after":
                exit_s = ramp.s_end_m + self.params.ramps.exit_margin_m
                i = min(n - 1, int(np.searchsorted(path.s_m, exit_s)))
                why = turns_after_clash(terrain, i, heading, lo_mps, what, self.speeds)
            else:
                why = turns_before_clash(terrain, i0, heading, lo_mps, what, self.speeds)
            if why:
                return why
        return ""
