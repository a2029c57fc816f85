"""The alignment check of eq. (4): no speed-up until the heading has fitted the path.

A higher speed is taken only after |phi_x - psi_tau| < epsilon for n_a ticks in a row
(psi_tau: the bearing to pure pursuit's intermediate goal, so eq. 4 asks whether the vehicle
points where pursuit steers it); a lower one at once. "The current speed is held" (section
V-B-2) is read as the last target, not the measured speed: on ice the vehicle slides faster
than it is commanded. Beyond the paper: a vehicle parked lined up at the start passes at
once; held at (near) rest inside a corner no heading fits, it creeps; and with the
"friction" rule epsilon also covers an error pure pursuit corrects without slipping and
within the corridor (`friction_eps_rad`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from terrain_speed.control.controller import Observation
from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.settings import PlannerParams
from terrain_speed.planning.terrain import PathTerrain
from terrain_speed.vehicle.pursuit import PursuitParams, intermediate_goal_index
from terrain_speed.world.geometry import ResampledPath, wrap_angle


def alignment_gate(
    flat_mps: float, previous_mps: float, aligned_ticks: int, required_ticks: int
) -> tuple[float, bool]:
    """Returns (speed, held): a speed above the previous target is taken only after
    `required_ticks` aligned ticks (eq. 4); a lower one is always taken at once."""
    if flat_mps > previous_mps and aligned_ticks < required_ticks:
        return previous_mps, True
    return flat_mps, False


def misalignment_rad(
    path: ResampledPath, i: int, x_m: float, y_m: float, yaw_rad: float, pursuit: PursuitParams
) -> float:
    """Returns |phi_x - psi_tau| of eq. (4): the heading against the bearing to pure
    pursuit's intermediate goal from point i."""
    g = intermediate_goal_index(path, i, x_m, y_m, pursuit)
    return goal_misalignment_rad(path, g, x_m, y_m, yaw_rad)


def goal_misalignment_rad(
    path: ResampledPath, goal: int, x_m: float, y_m: float, yaw_rad: float
) -> float:
    """Returns |phi_x - psi_tau| of eq. (4) against the intermediate goal `goal`."""
    bearing = math.atan2(path.ys[goal] - y_m, path.xs[goal] - x_m)
    return abs(wrap_angle(bearing - yaw_rad))


def pursuit_goal(terrain: PathTerrain, i: int, obs: Observation, pursuit: PursuitParams) -> int:
    """Returns pure pursuit's intermediate goal from point i for the vehicle at `obs`
    (asked by eq. 4 and by the steering each tick: found once per pose)."""
    x, y = obs.x_m, obs.y_m
    return terrain.memoised(
        "pursuit_goal", (i, x, y), lambda: intermediate_goal_index(terrain.path, i, x, y, pursuit)
    )


def friction_eps_rad(
    terrain: PathTerrain,
    i: int,
    target_mps: float,
    obs: Observation,
    delta_m: float,
    params: PlannerParams,
) -> float:
    """Returns the largest heading error that pure pursuit corrects at `target_mps` without
    slipping and within the corridor `delta_m` (the flat model's).

    Eq. 2 answers an error e with the yaw rate gain * e, which at speed v asks a lateral
    acceleration gain * v * e: it must fit the friction the misaligned traction ramp leaves,
    sqrt(1 - share^2) mu g (mu the lowest under the footprint from the vehicle to the pursuit
    goal). The error decays at the rate gain, so the vehicle drifts about v * e / gain
    sideways meanwhile: it must fit the room left in the corridor."""
    if not target_mps > 0.0:
        return math.inf
    path = terrain.path
    r = terrain.footprint_points
    horizon = params.pursuit.horizon_points
    mu = float(terrain.under[max(0, i - r) : i + horizon + 1].min())
    share = min(1.0, params.traction.misaligned_share * params.traction.accel_share)
    lateral = math.sqrt(1.0 - share * share) * mu * GRAVITY_MPS2
    off_m = math.hypot(obs.x_m - path.xs[i], obs.y_m - path.ys[i])
    room = max(0.0, delta_m - off_m)
    gain = params.pursuit.gain
    return min(lateral / (gain * target_mps), gain * room / target_mps)


class Alignment(NamedTuple):
    """Eq. 4's answer at one tick."""

    speed_mps: float  # the flat speed, or the target held
    held: bool  # a faster speed was withheld
    loose: bool  # aligned by the friction rule's wider epsilon only
    why: str  # why it was held ("" when not)


class AlignmentCheck:
    """Eq. 4's counter of aligned ticks, with the hold and creep that follow from it."""

    def __init__(self, params: PlannerParams, delta_m: float):
        self.params = params
        self.delta_m = delta_m  # the flat model's corridor
        self.aligned_ticks = 0
        self._first_tick = True
        self._held_ticks = 0

    def under_way(self) -> None:
        """Counts from zero, as for a vehicle already moving (no parked head start)."""
        self.aligned_ticks = 0
        self._first_tick = False

    def fault(self) -> None:
        """Starts the count again (a tick the planner could not judge)."""
        self.aligned_ticks = 0

    def check(
        self, terrain: PathTerrain, i: int, obs: Observation, flat_mps: float, target_mps: float
    ) -> Alignment:
        """Returns the speed eq. 4 lets through this tick, given the flat speed and the
        previous tick's target."""
        p = self.params
        a = p.alignment
        goal = pursuit_goal(terrain, i, obs, p.pursuit)
        off = goal_misalignment_rad(terrain.path, goal, obs.x_m, obs.y_m, obs.yaw_rad)
        loose = (
            off >= a.eps_rad
            and a.eps_rule == "friction"
            and off < friction_eps_rad(terrain, i, flat_mps, obs, self.delta_m, p)
        )
        if off < a.eps_rad or loose:
            # A vehicle parked at the start is not mid-swing: aligned on its first tick, it
            # counts as aligned n_a ticks.
            self.aligned_ticks = a.ticks if self._first_tick else self.aligned_ticks + 1
        else:
            self.aligned_ticks = 0
        self._first_tick = False
        v, held = alignment_gate(flat_mps, target_mps, self.aligned_ticks, a.ticks)
        self._held_ticks = self._held_ticks + 1 if held else 0
        if not held:
            return Alignment(v, False, loose, "")
        why = f"heading off the path for {a.ticks - self.aligned_ticks} more tick(s)"
        creep = min(flat_mps, a.creep_mps)
        held_s = self._held_ticks * p.control_dt_s
        if v < creep and held_s >= a.hold_max_s:
            # Held at (near) rest inside a corner no heading fits the path up to the pursuit
            # goal, eq. (4) cannot pass until the vehicle moves: creep so pursuit turns it.
            v = creep
            why += f"; held {held_s:.1f} s: creeping at {v:.2f} m/s"
        return Alignment(v, True, loose, why)
