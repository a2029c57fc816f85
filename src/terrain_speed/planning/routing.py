"""Which path to follow (the paper's modified A*): a priority over the course's paths, and
the switch to the next one when something ahead blocks the active path.

The priority is the paper's cost, the shortest path first, or (`routing.cost` "time", beyond
the paper) the time the planner's own bounds predict (`predicted_time_s`). A switch goes to
the next path by priority that passes within a share of delta of the vehicle and on which
nothing in sight blocks it; if none is left, the vehicle halts.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.alignment import misalignment_rad
from terrain_speed.planning.envelope import GRAVITY_MPS2, turn_envelope
from terrain_speed.planning.horizon import mu_and_horizon, mu_and_lookahead
from terrain_speed.planning.ramp_bounds import Refusal
from terrain_speed.planning.ramps import RampJudge
from terrain_speed.planning.refusals import UnvouchedStretch, first_refused
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.trace import DecisionTrace
from terrain_speed.planning.turn_speed import TurnSpeeds


class Switch(NamedTuple):
    """Follow path `path` from its point `start_index` on."""

    path: int
    start_index: int


class BrakeToSwitch(NamedTuple):
    """Brake on the old path first: the switch's heading change asks for the creep speed."""

    why: str


class Halt(NamedTuple):
    """No path is left."""

    reason: str
    at_m: float = -math.inf  # where the blocker starts on the active path


Decision = Switch | BrakeToSwitch | Halt


class Router:
    """The paths' priority and the switches between them."""

    def __init__(
        self,
        judge: RampJudge,
        refused: list[list[UnvouchedStretch]],
        priority: list[int],
        delta_m: float,
        trace: DecisionTrace,
    ):
        self.judge = judge
        self.terrains = judge.terrains
        self.params: PlannerParams = judge.params
        self.models: SpeedModels = judge.models
        self.refused = refused  # per path, the refused stretches along it
        self.priority = priority
        self.delta_m = delta_m
        self.trace = trace
        self.names = judge.names
        self.route_time_s = [math.nan] * len(self.terrains)
        self._rejected: set[int] = set()

    def adopt(self, old: Router) -> None:
        """Takes over an earlier router's ranking and rejections (the terrain was sensed
        again: the paths stay what the run has made of them)."""
        self.priority = list(old.priority)
        self.route_time_s = list(old.route_time_s)
        self._rejected = set(old._rejected)

    def rank_by_time(self, speeds: TurnSpeeds) -> int:
        """Ranks the paths by predicted time (stable: equal times keep the distance order)
        and returns the first."""
        self.route_time_s = [self.predicted_time_s(k, speeds) for k in range(len(self.terrains))]
        self.priority = sorted(self.priority, key=lambda k: self.route_time_s[k])
        self.trace.event(
            "route by predicted time: "
            + ", ".join(f"{self.names[k]} {self.route_time_s[k]:.1f} s" for k in self.priority)
        )
        return self.priority[0]

    def rank_at_start(self, obs: Observation, active: int) -> Switch | None:
        """Re-ranks on the first tick, where the vehicle's heading is known, on split mu:
        a path more than eps off the heading ranks last, since a turn on the spot there
        pushes the vehicle sideways (the grippy track drives, the other slips). Returns the
        switch to a new first path, or None."""
        p = self.params
        for k, terrain in enumerate(self.terrains):
            cand = terrain.path
            idx = cand.nearest_index(obs.x_m, obs.y_m, -1)
            off = misalignment_rad(cand, idx, obs.x_m, obs.y_m, obs.yaw_rad, p.pursuit)
            if off > p.alignment.eps_rad:
                self.route_time_s[k] = math.inf
        ranked = sorted(self.priority, key=lambda k: self.route_time_s[k])
        if ranked != self.priority:
            self.priority = ranked
            self.trace.event(
                f"t={obs.time_s:.2f} s: start on split mu: paths off the heading ranked last: "
                + ", ".join(f"{self.names[k]} {self.route_time_s[k]:.1f} s" for k in ranked)
            )
        if ranked[0] == active:
            return None
        return Switch(ranked[0], self.terrains[ranked[0]].path.nearest_index(obs.x_m, obs.y_m, -1))

    def blocked_ahead(self, k: int, s_m: float, sensing_m: float, speed_mps: float) -> str:
        """Returns what blocks path k within sensing range of s (the first untraversable ramp
        or refused turn), or "" if nothing does."""
        for ramp in self.terrains[k].ramps:
            if ramp.s_end_m + self.params.ramps.exit_margin_m < s_m:
                continue
            if ramp.s_start_m - s_m > sensing_m:
                break
            if not self.judge.judge(k, ramp, s_m, speed_mps).traversable:
                return f"ramp {ramp.index} not traversable"
        stretch = first_refused(self.refused[k], s_m, sensing_m)
        return f"{stretch.label} not vouched for" if stretch is not None else ""

    def replan(self, obs: Observation, active: int, refusal: Refusal) -> Decision:
        """Returns where to go now that `refusal` blocks the active path."""
        p = self.params
        self._rejected.add(active)
        radius = p.routing.replan_radius_fraction * self.delta_m
        tried = []
        for k in self.priority:
            if k in self._rejected:
                continue
            cand = self.terrains[k].path
            idx = cand.nearest_index(obs.x_m, obs.y_m, -1)
            dist = cand.distance_m(obs.x_m, obs.y_m, idx)
            if dist > radius:
                frac = p.routing.replan_radius_fraction
                share = "delta/2" if frac == 0.5 else f"{frac:g} delta"
                tried.append(f"{self.names[k]}: {dist:.2f} m away > {share} = {radius:.2f} m")
                continue
            _, lookahead = mu_and_lookahead(self.terrains[k], idx, self.models)
            sensing = max(p.sensing.range_m, lookahead)
            blocked = self.blocked_ahead(k, float(cand.s_m[idx]), sensing, obs.speed_mps)
            if blocked:
                self._rejected.add(k)
                tried.append(f"{self.names[k]}: {blocked}")
                continue
            # A switch asks for its heading change at the vehicle, with no lead-in: one of
            # more than eps is made at no more than the creep speed (pure pursuit pivots
            # there); until then the vehicle brakes on along the old path.
            off = misalignment_rad(cand, idx, obs.x_m, obs.y_m, obs.yaw_rad, p.pursuit)
            if off > p.alignment.eps_rad and obs.speed_mps > p.alignment.creep_mps:
                return BrakeToSwitch(
                    f"braking to {p.alignment.creep_mps:g} m/s to switch to "
                    f"{self.names[k]} ({math.degrees(off):.0f} deg off the vehicle's heading)"
                )
            old = self.names[active]
            self.trace.event(
                f"t={obs.time_s:.2f} s: replanned {old} -> {self.names[k]} "
                f"({refusal.label} of {old} {refusal.detail} {refusal.verdict})"
            )
            return Switch(k, idx)
        reason = (
            f"{refusal.label} of path {self.names[active]} {refusal.detail} {refusal.verdict}"
            " and no other path" + (f" ({'; '.join(tried)})" if tried else "")
        )
        return Halt(reason, refusal.at_m)

    def predicted_time_s(self, k: int, speeds: TurnSpeeds) -> float:
        """Returns the time path k would take under the planner's own bounds, or inf if the
        planner would refuse it (an untraversable ramp or a refused turn anywhere on it).

        Every `step_m` along the path: the braking envelope for a vehicle heading along the
        path there, capped by the band of any ramp from the envelope's reach before it to
        its end; then from rest, speeding up at the traction limit (at most the braking
        deceleration there) and braking to the creep speed at the goal; time at no less
        than the creep speed. An estimate for ranking: it leaves out eq. 4's holds and the
        ramp-entry rules."""
        if self.refused[k]:
            return math.inf
        profile = self._speed_profile(k, speeds)
        if profile is None:
            return math.inf
        s_m, v, decel_pts, accel_pts = profile
        return _profile_time_s(s_m, v, decel_pts, accel_pts, self.params.alignment.creep_mps)

    def _speed_profile(
        self, k: int, speeds: TurnSpeeds
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """Returns (s, speed cap, deceleration, acceleration) at the estimate's points, or
        None where the planner would refuse the path."""
        p = self.params
        terrain = self.terrains[k]
        path = terrain.path
        n = len(path)
        stride = max(1, round(p.routing.step_m / path.spacing_m))
        idx = np.unique(np.append(np.arange(0, n, stride), n - 1))
        v = np.full(len(idx), p.top_speed_mps)
        decel_pts = np.empty(len(idx))
        accel_pts = np.empty(len(idx))
        for q, i in enumerate(idx.tolist()):
            mu, _ = mu_and_lookahead(terrain, i, self.models)
            mu, decel, horizon = mu_and_horizon(terrain, i, mu, self.models, p)
            if not (all(map(math.isfinite, (mu, decel, horizon))) and decel > 0.0):
                return None
            heading = float(path.heading_rad[i])
            env = turn_envelope(terrain, i, heading, (mu, decel, horizon), speeds, p)
            if isinstance(env, str):
                return None
            v[q] = min(v[q], env.speed_mps)
            here = float(terrain.decel_mps2[i]) if p.envelope.friction == "per_point" else decel
            decel_pts[q] = here
            accel_pts[q] = min(here, p.traction.accel_share * terrain.mu_under(i) * GRAVITY_MPS2)
        s_m = path.s_m[idx]
        for ramp in terrain.ramps:
            verdict = self.judge.verdict(k, ramp, 0.0, 0.0)  # as if judged from rest there
            if not verdict.traversable:
                return None
            hi = verdict.band_mps()[1]
            on = (s_m >= ramp.s_start_m - p.envelope_reach_m) & (s_m <= ramp.s_end_m)
            v[on] = np.minimum(v[on], max(hi, 0.0))
        return s_m, v, decel_pts, accel_pts


def _profile_time_s(
    s_m: np.ndarray, v: np.ndarray, decel: np.ndarray, accel: np.ndarray, creep_mps: float
) -> float:
    """Returns the time along a speed profile from rest to the creep speed at its end,
    speeding up at `accel` and braking at `decel` per point."""
    v = np.maximum(v, 0.0)
    v[0] = 0.0  # from rest
    v[-1] = min(v[-1], creep_mps)  # stopping at the goal
    ds = np.diff(s_m)
    for q in range(len(v) - 1):  # speeding up
        v[q + 1] = min(v[q + 1], math.sqrt(v[q] ** 2 + 2.0 * accel[q] * ds[q]))
    for q in range(len(v) - 2, -1, -1):  # braking
        v[q] = min(v[q], math.sqrt(v[q + 1] ** 2 + 2.0 * decel[q] * ds[q]))
    mean = np.maximum(0.5 * (v[:-1] + v[1:]), creep_mps)
    return float(np.sum(ds / mean))
