"""Feeling the ground: an online estimate of mu per map surface, from the Jackal's own sensors.

The accelerometer reads specific force, the contact forces per unit mass, so gravity, and
with it the slope, drops out of what it says about the tyres: the friction they use is
u = |f_xy| / f_z. Low-passed over `filter_s`, u bounds mu from below wherever they grip
(mu >= u / `grip_margin`; less what the filter still holds from another surface, or from
a body pitching or rolling over `tilt_rate_radps`, whose frame is not the contact plane's).
Where they slide (the encoders' surface speed leaves the body's speed by `slip_mps` plus
`slip_ratio` of it, both sides turning alike) they are at their
limit and the force along the slip is mu times the normal force (read along the filtered
force, and only while that points the way the tyres slip). Per surface the estimator
keeps that ratio over the sliding ticks (faded sums of both raw forces, with the residuals
for its standard error: MuJoCo's contact chatter puts up to +-3 m/s2 on single samples, which
the sums average out), forgotten over `forget_m` of travel so that newer evidence counts more.

The friction a surface is planned with (`Belief`): the map's until the sliding evidence puts
mu below map / `map_tolerance` with confidence; from then on ("felt") the evidence's lower
bound or the grip proven since the last slide, whichever is higher, until the tyres prove
the map's grip again. Where the map says unknown: the grip proven (at least `unknown_mu`,
the most slippery trained mu) until the sliding evidence puts mu above `unknown_mu`, or
below `unknown_mu` / `map_tolerance` with confidence; then as felt. Speed-ups on felt and
unknown surfaces probe them (`probe_share`): they rise faster, so they either prove more grip
or slide and measure mu. The gyro's yaw rate against the commanded one tells when the grip is
spent on a turn the body does not follow (`steering_lost`): the planner then holds its
speed-ups.

It follows friction estimation at the limit of adhesion (Gustafsson, "Slip-based tire-road
friction estimation", Automatica 33(6), 1997; Rajamani et al., "Algorithms for real-time
estimation of individual wheel tire-road friction coefficients", IEEE/ASME Trans.
Mechatronics 17(6), 2012), reduced to what a skid-steer's IMU and encoders give.
"""

from __future__ import annotations

import dataclasses
import math

from terrain_speed.control.controller import Observation
from terrain_speed.planning.envelope import GRAVITY_MPS2
from terrain_speed.planning.settings import EstimatorSettings
from terrain_speed.vehicle.jackal import VehicleParams

WHEEL_RADIUS_M = VehicleParams().wheel_radius_m
MIN_NORMAL_SHARE = 0.3  # a filtered normal force under this share of g: airborne, no reading
MU_FLOOR = 0.001  # the course format's lowest mu: no bound goes below it

SOURCE_MAP = "map"  # planned with the map's mu: nothing contradicts it
SOURCE_FELT = "felt"  # the evidence's lower bound: the ground is below the map, or was unknown
SOURCE_PROVEN = "proven"  # an unknown surface: the grip the tyres have proven so far
SOURCE_UNKNOWN = "unknown"  # an unknown surface not felt yet: the most slippery plausible mu


@dataclasses.dataclass(frozen=True)
class Belief:
    """What one surface's friction is believed to be, and the mu it is planned with."""

    planning_mu: float
    source: str  # SOURCE_*
    estimate_mu: float  # the sliding evidence's estimate (nan: none yet)
    bound_mu: float  # a lower bound on mu: the sliding evidence's, or the grip proven if higher


class _Evidence:
    """One surface's sliding ticks (faded sums), the grip proven since the last of them, and
    whether they have contradicted the map."""

    __slots__ = ("felt", "grip_mu", "sums")

    def __init__(self) -> None:
        self.sums = [0.0] * 6  # w, w f, w n, w2 f f, w2 f n, w2 n n
        self.grip_mu = 0.0
        self.felt = False

    @property
    def windows(self) -> float:
        """Returns the sliding evidence's weight, in filter windows."""
        return self.sums[0]

    def fade(self, keep: float) -> None:
        k2, s = keep * keep, self.sums
        s[0] *= keep
        s[1] *= keep
        s[2] *= keep
        s[3] *= k2
        s[4] *= k2
        s[5] *= k2

    def add(self, weight: float, force: float, normal: float) -> None:
        """Adds a sliding tick: the force along the slip and the normal force (per mass)."""
        s, w2 = self.sums, weight * weight
        s[0] += weight
        s[1] += weight * force
        s[2] += weight * normal
        s[3] += w2 * force * force
        s[4] += w2 * force * normal
        s[5] += w2 * normal * normal
        self.grip_mu = 0.0  # grip is proven afresh after each slide

    def clear(self) -> None:
        self.sums = [0.0] * 6
        self.felt = False

    def bounds(self, s: EstimatorSettings) -> tuple[float, float, float]:
        """Returns (estimate, lower, upper) of mu: the ratio of the summed forces and its
        standard error (fading scales both alike, so it keeps its confidence)."""
        _, f, n, ff, fn, nn = self.sums
        mu = f / n
        residual = max(0.0, ff - 2.0 * mu * fn + mu * mu * nn)
        err = s.confidence_z * max(math.sqrt(residual) / n, s.sample_std_share * abs(mu))
        return mu, max(MU_FLOOR, mu - err), mu + err


class TractionEstimator:
    """Filters the IMU and encoders each tick and keeps the evidence per map surface."""

    def __init__(self, settings: EstimatorSettings, map_mus: list[float], dt_s: float):
        self.settings = settings
        self.map_mus = map_mus  # per surface (nan: unknown)
        self._alpha = min(1.0, dt_s / settings.filter_s)
        self._alpha_fast = min(1.0, 3.0 * self._alpha)  # slides start and end sharply
        self._dt_s = dt_s
        self._evidence = [_Evidence() for _ in map_mus]
        self._f = [0.0, 0.0, GRAVITY_MPS2]  # the specific force, low-passed (body frame)
        self._slip = 0.0
        self.used_mu = 0.0  # the filtered friction in use (for the trace)
        self.sliding = False
        self._yaw = [0.0, 0.0]  # the gyro's yaw rate and the commanded one, low-passed
        self._tilt = [0.0, 0.0]  # the gyro's roll and pitch rates, low-passed
        # What the filtered force still holds of readings that prove no grip here (another
        # surface, a tilting body): its |f_xy| then, times (1 - alpha) per tick since.
        self._surface = -1
        self._carried_mps2 = 0.0

    def update(self, obs: Observation, surface: int) -> None:
        """Takes one tick's readings with the vehicle on map surface `surface`."""
        s = self.settings
        ax, ay, az = obs.accel_mps2
        fl, fr, rl, rr = obs.wheel_speeds_radps
        wheels = WHEEL_RADIUS_M * 0.25 * (fl + fr + rl + rr)
        slip = wheels - obs.speed_mps
        self._slip += self._alpha_fast * (slip - self._slip)
        yaw = self._yaw
        yaw[0] += self._alpha * (obs.gyro_radps[2] - yaw[0])
        yaw[1] += self._alpha * (obs.cmd_yaw_rate_radps - yaw[1])
        tilt = self._tilt
        tilt[0] += self._alpha * (obs.gyro_radps[0] - tilt[0])
        tilt[1] += self._alpha * (obs.gyro_radps[1] - tilt[1])
        tilting = max(abs(tilt[0]), abs(tilt[1])) > s.tilt_rate_radps
        self._carried_mps2 *= 1.0 - self._alpha
        along, across, normal = self._forces(ax, ay, az)
        if surface != self._surface or tilting:
            self._surface = surface
            self._carried_mps2 = max(self._carried_mps2, math.hypot(along, across))
        keep = math.exp(-abs(obs.speed_mps) * self._dt_s / s.forget_m)
        for ev in self._evidence:
            ev.fade(keep)
        self.sliding = False
        if normal < MIN_NORMAL_SHARE * GRAVITY_MPS2:
            return
        self.used_mu = math.hypot(along, across) / normal
        ev = self._evidence[surface]
        # A skid-steer turns by scrubbing: its body runs slower than its wheels' mean, so
        # slip is read only while the two sides turn alike.
        limit = s.slip_mps + s.slip_ratio * abs(wheels)
        turning = WHEEL_RADIUS_M * 0.5 * abs(fr + rr - fl - rl) > limit
        moving = max(abs(obs.speed_mps), abs(wheels)) > s.slip_mps
        steady = abs(slip) > limit and slip * self._slip > 0.0  # this tick's slip agrees
        self.sliding = abs(self._slip) > limit and steady and moving and not turning
        if self.sliding:
            # The friction force's direction is the filtered force's; this tick's reading
            # projected on it is unbiased however the vehicle slides (along or sideways).
            # A sliding tyre pushes the way it slips: a filtered force along the body the
            # other way is the filter's memory of before the slide, no direction for it.
            size = math.hypot(along, across)
            if along * slip >= 0.0:
                ev.add(self._alpha, (ax * along + ay * across) / size if size > 0.0 else 0.0, az)
        else:
            # The filter's memory of the surface before is no grip of this one.
            used = math.hypot(along, across) - self._carried_mps2
            proven = max(0.0, used - s.grip_noise_mps2) / normal
            ev.grip_mu = max(ev.grip_mu, proven / s.grip_margin)
        self._judge_map(ev, self.map_mus[surface])

    def _forces(self, ax: float, ay: float, az: float) -> tuple[float, float, float]:
        """Returns the accelerometer's specific force, low-passed (along, across, normal)."""
        a, f = self._alpha, self._f
        f[0] += a * (ax - f[0])
        f[1] += a * (ay - f[1])
        f[2] += a * (az - f[2])
        return f[0], f[1], f[2]

    def _judge_map(self, ev: _Evidence, map_mu: float) -> None:
        """Marks the map contradicted when the evidence puts mu below map / tolerance with
        confidence; trusts it again once the tyres have proven the map's grip."""
        s = self.settings
        if math.isnan(map_mu):
            return
        if ev.felt and ev.grip_mu >= map_mu / s.map_tolerance:
            ev.clear()
        elif not ev.felt and ev.windows >= s.min_samples:
            ev.felt = ev.bounds(s)[2] < map_mu / s.map_tolerance

    def belief(self, surface: int) -> Belief:
        """Returns the belief on `surface` and the mu it is planned with."""
        s, ev = self.settings, self._evidence[surface]
        map_mu = self.map_mus[surface]
        estimate = bound = upper = math.nan
        if ev.windows > 0.0 and ev.sums[2] > 0.0:
            estimate, bound, upper = ev.bounds(s)
        if not math.isnan(map_mu):
            if not ev.felt:  # planned on the map; the bound is what the tyres have shown
                shown = ev.grip_mu if math.isnan(bound) else max(bound, ev.grip_mu)
                return Belief(map_mu, SOURCE_MAP, estimate, shown if shown > 0.0 else math.nan)
            planned = min(map_mu, max(bound, ev.grip_mu))
            return Belief(planned, SOURCE_FELT, estimate, planned)
        # An unknown surface's prior, the most slippery trained mu, is contradicted as a map
        # is: by evidence of more grip, or of less with confidence (the bound on ice is wide).
        if ev.windows >= s.min_samples and (
            bound >= s.unknown_mu or upper < s.unknown_mu / s.map_tolerance
        ):
            planned = max(bound, ev.grip_mu, MU_FLOOR)
            return Belief(planned, SOURCE_FELT, estimate, planned)
        if ev.grip_mu > s.unknown_mu:
            return Belief(ev.grip_mu, SOURCE_PROVEN, estimate, ev.grip_mu)
        return Belief(s.unknown_mu, SOURCE_UNKNOWN, estimate, bound)

    def steering_lost(self) -> bool:
        """Returns whether the body turns at under `yaw_response` of the yaw rate commanded
        (filtered; commands over `yaw_response_min_radps` only): the tyres' grip is spent,
        and a speed-up would take what is left from the turn."""
        s = self.settings
        measured, commanded = self._yaw
        if s.yaw_response <= 0.0 or abs(commanded) < s.yaw_response_min_radps:
            return False
        return measured * math.copysign(1.0, commanded) < s.yaw_response * abs(commanded)

    def probe_share(self, surface: int) -> float:
        """Returns the multiple of the traction limit speed-ups on `surface` rise at: its mu
        unknown (`unknown_probe_share`) or felt below the map (`probe_share`), so that a
        faster rise either proves more grip or slides (and measures mu); else 1."""
        if math.isnan(self.map_mus[surface]):
            return self.settings.unknown_probe_share
        return self.settings.probe_share if self._evidence[surface].felt else 1.0
