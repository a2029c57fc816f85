"""Faults injected in simulation: wrong friction readings, bad odometry, a weak motor.

A fault spec is 'KIND=LEVEL' (the `--fault` flag):

| kind         | LEVEL                        | effect                                          |
|--------------|------------------------------|-------------------------------------------------|
| mu-bias      | factor, 0.01-100             | every sensed mu is multiplied by LEVEL          |
| mu-noise     | std of log(mu), 0-3          | each reading is mu * exp(N(0, LEVEL^2))         |
| odom-noise   | std of position, m, 0-5      | x, y get N(0, LEVEL^2), yaw N(0, (0.5 LEVEL)^2) |
| odom-dropout | share of stale ticks, 0-0.95 | the pose freezes for stretches of 0.5 s         |
| motor-loss   | share of torque lost, 0-1    | front-left wheel's torque limit x (1 - LEVEL)   |

How each reaches the controller (the simulation is untouched):

- Friction faults perturb the robot's map, never the ground: the controller reads mu from the
  `CourseMap` it gets in `reset`. For mu-bias it gets the map with every known friction
  (floor and zones) multiplied by LEVEL and clipped to the format's [MU_MIN, MU_MAX]; for
  mu-noise a `SensedMap` proxy whose `friction_at` adds fresh noise to every reading (clipped
  likewise; unknown stays unknown). The physics keeps the ground's mu.
- Odometry faults: `__call__` hands the inner controller a `FaultyObservation` whose pose is
  perturbed or stale, with `path_index` and `deviation_m` recomputed from that pose (what
  the robot would believe) and `pose_age_s`, the age of the pose, so a planner can slow down
  on stale odometry. Speed (wheel encoders) stays live.
- motor-loss edits `sim.model.actuator_forcerange` in place when the faults are applied.

Yaw noise is tied to position noise (0.5 rad per metre of std) so one LEVEL sets both.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from terrain_speed.control.controller import Controller, Observation
from terrain_speed.sim.loop import Simulation
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.course_schema import MU_MAX, MU_MIN
from terrain_speed.world.geometry import ResampledPath

# kind -> (lowest LEVEL, highest LEVEL, what LEVEL is)
FAULT_KINDS: dict[str, tuple[float, float, str]] = {
    "mu-bias": (0.01, 100.0, "a factor on sensed mu"),
    "mu-noise": (0.0, 3.0, "the std of log(mu)"),
    "odom-noise": (0.0, 5.0, "a position std in metres"),
    "odom-dropout": (0.0, 0.95, "the share of ticks with a stale pose"),
    "motor-loss": (0.0, 1.0, "the share of one wheel's torque lost"),
}
YAW_NOISE_PER_M = 0.5  # rad of yaw std per metre of position std (odom-noise)
DROPOUT_STRETCH_S = 0.5  # length of each stale-pose stretch (odom-dropout)
MOTOR_LOSS_WHEEL = "front_left"


@dataclasses.dataclass(frozen=True)
class Fault:
    """One injected fault: its kind (a key of FAULT_KINDS) and level."""

    kind: str
    level: float

    @property
    def spec(self) -> str:
        """Returns the fault as its 'KIND=LEVEL' spec."""
        return f"{self.kind}={self.level:g}"


def parse_faults(specs: list[str]) -> list[Fault]:
    """Returns the faults in 'KIND=LEVEL' specs; raises ValueError naming a bad spec and why."""
    faults: list[Fault] = []
    for spec in specs:
        kind, sep, level_text = spec.partition("=")
        kind = kind.strip()
        if not sep:
            raise ValueError(f"fault {spec!r}: expected KIND=LEVEL (e.g. mu-bias=1.5)")
        if kind not in FAULT_KINDS:
            raise ValueError(
                f"fault {spec!r}: unknown kind {kind!r} (one of {', '.join(FAULT_KINDS)})"
            )
        try:
            level = float(level_text)
        except ValueError:
            raise ValueError(f"fault {spec!r}: LEVEL {level_text!r} is not a number") from None
        lo, hi, meaning = FAULT_KINDS[kind]
        if not (math.isfinite(level) and lo <= level <= hi):
            raise ValueError(
                f"fault {spec!r}: LEVEL {level_text.strip()} is outside [{lo:g}, {hi:g}] "
                f"({meaning})"
            )
        if any(f.kind == kind for f in faults):
            raise ValueError(f"fault {spec!r}: {kind} is given more than once")
        faults.append(Fault(kind, level))
    return faults


@dataclasses.dataclass
class FaultyObservation(Observation):
    """An Observation as the faulty sensors report it, with the age of its pose."""

    pose_age_s: float = 0.0  # time since the pose was last updated (0: fresh)


def _clip_mu(mu: np.ndarray) -> np.ndarray:
    return np.clip(mu, MU_MIN, MU_MAX)


def biased_map(course: CourseMap, factor: float) -> CourseMap:
    """Returns the map with every known friction multiplied by `factor` (clipped to the
    format's range)."""
    return course.with_friction(course.friction.scaled(factor, MU_MIN, MU_MAX))


class SensedMap:
    """A map whose `friction_at` readings carry log-normal noise; all else is the map."""

    def __init__(self, course: CourseMap, log_std: float, rng: np.random.Generator):
        self._course = course
        self._log_std = log_std
        self._rng = rng

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns noisy mu readings at the given points (fresh noise on every call)."""
        mu = self._course.friction_at(x_m, y_m)
        noise = self._rng.normal(0.0, self._log_std, size=np.shape(mu))
        return _clip_mu(mu * np.exp(noise))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._course, name)


class FaultyController:
    """Wraps a Controller: perturbs what it senses, delegates what it decides."""

    def __init__(self, inner: Controller, faults: list[Fault], seed: int = 0):
        self.inner = inner
        self.faults = {f.kind: f.level for f in faults}
        self.seed = seed
        self._paths: list[ResampledPath] = []
        self._reset_state()

    # --- the Controller protocol, delegated -------------------------------------------------
    @property
    def active_path(self) -> int:
        return self.inner.active_path

    @active_path.setter
    def active_path(self, value: int) -> None:
        self.inner.active_path = value

    @property
    def halted(self) -> str | None:
        return self.inner.halted

    @halted.setter
    def halted(self, value: str | None) -> None:
        self.inner.halted = value

    def __getattr__(self, name: str) -> Any:
        """Returns what the inner controller offers beyond the protocol (its decision trace),
        so a faulty run records the same as a clean one."""
        if name == "inner":  # not set yet (copying, unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.inner, name)

    def _reset_state(self) -> None:
        # One stream per concern, so adding a fault does not reshuffle another's noise.
        ss = np.random.SeedSequence(self.seed)
        odom, dropout, mu = (np.random.default_rng(s) for s in ss.spawn(3))
        self._odom_rng, self._dropout_rng, self._mu_rng = odom, dropout, mu
        self._held: tuple[float, float, float, float, float] | None = None  # t, x, y, z, yaw
        self._stale_until_s = -math.inf
        self._next_dropout_s: float | None = None
        self._hint = -1
        self._hint_path = -1

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Resets the fault state and hands the inner controller the course as sensed."""
        self._reset_state()
        self._paths = paths
        sensed: Any = course
        if "mu-bias" in self.faults:
            sensed = biased_map(course, self.faults["mu-bias"])
        if "mu-noise" in self.faults:
            sensed = SensedMap(sensed, self.faults["mu-noise"], self._mu_rng)
        self.inner.reset(sensed, paths)

    def __call__(self, obs: Observation) -> tuple[float, float]:
        """Returns the inner controller's command for the observation as the faults report it."""
        return self.inner(self.perturb(obs))

    # --- the sensors ------------------------------------------------------------------------
    def _dropout_starts(self, t: float) -> bool:
        share = self.faults.get("odom-dropout", 0.0)
        if share <= 0.0:
            return False
        if self._next_dropout_s is None:
            self._next_dropout_s = t + self._fresh_gap_s(share)
        if t >= self._next_dropout_s:
            self._stale_until_s = t + DROPOUT_STRETCH_S
            self._next_dropout_s = self._stale_until_s + self._fresh_gap_s(share)
            return True
        return False

    def _fresh_gap_s(self, share: float) -> float:
        # Exponential gaps with this mean make the long-run stale share `share`.
        mean = DROPOUT_STRETCH_S * (1.0 - share) / share
        return float(self._dropout_rng.exponential(mean))

    def perturb(self, obs: Observation) -> FaultyObservation:
        """Returns `obs` as the faulty odometry reports it."""
        t = obs.time_s
        stale = t < self._stale_until_s or self._dropout_starts(t)
        if not stale or self._held is None:
            x, y, yaw = obs.x_m, obs.y_m, obs.yaw_rad
            sigma = self.faults.get("odom-noise", 0.0)
            if sigma > 0.0:
                dx, dy, dyaw = self._odom_rng.normal(0.0, 1.0, size=3)
                x += sigma * dx
                y += sigma * dy
                yaw = (yaw + YAW_NOISE_PER_M * sigma * dyaw + math.pi) % (2 * math.pi) - math.pi
            self._held = (t, x, y, obs.z_m, yaw)
        t_pose, x, y, z, yaw = self._held
        odometry_faulty = "odom-noise" in self.faults or "odom-dropout" in self.faults
        index, dev = obs.path_index, obs.deviation_m
        if self._paths and odometry_faulty:
            active = self.inner.active_path
            path = self._paths[active]
            if active != self._hint_path:
                self._hint, self._hint_path = -1, active
            self._hint = index = path.nearest_index(x, y, self._hint)
            dev = path.distance_m(x, y, self._hint)
        return FaultyObservation(
            t, x, y, z, yaw, obs.speed_mps, index, dev, obs.wheel_speeds_radps, obs.gyro_radps,
            obs.accel_mps2, obs.cmd_speed_mps, obs.cmd_yaw_rate_radps, t - t_pose,
        )  # fmt: skip


def apply_motor_loss(sim: Simulation, level: float, wheel: str = MOTOR_LOSS_WHEEL) -> None:
    """Scales one wheel's torque limit by 1 - level (in place, on `sim.model`)."""
    actuator = sim.model.actuator(f"{wheel}_motor").id
    sim.model.actuator_forcerange[actuator] *= 1.0 - level


def apply_faults(
    sim: Simulation, controller: Controller, faults: list[Fault], seed: int = 0
) -> Controller:
    """Applies `faults` to `sim` and returns `controller` wrapped to sense through them.

    Physical faults (motor-loss) change `sim.model` in place, once per call; build a fresh
    Simulation for each faulty run.
    """
    for f in faults:
        if f.kind == "motor-loss":
            apply_motor_loss(sim, f.level)
    return FaultyController(controller, faults, seed)
