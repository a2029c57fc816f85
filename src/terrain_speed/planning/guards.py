"""Guards on the command (beyond the paper): what the speed rules cannot see.

- observation checks: a pose or speed that is not finite, or an unusable pose age, makes the
  tick a fallback (stop; halt if it lasts);
- stale pose: on an old pose (odometry dropout) the speed is capped, down to a stop, except
  near a ramp (no stop on a slope);
- traction limit: the command rises by at most a share of mu g per second;
- halt braking: a halt with room before what blocks the path lowers the command at a share
  of mu g (a step to 0 locks the wheels, and locked wheels keep no side grip in a bend);
- unpin: standing still under a command (one track braking on grip, the other spinning on
  ice) caps the yaw rate so the inner wheels push the vehicle on;
- runaway: pushed faster than commanded on split mu (the grippy track drives, the other
  slips), the vehicle stops for a moment.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.ramp_bounds import near_ramp
from terrain_speed.planning.settings import VEHICLE_TRACK_M, PlannerParams
from terrain_speed.planning.terrain import PathTerrain
from terrain_speed.planning.trace import BOUND_STALE
from terrain_speed.world.geometry import wrap_angle

SplitMu = Callable[[Observation], bool]  # whether the two tracks are on split mu now


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def pose_usable(obs: Observation, path_points: int) -> bool:
    """Returns whether the pose is finite and its path index names a point of the path."""
    return (
        _finite(obs.x_m, obs.y_m, obs.yaw_rad)
        and isinstance(obs.path_index, (int, np.integer))
        and 0 <= obs.path_index < path_points
    )


def observation_fault(obs: Observation, path_points: int) -> str:
    """Returns why the observation cannot be used, or "" when it can."""
    if not pose_usable(obs, path_points):
        return (
            f"pose not usable (x={obs.x_m}, y={obs.y_m}, yaw={obs.yaw_rad}, index={obs.path_index})"
        )
    if not _finite(obs.speed_mps):
        return f"speed not finite ({obs.speed_mps})"
    age = getattr(obs, "pose_age_s", 0.0)
    if not (isinstance(age, (int, float)) and math.isfinite(age) and age >= 0.0):
        return f"pose age not usable ({age})"
    return ""


def stale_pose_cap(age_s: float, params: PlannerParams) -> float:
    """Returns the speed cap for a pose `age_s` old: top * (1 - age / stop age), >= 0."""
    return params.top_speed_mps * max(0.0, 1.0 - age_s / params.stale_pose.stop_age_s)


def traction_limit_mps(
    previous_mps: float, speed_mps: float, mu_tyres: float, share: float, params: PlannerParams
) -> float:
    """Returns the fastest command this tick may give: the current speed (the last command
    or the measured speed, whichever is higher; a command that dipped for a tick is not
    ramped up again from the dip) plus what `accel_share` of the friction under the tyres
    adds in one tick, times `share` (the misaligned share while eq. 4 withholds a speed-up)."""
    accel = 0.0 if share == 0.0 else share * params.traction.accel_share * mu_tyres * GRAVITY_MPS2
    return max(previous_mps, speed_mps) + accel * params.control_dt_s


def speed_up_limit_mps(
    previous_mps: float,
    speed_mps: float,
    mu_tyres: float,
    share: float,
    steering_lost: bool,
    params: PlannerParams,
) -> tuple[float, bool]:
    """Returns (`traction_limit_mps` at `share`, whether the steering holds it): above the
    creep speed no rise at all while the body turns slower than commanded (a pivot's yaw lags
    on ice, and creeping is how pursuit turns a vehicle at rest)."""
    held = steering_lost and max(previous_mps, speed_mps) >= params.alignment.creep_mps
    limit = traction_limit_mps(previous_mps, speed_mps, mu_tyres, 0.0 if held else share, params)
    return limit, held


def halt_command_mps(
    previous_mps: float, speed_mps: float, room_m: float, mu_tyres: float, params: PlannerParams
) -> float:
    """Returns the command of a halt `room_m` before what blocks the path: the last command
    lowered by `braking.halt_share` of mu g per second, or by the deceleration that stops the
    vehicle's speed in the room if that is more; 0 with no room left."""
    if not room_m > 0.0:
        return 0.0
    gentle = params.braking.halt_share * mu_tyres * GRAVITY_MPS2
    decel = max(gentle, speed_mps * speed_mps / (2.0 * room_m))
    return max(0.0, previous_mps - decel * params.control_dt_s)


class Unpin:
    """Frees a vehicle pinned on split mu by capping its yaw rate for a while."""

    def __init__(self, params: PlannerParams, split_mu: SplitMu, event: Callable[[str], None]):
        self.params = params
        self.split_mu = split_mu
        self.event = event
        self._still_ticks = 0
        self._unpin_ticks = 0
        self._last_yaw = math.nan

    def yaw_rate(
        self, obs: Observation, v: float, w: float, previous_mps: float, last_w: float
    ) -> tuple[float, str]:
        """Returns the yaw rate to command for (v, w), and why it was capped ("" if not).

        After `after_s` standing still (or grinding on split mu) under a command of at least
        the creep speed, |omega| is capped for `for_s` so the inner wheels turn at
        `inner_share` of v. `previous_mps` and `last_w` are the last tick's command."""
        p = self.params
        u = p.unpin
        dt = p.control_dt_s
        yaw_rate = (
            abs(wrap_angle(obs.yaw_rad - self._last_yaw)) / dt
            if math.isfinite(self._last_yaw)
            else math.inf
        )
        self._last_yaw = obs.yaw_rad
        grinding = (
            abs(obs.speed_mps) < u.speed_share * previous_mps
            and yaw_rate < 0.5 * abs(last_w)
            and self.split_mu(obs)
        )
        if previous_mps >= p.alignment.creep_mps and (abs(obs.speed_mps) < 0.05 or grinding):
            self._still_ticks += 1
        else:
            self._still_ticks = 0
        if self._still_ticks * dt >= u.after_s:
            self._still_ticks = 0
            self._unpin_ticks = round(u.for_s / dt)
            self.event(f"t={obs.time_s:.2f} s: standing still under {v:.2f} m/s: unpin")
        if self._unpin_ticks <= 0:
            return w, ""
        self._unpin_ticks -= 1
        cap = 2.0 * (1.0 - u.inner_share) * v / VEHICLE_TRACK_M
        if abs(w) <= cap:
            return w, ""
        return math.copysign(cap, w), f"standing still: yaw rate capped at {cap:.2f} rad/s"


class Runaway:
    """Stops a vehicle pushed faster than commanded (or backing) on split mu off any ramp
    (where gravity may push). The command is the reference: the servo tracks it within
    ~0.05 m/s a tick, and a vehicle braking for a turn is above its falling command but
    slowing (not a runaway)."""

    def __init__(self, params: PlannerParams, split_mu: SplitMu, event: Callable[[str], None]):
        self.params = params
        self.split_mu = split_mu
        self.event = event
        self._ticks = 0

    def check(
        self,
        obs: Observation,
        previous_mps: float,
        last_speed_mps: float,
        on_ramp: Callable[[], bool],
    ) -> str:
        """Returns why the vehicle stops this tick, or "". `previous_mps` is the last
        command, `last_speed_mps` the last tick's measured speed, `on_ramp()` whether the
        vehicle may be on a ramp (asked only when it matters)."""
        p = self.params.runaway
        if self._ticks > 0:
            self._ticks -= 1
            return f"split-mu runaway: stopped for {p.stop_s:g} s"
        v = obs.speed_mps
        pushed = v > previous_mps + p.excess_mps and v > last_speed_mps
        reversed_ = v < -p.excess_mps and v < last_speed_mps  # commands are never negative
        if not ((pushed or reversed_) and self.split_mu(obs) and not on_ramp()):
            return ""
        self._ticks = max(0, round(p.stop_s / self.params.control_dt_s) - 1)
        why = (
            f"split-mu runaway: {v:.2f} m/s and {'speeding up' if pushed else 'backing faster'}"
            f" under a {previous_mps:.2f} m/s command: stopping for {p.stop_s:g} s"
        )
        self.event(f"t={obs.time_s:.2f} s: {why}")
        return why


def stale_pose_decision(
    obs: Observation,
    terrain: PathTerrain,
    s_m: float,
    decided: tuple[float, str, float, str],
    p: PlannerParams,
) -> tuple[float, str, float, str]:
    """Returns (speed, bound, bound value, why) capped for an old pose: the vehicle may be up
    to v * age further along than it believes, and steers on an old heading. Near a ramp the
    band is kept (no stop on a slope)."""
    v, bound, bound_mps, why = decided
    age = float(getattr(obs, "pose_age_s", 0.0))
    if not age > p.stale_pose.after_s:
        return decided
    drift = max(obs.speed_mps * age, 0.0)
    if near_ramp(terrain.ramps, s_m, p.envelope_reach_m + drift, p.ramps.exit_margin_m):
        kept = f"; pose {age:.2f} s old but on a ramp: its band kept (no stop on a slope)"
        return v, bound, bound_mps, why + kept
    cap = stale_pose_cap(age, p)
    if v <= cap:
        return decided
    why = (
        f"pose {age:.2f} s old: capped at {cap:.2f} m/s"
        if cap > 0.0
        else f"pose {age:.2f} s old (>= {p.stale_pose.stop_age_s:g} s): stop until fresh"
    )
    return cap, BOUND_STALE, cap, why
