"""What a controller sees and what it must answer: the loop's side of the control layer.

`sim` runs anything that satisfies `Controller`; the planner and the baselines implement it.
"""

from __future__ import annotations

import dataclasses
from typing import Protocol

from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath

CONTROL_RATE_HZ = 50.0  # the loop calls a controller this often (a Jackal's cmd_vel rate)
CONTROL_DT_S = 1.0 / CONTROL_RATE_HZ


@dataclasses.dataclass(slots=True)
class Observation:
    """What a controller sees at one tick (all world frame, SI units)."""

    time_s: float
    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    speed_mps: float  # forward speed along the body x axis
    path_index: int  # nearest resampled point on the active path
    deviation_m: float  # distance to the active path
    # Beyond the pose (`sim.sensors` gives each its noise): the wheel encoders, the IMU in
    # the body frame (x forward, y left, z up), and the command applied over the last tick.
    wheel_speeds_radps: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # FL FR RL RR
    gyro_radps: tuple[float, float, float] = (0.0, 0.0, 0.0)  # angular velocity
    accel_mps2: tuple[float, float, float] = (0.0, 0.0, 0.0)  # specific force (rest: +g on z)
    cmd_speed_mps: float = 0.0  # after the vehicle's limits
    cmd_yaw_rate_radps: float = 0.0


class Controller(Protocol):
    """Turns an observation into a (speed, yaw rate) command at each control tick."""

    active_path: int  # index into course.paths of the path being followed
    halted: str | None  # set when the controller has decided to stop for good, with why

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Starts a run on `course` (what the robot is told, never the ground's friction)
        along its resampled `paths`."""
        ...

    def __call__(self, obs: Observation) -> tuple[float, float]: ...
