"""One closed-loop run, a tick at a time: observe the vehicle, then apply a command.

`Simulation.run` drives a `Controller` through a `Drive`; the Gymnasium environment
(`envs.course_env`) drives one with an agent's commands. Each tick `observe` returns what a
controller sees (or None once the run has ended, `ending` says how) and `apply` checks the
controller's verdict, maps (v, omega) to the wheels (section III-A), records the tick and
steps the physics.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any, NamedTuple

import mujoco

from terrain_speed.control.controller import Observation
from terrain_speed.world.geometry import ResampledPath

if TYPE_CHECKING:
    from terrain_speed.sim.loop import Simulation


class Ending(NamedTuple):
    """Why a run ended: which verdict (a RunResult flag, or "deviation") and the reason."""

    kind: str
    reason: str


class Progress:
    """Where the vehicle is along the active path, and the best progress made (per run)."""

    __slots__ = (
        "active",
        "best_progress",
        "best_tick",
        "hint",
        "max_dev",
        "path",
        "paths",
        "replans",
        "s_m",
        "stall_min_m",
    )

    def __init__(self, paths: list[ResampledPath], active: int, stall_min_m: float):
        self.paths = paths
        self.stall_min_m = stall_min_m
        self.active = active
        self.path = paths[active]
        self.s_m: list[float] = self.path.s_m.tolist()
        self.hint = 0
        self.max_dev = 0.0
        self.best_progress, self.best_tick = 0.0, 0
        self.replans = 0

    def switch(self, active: int, tick: int) -> None:
        """Follows the controller onto path `active` (a replan): progress starts over."""
        self.active = active
        self.path = self.paths[active]
        self.s_m = self.path.s_m.tolist()
        self.replans += 1
        self.hint = -1
        self.best_progress, self.best_tick = -math.inf, tick

    def observe(self, x_m: float, y_m: float, tick: int) -> tuple[float, float]:
        """Returns (deviation, arc length) of the nearest path point to (x, y), recorded."""
        path = self.path
        # A cheap local walk every tick; the full window (hairpins) every 10th tick.
        if tick % 10 == 0:
            hint = path.nearest_index(x_m, y_m, self.hint)
        else:
            hint = path.walk(x_m, y_m, self.hint)
        self.hint = hint
        dev = path.distance_m(x_m, y_m, hint)
        if dev > self.max_dev:
            self.max_dev = dev
        along = self.s_m[hint]
        if along > self.best_progress + self.stall_min_m:
            self.best_progress, self.best_tick = along, tick
        return dev, along


@dataclasses.dataclass(frozen=True)
class Limits:
    """A run's verdict thresholds and wheel mapping, computed once before the loop."""

    abort_deviation_m: float
    timeout_s: float
    stall_ticks: int  # the stall window in control ticks
    goal_radius2_m2: float
    goal_band: int  # path points before the last that count as at the goal
    cos_flip: float
    inv_wheel_radius_1pm: float
    half_track_m: float  # half the effective wheel separation
    top_speed_mps: float
    yaw_rate_limit_radps: float

    def before_command(
        self,
        progress: Progress,
        x_m: float,
        y_m: float,
        qx: float,
        qy: float,
        t_s: float,
        dev_m: float,
        wall_sensor: float,
    ) -> Ending | None:
        """Returns how the run ends at this tick's state, checked in order, or None."""
        path = progress.path
        gx, gy = path.xs[-1] - x_m, path.ys[-1] - y_m
        if (
            gx * gx + gy * gy < self.goal_radius2_m2
            and progress.hint >= len(progress.s_m) - 1 - self.goal_band
        ):
            return Ending("reached_goal", "")
        if wall_sensor > 0.0:
            return Ending("wall_contact", "wall contact")
        if 1.0 - 2.0 * (qx * qx + qy * qy) < self.cos_flip:  # body up-axis vs vertical
            return Ending("flipped", "flipped")
        if dev_m > self.abort_deviation_m:
            limit = self.abort_deviation_m
            return Ending("deviation", f"deviation {dev_m:.2f} m beyond abort limit {limit:.2f} m")
        if t_s > self.timeout_s:
            return Ending("timed_out", "timeout")
        return None

    def after_command(
        self, halted: str | None, speed_mps: float, ticks_since_progress: int
    ) -> Ending | None:
        """Returns how the run ends once the controller has answered, or None."""
        if halted is not None:
            if abs(speed_mps) < 0.05:
                return Ending("halted", f"halted: {halted}")
        elif ticks_since_progress > self.stall_ticks:
            return Ending("stalled", "stalled (no progress)")
        return None


class Drive:
    """The state of one run between ticks (see the module's docstring)."""

    def __init__(self, sim: Simulation, active_path: int, stop_at_failure: bool = False):
        self.sim = sim
        self.progress = Progress(sim.paths, active_path, sim.loop.stall_min_progress_m)
        self.limits = sim.limits(stop_at_failure)
        self.rows: list[tuple[float, ...]] = []
        self.tick = 0
        self.ending: Ending | None = None
        self._last = (0.0, 0.0)  # the command applied over the last tick
        self._seen: tuple[Any, ...] = ()  # this tick's state, between observe and apply

    def observe(self, active_path: int) -> Observation | None:
        """Returns this tick's observation (following the controller onto `active_path`),
        or None when the run has ended before the command (goal, wall, flip, abort, time)."""
        sim, progress = self.sim, self.progress
        t = sim.data.time
        x, y, z, qw, qx, qy, qz = sim._qpos_root.tolist()
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        if active_path != progress.active:
            progress.switch(active_path, self.tick)
        dev, along = progress.observe(x, y, self.tick)
        wall = sim.data.sensordata[sim._wall_adr]
        self.ending = self.limits.before_command(progress, x, y, qx, qy, t, dev, wall)
        if self.ending is not None:
            return None
        vx, vy, vz = sim._qvel_root[:3].tolist()
        speed = (
            vx * (1.0 - 2.0 * (qy * qy + qz * qz))
            + vy * 2.0 * (qx * qy + qw * qz)
            + vz * 2.0 * (qx * qz - qw * qy)
        )
        wheels, gyro, accel = sim.sensors.read()
        v, w = self._last
        self._seen = (t, x, y, z, yaw, speed, dev, along, qw, qx, qy, qz, wheels, gyro, accel)
        return Observation(t, x, y, z, yaw, speed, progress.hint, dev, wheels, gyro, accel, v, w)

    def apply(self, v_cmd: float, w_cmd: float, halted: str | None) -> bool:
        """Applies the controller's command for one tick and steps the physics; returns
        False (and sets `ending`) if the run ends here instead (a halt at rest, a stall)."""
        lim, progress = self.limits, self.progress
        t, x, y, z, yaw, speed, dev, along, qw, qx, qy, qz, wheels, gyro, accel = self._seen
        self.ending = lim.after_command(halted, speed, self.tick - progress.best_tick)
        if self.ending is not None:
            return False
        v_lim, w_lim = lim.top_speed_mps, lim.yaw_rate_limit_radps
        v = v_lim if v_cmd > v_lim else (-v_lim if v_cmd < -v_lim else v_cmd)
        w = w_lim if w_cmd > w_lim else (-w_lim if w_cmd < -w_lim else w_cmd)
        inv_r, half = lim.inv_wheel_radius_1pm, lim.half_track_m
        wl, wr = (v - half * w) * inv_r, (v + half * w) * inv_r
        self.sim.data.ctrl[:] = (wl, wr, wl, wr)  # WHEEL_NAMES order: FL, FR, RL, RR
        if self.sim.loop.record_traces:
            self.rows.append((t, x, y, z, yaw, speed, v_cmd, w_cmd, dev, along, progress.active,
                              qw, qx, qy, qz, *wheels, *gyro, *accel))  # fmt: skip
        self._last = (v, w)
        mujoco.mj_step(self.sim.model, self.sim.data, self.sim.nstep)
        self.tick += 1
        return True
