"""The proactive speed planner of sections V-B-2 and V-C-3, as a `Controller`.

At reset it senses every path's terrain (`terrain`), refuses the turns no trial vouches for
(`refusals`) and ranks the paths (`routing`). Every tick is a short pipeline over those
parts, steering with the same pure pursuit as every baseline (section V-A):

    check inputs -> feel the ground (traction) -> blockers (ramps, refused turns; replan)
    -> flat speed (reaction rule) -> eq. 4 (alignment) -> speed decision (ramp bounds)
    -> guards -> record

`decision_trace()` returns, per tick, the inputs, the prediction and its sigma, the active
bound and why it was active (`trace.TickDecision`). The planner sees the learned models only
through `SpeedModels`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning.alignment import AlignmentCheck, pursuit_goal
from terrain_speed.planning.belief_map import GroundBelief
from terrain_speed.planning.corner_friction import corner_mus, turn_mus
from terrain_speed.planning.guards import (
    Runaway,
    Unpin,
    halt_command_mps,
    observation_fault,
    pose_usable,
    speed_up_limit_mps,
    stale_pose_decision,
)
from terrain_speed.planning.memo import MemoModels
from terrain_speed.planning.ramp_bounds import (
    RampBounds,
    RampWatch,
    Refusal,
    near_ramp,
    speed_decision,
)
from terrain_speed.planning.ramps import RampJudge
from terrain_speed.planning.reaction import FlatSpeed, Reach, reaction_rule
from terrain_speed.planning.refusals import first_refused, sense_split_turns, sense_unvouched
from terrain_speed.planning.routing import BrakeToSwitch, Router, Switch
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain, sense_paths, split_mu_at
from terrain_speed.planning.trace import (
    BOUND_FALLBACK,
    BOUND_FLAT,
    BOUND_HALT,
    BOUND_HOLD,
    BOUND_RUNAWAY,
    BOUND_SWITCH,
    BOUND_TRACTION,
    DecisionTrace,
    TickDecision,
)
from terrain_speed.planning.turn_speed import TurnSpeeds
from terrain_speed.vehicle.pursuit import goal_yaw_rate_radps
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath

MIN_CORRIDOR_M = 0.05  # the flat model is never asked for a narrower corridor
Decided = tuple[float, str, float, str]  # (speed, bound, bound's speed, why)


class AdaptivePlanner:
    """Proactive speed planning with replanning (sections V-B-2, V-C-3) as a `Controller`."""

    def __init__(self, models: SpeedModels, params: PlannerParams | None = None):
        self.models = models
        self.params = params or PlannerParams()
        self.active_path = 0
        self.halted: str | None = None
        self._halt_at_m = -math.inf  # where the halt's blocker starts on the active path
        self._course: CourseMap | None = None
        self._trace = DecisionTrace()

    # --- Controller protocol ---------------------------------------------------------------
    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Senses every path's terrain, refuses unvouched turns, and ranks the paths."""
        p, models = self.params, MemoModels(self.models)
        self._course = course
        # Same run, same answers: restart the networks' noise (an optional SpeedModels
        # method), so a run does not depend on the queries of the runs before it.
        reseed = getattr(models, "reseed", None)
        if callable(reseed):
            reseed()
        priority = course.by_priority()
        self.active_path = priority[0]
        self.halted, self._halt_at_m = None, -math.inf
        names = [path.name for path in course.paths]
        clearance = p.sensing.wall_clearance_m if course.walls else 0.0
        # The flat model is asked for the room the vehicle's centre has.
        self.delta_flat_m = max(MIN_CORRIDOR_M, course.deviation_m - clearance)
        self._trace = trace = DecisionTrace()
        speeds = self._speeds = TurnSpeeds(models, p, self.delta_flat_m)

        def judged_turn_mus(c: CourseMap, under: Any, path: ResampledPath) -> Any:
            return turn_mus(corner_mus(c, under, path, p, speeds), path.s_m, models)

        self._judged_turn_mus = judged_turn_mus
        self._paths, self._names, self._models = paths, names, models
        self._rule = reaction_rule(models, speeds, p)
        self._alignment = AlignmentCheck(p, self.delta_flat_m)
        self._ground = GroundBelief(course, p.estimator, p.control_dt_s)
        self._sense(priority)
        if p.routing.cost == "time" and len(paths) > 1:
            self.active_path = self._router.rank_by_time(speeds)
        if callable(reseed):
            reseed()  # the sensing's queries do not change the drive's answers either
        self._unpin = Unpin(p, self._split_mu, trace.event)
        self._runaway = Runaway(p, self._split_mu, trace.event)
        self._ranked_at_start = False
        self._index_shift = -1  # set on a path switch: the loop's index is the old path's
        self._previous_mps = 0.0  # the last command
        self._target_mps = 0.0  # the speed the rules allowed, before the traction limit
        self._last_w = 0.0
        self._last_speed_mps = 0.0
        self._fault_ticks = 0

    def __call__(self, obs: Observation) -> tuple[float, float]:
        """Returns (commanded speed, yaw rate) for this tick and records the decision."""
        if self.halted is not None:
            return self._halt(obs, self.halted)
        fault = observation_fault(obs, len(self._terrains[self.active_path].path))
        if fault:
            return self._fallback(obs, fault)
        surfaces = self._terrains[self.active_path].surface
        events = self._ground.feel(obs, int(surfaces[min(obs.path_index, len(surfaces) - 1)]))
        for event in events:
            self._trace.event(event)
        if events:
            self._sense(self._router.priority, self._router)  # the belief moved: anew
        if not self._ranked_at_start:
            self._ranked_at_start = True
            ranks = self.params.routing.cost == "time" and len(self._terrains) > 1
            if ranks and self._split_mu(obs):
                switch = self._router.rank_at_start(obs, self.active_path)
                if switch is not None:
                    self._follow(switch)
        for _ in range(len(self._terrains)):  # each refusal rejects a path for good
            planned = self._plan(obs)
            if not isinstance(planned, Refusal):
                return planned
            decision = self._router.replan(obs, self.active_path, planned)
            if isinstance(decision, BrakeToSwitch):
                return self._stop(obs, BOUND_SWITCH, decision.why)
            if not isinstance(decision, Switch):
                return self._halt(obs, decision.reason, decision.at_m)
            self._follow(decision)
        raise AssertionError("a switch went to a rejected path")  # replan rejects each one

    def rolling_start(self, command_mps: float, target_mps: float | None = None) -> None:
        """Takes over a vehicle already under way (after `reset`): the last command was
        `command_mps`, on its way to `target_mps` (default: the command), and eq. 4 counts
        from zero (the vehicle is not parked, so its first tick earns no head start)."""
        self._previous_mps = command_mps
        self._target_mps = command_mps if target_mps is None else target_mps
        self._alignment.under_way()

    def terrain(self, k: int) -> PathTerrain:
        """Returns path k's sensed terrain (after `reset`)."""
        return self._terrains[k]

    @property
    def route_time_s(self) -> list[float]:
        """Returns each path's predicted time (nan unless routing by time)."""
        return list(self._router.route_time_s)

    @property
    def turn_speeds(self) -> TurnSpeeds:
        """Returns this course's turn-speed curves (after `reset`)."""
        return self._speeds

    def decision_trace(self) -> dict[str, Any]:
        """Returns the per-tick decisions as named columns, plus the run's events and the
        verdicts on the ramps judged."""
        cols = self._trace.columns()
        names = [path.name for path in self._course.paths] if self._course else []
        cols["ramp_judgements"] = {
            f"{names[k]}/{j}": dataclasses.asdict(v) for (k, j), v in self._judge.judged.items()
        }
        return cols

    # --- sensing and feeling the ground ----------------------------------------------------
    def _sense(self, priority: list[int], old: Router | None = None) -> None:
        """Senses every path's terrain on the map as believed (the map, with the planning mu
        of the surfaces the belief departs on), judges its ramps and refuses its turns; a
        router `old` of an earlier sensing hands on its ranking and rejections."""
        assert self._course is not None
        p, models, speeds = self.params, self._models, self._speeds
        view: Any = self._ground.view()
        terrains = sense_paths(view, self._paths, models, p, self._judged_turn_mus)
        self._terrains = terrains
        judge = self._judge = RampJudge(terrains, models, speeds, p, self._names, self._trace)
        self._ramps = RampWatch(judge, models, p)
        router = Router(judge, self._sense_refusals(self._names), priority,
                        self._course.deviation_m, self._trace)  # fmt: skip
        if old is not None:
            router.adopt(old)
        self._router = router

    # --- the tick --------------------------------------------------------------------------
    def _plan(self, obs: Observation) -> tuple[float, float] | Refusal:
        """Returns the command on the active path, or what refuses it (to replan)."""
        k = self.active_path
        terrain = self._terrains[k]
        i = obs.path_index if self._index_shift < 0 else self._index_shift
        self._index_shift = -1
        reach = terrain.memoised("reach", i, lambda: self._rule.reach(terrain, i))
        if isinstance(reach, str):
            return self._fallback(obs, reach)
        ramps = self._ramps.bounds(k, i, obs, reach, self._rule, self._previous_mps)
        if not isinstance(ramps, RampBounds):
            return ramps if isinstance(ramps, Refusal) else self._fallback(obs, ramps)
        sensing = max(self.params.sensing.range_m, reach.lookahead_m)
        stretch = first_refused(self._router.refused[k], float(terrain.path.s_m[i]), sensing)
        if stretch is not None:
            why = f"not vouched for ({stretch.note})"
            return Refusal(stretch.label, stretch.detail, why, stretch.s_start_m)
        flat = self._rule.flat_speed(terrain, i, obs, reach)
        if isinstance(flat, str):
            return self._fallback(obs, flat)
        return self._command(obs, terrain, i, reach, ramps, flat)

    def _command(
        self,
        obs: Observation,
        terrain: PathTerrain,
        i: int,
        reach: Reach,
        ramps: RampBounds,
        flat: FlatSpeed,
    ) -> tuple[float, float]:
        """Returns the command from the flat speed: eq. 4, the speed decision block, the
        guards; and records the decision."""
        p = self.params
        k, s = self.active_path, float(terrain.path.s_m[i])
        align = self._alignment.check(terrain, i, obs, flat.speed_mps, self._target_mps)
        bound, why = (BOUND_HOLD, align.why) if align.held else (BOUND_FLAT, flat.why)
        v, ramp_kind, ramp_mps = speed_decision(align.speed_mps, ramps.bounds)
        bound_mps = align.speed_mps
        if ramp_kind is not None:
            bound, bound_mps, why = ramp_kind, ramp_mps, ramps.why.get(ramp_kind, "")
        v, bound, bound_mps, why = stale_pose_decision(
            obs, terrain, s, (v, bound, bound_mps, why), p
        )
        v = min(max(v, 0.0), p.top_speed_mps)
        # Eq. 4 holds this target, not the command on its way up to it: under odometry noise
        # eq. 4 passes for single ticks, and a hold of the ramping command would let it rise.
        self._target_mps = v
        mu_tyres = terrain.memoised("mu_under", i, lambda: terrain.mu_under(i))
        share = p.traction.misaligned_share if align.held or align.loose else 1.0
        share *= self._ground.probe_share()  # an unknown or felt surface: speed-ups probe it
        limit, lost = speed_up_limit_mps(
            self._previous_mps, obs.speed_mps, mu_tyres, share, self._ground.steering_lost(), p
        )
        if v > limit:
            v, bound, bound_mps = limit, BOUND_TRACTION, limit
            why += f"; speeding up at {p.traction.accel_share:g} mu g (mu={mu_tyres:g})"
            if lost:
                why += "; held: the body turns slower than commanded"
        steer = self._steer(terrain, i, obs)
        w, unpin = self._unpin.yaw_rate(obs, v, steer, self._previous_mps, self._last_w)
        runaway = self._runaway.check(
            obs,
            self._previous_mps,
            self._last_speed_mps,
            lambda: near_ramp(terrain.ramps, s, p.envelope_reach_m, p.ramps.exit_margin_m),
        )
        if runaway:
            v, w, bound, bound_mps, why = 0.0, 0.0, BOUND_RUNAWAY, 0.0, runaway
        if unpin:
            why += f"; {unpin}"
        self._last_w, self._previous_mps, self._last_speed_mps = w, v, obs.speed_mps
        self._fault_ticks = 0
        pred = TickDecision.flat_fields(flat.prediction)
        row = (obs.time_s, k, s, obs.speed_mps, reach.mu, flat.lookahead_m, flat.theta_rad, *pred)
        aligned = self._alignment.aligned_ticks
        belief = self._ground.fields()
        self._trace.record(TickDecision(*row, aligned, bound, bound_mps, why, v, *belief))
        return v, w

    def _follow(self, switch: Switch) -> None:
        """Makes `switch.path` the active path, from its point `switch.start_index` on."""
        self.active_path = switch.path
        self._index_shift = switch.start_index

    def _split_mu(self, obs: Observation) -> bool:
        """Returns whether the vehicle's tracks are on split mu now."""
        if self._course is None:
            return False
        return split_mu_at(self._course, obs.x_m, obs.y_m, obs.yaw_rad)

    def _sense_refusals(self, names: list[str]) -> list[list[Any]]:
        """Returns, per path, the refused stretches sorted along it, with an event each."""
        out = []
        for k, terrain in enumerate(self._terrains):
            found = []
            for sense in (sense_unvouched, sense_split_turns):
                stretches = sense(terrain, self._speeds, self._speeds.models, self.params)
                for st in stretches:
                    self._trace.event(f"path {names[k]} {st.label} {st.detail}: {st.note}")
                found += stretches
            out.append(sorted(found, key=lambda st: st.s_start_m))
        return out

    def _steer(self, terrain: PathTerrain, i: int, obs: Observation) -> float:
        pursuit = self.params.pursuit
        goal = pursuit_goal(terrain, i, obs, pursuit)
        w = goal_yaw_rate_radps(terrain.path, goal, obs.x_m, obs.y_m, obs.yaw_rad, pursuit)
        return w if math.isfinite(w) else 0.0

    # --- stopping --------------------------------------------------------------------------
    def _halt(self, obs: Observation, reason: str, at_m: float = -math.inf) -> tuple[float, float]:
        """Stops for good, with why, before what blocks the path (at `at_m` along it)."""
        if self.halted is None:
            self.halted, self._halt_at_m = reason, at_m
            self._trace.event(f"t={obs.time_s:.2f} s: halted: {reason}")
        return self._stop(obs, BOUND_HALT, reason, self._halt_at_m)

    def _fallback(self, obs: Observation, fault: str) -> tuple[float, float]:
        """Stops for this tick; halts for good if the fault lasts `fallback.halt_s`."""
        p = self.params
        self._fault_ticks += 1
        self._alignment.fault()
        lasting = self._fault_ticks * p.control_dt_s >= p.fallback.halt_s
        if lasting and self.halted is None:
            self.halted = f"fault for {p.fallback.halt_s:g} s: {fault}"
            self._trace.event(f"t={obs.time_s}: halted: {self.halted}")
        return self._stop(obs, BOUND_FALLBACK, fault)

    def _stop(
        self, obs: Observation, bound: str, why: str, at_m: float = -math.inf
    ) -> tuple[float, float]:
        """Commands a stop (at once, or braking before `at_m` along the path; steering on if
        the pose can be trusted) and records why."""
        terrain = self._terrains[self.active_path]
        usable = pose_usable(obs, len(terrain.path))
        v = 0.0
        if usable and math.isfinite(at_m):
            i = obs.path_index
            room_m = at_m - float(terrain.path.s_m[i]) - self.params.braking.margin_m
            v = halt_command_mps(
                self._previous_mps, obs.speed_mps, room_m, terrain.mu_under(i), self.params
            )
        self._previous_mps, self._target_mps = v, 0.0
        w = self._steer(terrain, obs.path_index, obs) if usable else 0.0
        self._trace.record(
            TickDecision.stop(
                obs.time_s,
                self.active_path,
                obs.speed_mps,
                self._alignment.aligned_ticks,
                bound,
                why,
                self._ground.fields(),
                v,
            )  # fmt: skip
        )
        return v, w
