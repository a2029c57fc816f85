"""Closed-loop simulation: MuJoCo physics stepped in C between 50 Hz control ticks.

`Simulation` owns the model and data, reads the vehicle's state by name, runs a `Controller`
along a course, and reports every outcome metric by name in a `RunResult`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import mujoco
import numpy as np

from terrain_speed.control.controller import CONTROL_RATE_HZ, Controller
from terrain_speed.sim.drive import Drive, Limits
from terrain_speed.sim.scene import PhysicsParams, build_model
from terrain_speed.sim.sensors import SensorParams, Sensors
from terrain_speed.vehicle.jackal import WHEEL_NAMES, VehicleParams
from terrain_speed.world.course import Course
from terrain_speed.world.course_schema import CourseError
from terrain_speed.world.geometry import ResampledPath


@dataclasses.dataclass(frozen=True)
class LoopParams:
    """Settings of the control loop and of the run's verdicts."""

    control_rate_hz: float = CONTROL_RATE_HZ
    path_spacing_m: float = 0.1  # resampling of every path (pursuit and deviation)
    goal_radius_m: float = 0.3  # reached goal: this close to the last waypoint
    flip_tilt_rad: float = 1.2  # flipped: body up-axis more than this from vertical
    stall_window_s: float = 10.0  # stalled: best progress grew less than ...
    stall_min_progress_m: float = 0.05  # ... this over the window
    abort_deviation_extra_m: float = 1.0  # abort once deviation exceeds delta + this
    timeout_s: float | None = None  # None: derived from path length (see `timeout_for`)
    record_traces: bool = True

    def timeout_for(self, path_length_m: float) -> float:
        """Returns the run's time limit: explicit, or long enough at 0.1 m/s plus slack."""
        if self.timeout_s is not None:
            return self.timeout_s
        return path_length_m / 0.1 + 30.0


@dataclasses.dataclass
class RunResult:
    """Outcome of one closed-loop run; every metric by name."""

    reached_goal: bool
    max_deviation_m: float
    deviation_violation: bool  # max deviation > delta
    flipped: bool
    stalled: bool
    wall_contact: bool
    timed_out: bool
    halted: bool  # the controller stopped on purpose (e.g. no traversable path)
    time_s: float  # time to goal when reached, else time when the run ended
    sim_steps: int
    timestep_s: float
    wall_time_s: float
    deviation_m: float  # the delta the run was judged against
    path_taken: str
    replans: int
    abort_reason: str  # "" when the goal was reached
    traces: dict[str, np.ndarray] = dataclasses.field(repr=False, default_factory=dict)
    info: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Returns the verdict: goal reached within delta, no flip, stall or wall contact."""
        return (
            self.reached_goal
            and not self.deviation_violation
            and not self.flipped
            and not self.stalled
            and not self.wall_contact
        )

    @property
    def mean_speed_mps(self) -> float:
        """Returns path progress over time (0 when nothing was recorded)."""
        if "progress_m" not in self.traces or self.time_s <= 0:
            return 0.0
        return float(self.traces["progress_m"][-1] / self.time_s)

    def metrics(self) -> dict[str, Any]:
        """Returns the JSON-ready outcome metrics (the trial JSON contract)."""
        return {
            "success": self.success,
            "reached_goal": self.reached_goal,
            "max_deviation_m": round(self.max_deviation_m, 4),
            "deviation_violation": self.deviation_violation,
            "flipped": self.flipped,
            "stalled": self.stalled,
            "wall_contact": self.wall_contact,
            "timed_out": self.timed_out,
            "halted": self.halted,
            "time_s": round(self.time_s, 3),
            "sim_steps": self.sim_steps,
            "timestep_s": self.timestep_s,
            "wall_time_s": round(self.wall_time_s, 4),
            "deviation_m": self.deviation_m,
            "abort_reason": self.abort_reason,
        }


TRACE_KEYS = (
    "time_s",
    "x_m",
    "y_m",
    "z_m",
    "yaw_rad",
    "speed_mps",
    "cmd_speed_mps",
    "cmd_yaw_rate_radps",
    "deviation_m",
    "progress_m",
    "path",
    # The chassis orientation (quaternion, world frame) and what the sensors read (noisy):
    # everything a log of the run needs (`reporting`), recorded as the run goes.
    "qw",
    "qx",
    "qy",
    "qz",
    "wheel_fl_radps",
    "wheel_fr_radps",
    "wheel_rl_radps",
    "wheel_rr_radps",
    "gyro_x_radps",
    "gyro_y_radps",
    "gyro_z_radps",
    "accel_x_mps2",
    "accel_y_mps2",
    "accel_z_mps2",
)


class Simulation:
    """A course with the vehicle in MuJoCo, and the closed control loop around it."""

    def __init__(
        self,
        course: Course,
        vehicle: VehicleParams | None = None,
        physics: PhysicsParams | None = None,
        loop: LoopParams | None = None,
        sensors: SensorParams | None = None,
    ):
        self.course = course
        self.vehicle = vehicle or VehicleParams()
        if course.spec.walls and course.deviation_m <= self.vehicle.half_width_m:
            raise CourseError(
                [
                    f"{course.name}: deviation_m: {course.deviation_m} m puts the walls closer to "
                    f"the path than the vehicle's half-width ({self.vehicle.half_width_m:.3f} m)"
                ]
            )
        self.physics = physics or PhysicsParams()
        self.loop = loop or LoopParams()
        self.model = build_model(course, self.vehicle, self.physics)
        self.data = mujoco.MjData(self.model)
        self.paths = [
            ResampledPath.from_waypoints(p.waypoints_m, self.loop.path_spacing_m)
            for p in course.paths
        ]
        m = self.model
        self.nstep = max(1, round(1.0 / (self.loop.control_rate_hz * m.opt.timestep)))
        # Named read-outs, looked up once.
        root = m.joint("root")
        self._qpos_root = self.data.qpos[root.qposadr[0] : root.qposadr[0] + 7]
        self._qvel_root = self.data.qvel[root.dofadr[0] : root.dofadr[0] + 6]
        self._wheel_dofs = [m.joint(f"{w}_axle").dofadr[0] for w in WHEEL_NAMES]
        self._wall_adr = int(m.sensor("wall_contact").adr[0])
        self.sensors = Sensors(m, self.data, self._wheel_dofs, sensors or SensorParams())

    # --- named read-outs -------------------------------------------------------------------
    def pose(self) -> tuple[float, float, float, float]:
        """Returns (x, y, z, yaw) of the chassis frame (axle height above the ground)."""
        x, y, z, qw, qx, qy, qz = self._qpos_root.tolist()
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return x, y, z, yaw

    def speed_mps(self) -> float:
        """Returns the forward speed along the body x axis."""
        _, _, _, qw, qx, qy, qz = self._qpos_root.tolist()
        vx, vy, vz = self._qvel_root[:3].tolist()
        bx = 1.0 - 2.0 * (qy * qy + qz * qz)
        by = 2.0 * (qx * qy + qw * qz)
        bz = 2.0 * (qx * qz - qw * qy)
        return vx * bx + vy * by + vz * bz

    def tilt_rad(self) -> float:
        """Returns the angle between the body up-axis and the world vertical."""
        _, _, _, _, qx, qy, _ = self._qpos_root.tolist()
        up_z = 1.0 - 2.0 * (qx * qx + qy * qy)
        return math.acos(max(-1.0, min(1.0, up_z)))

    def roll_pitch_rad(self) -> tuple[float, float]:
        """Returns (roll, pitch) of the chassis, nose-up pitch positive."""
        _, _, _, qw, qx, qy, qz = self._qpos_root.tolist()
        roll = math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
        pitch = math.asin(max(-1.0, min(1.0, 2.0 * (qw * qy - qz * qx))))
        return roll, -pitch

    def wheel_speeds_radps(self) -> list[float]:
        """Returns the wheel angular speeds in WHEEL_NAMES order."""
        return [float(self.data.qvel[i]) for i in self._wheel_dofs]

    def wall_contact(self) -> bool:
        """Returns True while any part of the vehicle touches a wall."""
        return bool(self.data.sensordata[self._wall_adr] > 0.0)

    # --- running ---------------------------------------------------------------------------
    def reset(self, initial_speed_mps: float = 0.0) -> None:
        """Puts the vehicle at the start, rolling forward at `initial_speed_mps`."""
        mujoco.mj_resetData(self.model, self.data)
        self.sensors.reset()
        if initial_speed_mps:
            _, _, _, yaw = self.pose()
            self._qvel_root[0] = initial_speed_mps * math.cos(yaw)
            self._qvel_root[1] = initial_speed_mps * math.sin(yaw)
            for dof in self._wheel_dofs:
                self.data.qvel[dof] = initial_speed_mps / self.vehicle.wheel_radius_m
        mujoco.mj_forward(self.model, self.data)

    def run(
        self, controller: Controller, initial_speed_mps: float = 0.0, stop_at_failure: bool = False
    ) -> RunResult:
        """Runs `controller` from the start until goal, abort or timeout; with
        `stop_at_failure`, also as soon as the deviation exceeds delta (the run has failed:
        a search that only needs the verdict stops there)."""
        drive = self.start(controller, initial_speed_mps, stop_at_failure)
        t0 = time.perf_counter()
        while (obs := drive.observe(controller.active_path)) is not None:
            v, w = controller(obs)
            if not drive.apply(v, w, controller.halted):
                break
        return self.result(drive, controller, time.perf_counter() - t0)

    def start(
        self, controller: Controller, initial_speed_mps: float = 0.0, stop_at_failure: bool = False
    ) -> Drive:
        """Resets the vehicle and `controller` (on what the robot is told) and returns the
        run to step (`Drive`)."""
        self.reset(initial_speed_mps)
        controller.reset(self.course.robot_map(), self.paths)
        return Drive(self, controller.active_path, stop_at_failure)

    def result(self, drive: Drive, controller: Any, wall_time: float) -> RunResult:
        """Returns the outcome of an ended `drive` (the controller's decisions, if it keeps
        a trace)."""
        ending, ticks, rows, progress = drive.ending, drive.tick, drive.rows, drive.progress
        assert ending is not None, "the run has not ended"
        traces = {}
        if self.loop.record_traces:
            cols = np.asarray(rows, dtype=float).reshape(-1, len(TRACE_KEYS))
            traces = {k: cols[:, i] for i, k in enumerate(TRACE_KEYS)}
        info: dict[str, Any] = {}
        if hasattr(controller, "decision_trace"):  # an explainable controller's decisions
            info["decisions"] = controller.decision_trace()
        delta = self.course.deviation_m
        return RunResult(
            reached_goal=ending.kind == "reached_goal",
            max_deviation_m=progress.max_dev,
            deviation_violation=progress.max_dev > delta,
            flipped=ending.kind == "flipped",
            stalled=ending.kind == "stalled",
            wall_contact=ending.kind == "wall_contact",
            timed_out=ending.kind == "timed_out",
            halted=ending.kind == "halted",
            time_s=float(self.data.time),
            sim_steps=ticks * self.nstep,
            timestep_s=float(self.model.opt.timestep),
            wall_time_s=wall_time,
            deviation_m=delta,
            path_taken=self.course.paths[progress.active].name,
            replans=progress.replans,
            abort_reason=ending.reason,
            traces=traces,
            info=info,
        )

    def limits(self, stop_at_failure: bool = False) -> Limits:
        """Returns this run's verdict thresholds and wheel mapping."""
        loop, vehicle = self.loop, self.vehicle
        dt_ctrl = self.nstep * self.model.opt.timestep
        extra = 0.0 if stop_at_failure else loop.abort_deviation_extra_m
        return Limits(
            abort_deviation_m=self.course.deviation_m + extra,
            timeout_s=loop.timeout_for(max(p.length_m for p in self.paths)),
            stall_ticks=max(1, round(loop.stall_window_s / dt_ctrl)),
            goal_radius2_m2=loop.goal_radius_m**2,
            goal_band=round(2 * loop.goal_radius_m / loop.path_spacing_m),
            cos_flip=math.cos(loop.flip_tilt_rad),
            inv_wheel_radius_1pm=1.0 / vehicle.wheel_radius_m,
            half_track_m=0.5 * vehicle.effective_track_m,
            top_speed_mps=vehicle.top_speed_mps,
            yaw_rate_limit_radps=vehicle.yaw_rate_limit_radps,
        )
