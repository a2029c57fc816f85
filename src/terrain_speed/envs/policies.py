"""Who steers the environment, and the project's controllers as its policies.

The environment's agent chooses the linear speed; a `Pilot` steers and names the path
followed. `PursuitPilot` is the baselines' pure pursuit (section V-A) along the shortest
path: for a given speed it commands what `ConstantSpeed` and `CurvatureRegulated` command.
The adaptive planner's yaw rate is pure pursuit's with guards on it (the unpin cap, the
runaway stop, the first tick on a new path), and it switches paths and halts: a
`ControllerPolicy` runs any `Controller` as both the policy and the pilot, so its episode is
the controller's `terrain-speed run`, tick for tick.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from terrain_speed.control.baselines import ConstantSpeed, CurvatureRegulated
from terrain_speed.control.controller import Controller, Observation
from terrain_speed.planning.planner import AdaptivePlanner
from terrain_speed.vehicle.pursuit import PursuitParams
from terrain_speed.world.course_map import CourseMap
from terrain_speed.world.geometry import ResampledPath


class Pilot(Protocol):
    """Steers the vehicle at the agent's speed and names the path followed."""

    @property
    def active_path(self) -> int:
        """Returns the index into the course's paths of the path followed."""
        ...

    @property
    def halted(self) -> str | None:
        """Returns why the pilot has stopped for good, or None."""
        ...

    @property
    def name(self) -> str:
        """Returns the planner's name in the run summary ("agent" for a learner)."""
        ...

    @property
    def speed_mps(self) -> float | None:
        """Returns the constant planner's speed for the run summary, else None."""
        ...

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Starts an episode on what the robot is told about the course."""
        ...

    def yaw_rate_radps(self, obs: Observation, speed_mps: float) -> float:
        """Returns the yaw rate to command with `speed_mps` at this tick."""
        ...


class PursuitPilot:
    """Pure pursuit along the shortest path (or the path named `path_name`), as the
    baselines steer: the default pilot of an agent that chooses only the speed."""

    name: str = "agent"
    speed_mps: float | None = None
    halted: str | None = None

    def __init__(self, pursuit: PursuitParams | None = None, path_name: str | None = None):
        self._follower = ConstantSpeed(0.0, pursuit, path_name)

    @property
    def active_path(self) -> int:
        """Returns the path followed (fixed for the episode)."""
        return self._follower.active_path

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Picks the path, as `ConstantSpeed` does."""
        self._follower.reset(course, paths)

    def yaw_rate_radps(self, obs: Observation, speed_mps: float) -> float:
        """Returns pure pursuit's yaw rate (eq. 1-2); it does not depend on the speed."""
        return self._follower(obs)[1]


def planner_name(controller: Any) -> tuple[str, float | None]:
    """Returns what `terrain-speed run` calls `controller`: (--planner, --speed)."""
    if isinstance(controller, AdaptivePlanner):
        return "adaptive", None
    if isinstance(controller, ConstantSpeed):
        return "constant", controller.speed_mps
    if isinstance(controller, CurvatureRegulated):
        return "curvature", None
    return type(controller).__name__, None


class ControllerPolicy:
    """A `Controller` as the environment's policy and pilot: `policy(observation, info)`
    returns the controller's speed for the tick (read from `info["observation"]`, the
    loop's own `Observation`), and as the env's `pilot` it steers with the controller's
    yaw rate for that same tick, follows its path and halts with it."""

    def __init__(self, controller: Controller, name: str | None = None):
        self.controller = controller
        derived, self._speed_mps = planner_name(controller)
        self._name = name or derived
        self._seen: Observation | None = None
        self._command = (0.0, 0.0)
        self._reset = False  # the env resets its pilot: False until this one is

    @property
    def active_path(self) -> int:
        """Returns the controller's path."""
        return self.controller.active_path

    @property
    def halted(self) -> str | None:
        """Returns why the controller halted, or None."""
        return self.controller.halted

    @property
    def name(self) -> str:
        """Returns the controller's `--planner` name."""
        return self._name

    @property
    def speed_mps(self) -> float | None:
        """Returns the constant speed of a `ConstantSpeed`, else None."""
        return self._speed_mps

    def reset(self, course: CourseMap, paths: list[ResampledPath]) -> None:
        """Resets the controller on the robot's map."""
        self._seen, self._reset = None, True
        self.controller.reset(course, paths)

    def command(self, obs: Observation) -> tuple[float, float]:
        """Returns the controller's (speed, yaw rate) for `obs`, asked once per tick."""
        if obs is not self._seen:
            self._seen, self._command = obs, self.controller(obs)
        return self._command

    def yaw_rate_radps(self, obs: Observation, speed_mps: float) -> float:
        """Returns the controller's yaw rate for this tick (whatever speed was chosen)."""
        return self.command(obs)[1]

    def __call__(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """Returns the action: the controller's speed (m/s) for this tick, shape (1,)."""
        obs = info.get("observation")
        if not isinstance(obs, Observation):
            raise ValueError("info['observation'] is not the loop's Observation")
        if not self._reset:
            raise ValueError("a ControllerPolicy must be the env's pilot: make(..., pilot=policy)")
        return np.array([self.command(obs)[0]], dtype=np.float64)
