"""A Gymnasium environment: an agent chooses the Jackal's speed along a course, 50 Hz.

The episode is `terrain-speed run`'s closed loop (`sim.drive.Drive`), one env step per
control tick; the agent's action replaces a controller's speed and a `policies.Pilot`
steers. `CourseEnv`'s docstring is the specification; docs/gym.md has an example.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from terrain_speed.artifacts import ProblemError
from terrain_speed.control.controller import CONTROL_RATE_HZ, Observation
from terrain_speed.envs.observation import (
    ObservationLayout,
    PathSense,
    VehicleState,
    observation_vector,
    sense_course,
)
from terrain_speed.envs.policies import Pilot, PursuitPilot
from terrain_speed.envs.random_courses import course_source
from terrain_speed.sim.drive import Drive
from terrain_speed.sim.loop import LoopParams, RunResult, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.sim.sensors import SensorParams
from terrain_speed.studies.run_summary import run_summary
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course
from terrain_speed.world.course_map import CourseMap

REWARD_TERMS = ("progress", "goal", "flip", "wall", "deviation", "stall")


class CourseEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """The Jackal on a course: the agent sets the linear speed, pure pursuit steers.

    ## Description

    Each step is one 50 Hz control tick of the closed loop `terrain-speed run` drives: the
    vehicle is observed, the agent's speed and the pilot's yaw rate go to the wheel servos
    (section III-A) and MuJoCo steps 20 ms. The default pilot is the baselines' pure pursuit
    (section V-A) along the shortest path; `policies.ControllerPolicy` makes a controller
    (the adaptive planner, a baseline) both the policy and the pilot, so that its episode is
    its `terrain-speed run`, tick for tick.

    ## Action space

    `Box(0, top speed, (1,), float64)`: the commanded linear speed in m/s (2.0 for the
    Jackal). Actions outside are clipped to it; a non-finite action is refused.

    ## Observation space

    `Box(38,)` float64 with the default layout (`preview_points` N = 10 every
    `preview_spacing_m` = 0.5 m, `ramps_ahead` K = 2): what the planner senses, with every
    friction from the robot's map (`Course.robot_map`), never the ground's. Map mu is the
    lowest of the centre line and both tracks; -1 where the map says unknown. Past the goal
    the preview repeats the last point; absent ramps are all zeros.

    | index | observation | min | max | unit |
    |---|---|---|---|---|
    | 0 | forward speed along the body x axis | -inf | inf | m/s |
    | 1 | speed commanded over the last tick (after limits) | -inf | inf | m/s |
    | 2 | deviation: distance to the followed path | 0 | inf | m |
    | 3 | heading error: yaw minus the path's heading | -pi | pi | rad |
    | 4 | delta: the allowed deviation | 0 | inf | m |
    | 5 | walls (1) or open corridor (0) | 0 | 1 | - |
    | 6 | path length left to the goal | 0 | inf | m |
    | 7 | map mu under the tyres here | -1 | 1.5 | - |
    | 8-17 | path heading 0.5, 1.0, ... 5.0 m ahead minus the yaw | -pi | pi | rad |
    | 18-27 | map mu under the tyres 0.5, 1.0, ... 5.0 m ahead | -1 | 1.5 | - |
    | 28, 33 | ramp 1, 2 ahead: present (1) or padding (0) | 0 | 1 | - |
    | 29, 34 | ramp 1, 2: path length to its start (0 once on it) | 0 | inf | m |
    | 30, 35 | ramp 1, 2: length along the slope | 0 | 50 | m |
    | 31, 36 | ramp 1, 2: slope angle, + climbs | -1 | 1 | rad |
    | 32, 37 | ramp 1, 2: lowest map mu on it | -1 | 1.5 | - |

    In general the size is 8 + 2 N + 5 K; `layout.names()` names every entry. The loop's
    own `control.Observation` (pose, speed, IMU, encoders) is `info["observation"]`.

    ## Rewards

    Per step: `progress` (metres gained along the followed path; 0 on the tick a replan
    switches paths) plus, once, `goal` (+`goal_reward`, default 10) on reaching the goal,
    `flip` (-`flip_penalty`, 100), `wall` (-`wall_penalty`, 100) on wall contact, `stall`
    (-`stall_penalty`, 20) on a stall, and `deviation` (-`deviation_penalty`, 50) on the tick
    the deviation first exceeds delta. `info["reward_<term>"]` reports each; they sum to the
    reward.

    ## Starting state

    At rest at the course's start, on the pilot's path (the shortest by default).

    ## Episode end

    Terminated when the run ends as `terrain-speed run`'s would: goal reached, flipped, wall
    contact, stalled (10 s without progress), deviation past delta + 1 m, or the pilot
    halted. Truncated at the run's time limit (path length / 0.1 m/s + 30 s). A deviation
    past delta fails the run but does not end it.

    ## Info

    Every step: `time_s`, `progress_m` (along the path), `deviation_m`, `max_deviation_m`,
    `path`, `tick`, the reward terms, `observation` (the loop's `Observation`; None once the
    run has ended). At the end also `ending` (which verdict), `success`, `abort_reason` and
    `summary`: the `terrain-speed run --json` object (`studies.run_summary`); the full
    `RunResult` with its traces is `env.unwrapped.result`.

    ## Arguments

    - `course`: a course file or `Course`; None draws a random course of `profile` per
      episode (`random_courses`). `reset(seed=s)` seeds that draw; the sensors' noise keeps
      its own seed (`sensors.seed`, as `terrain-speed run`), so a fixed course's episode is
      the same for every seed.
    - `pilot`: who steers (`policies.Pilot`); default `PursuitPilot()`.
    - `preview_points`, `preview_spacing_m`, `ramps_ahead`: the observation's layout.
    - `goal_reward`, `flip_penalty`, `wall_penalty`, `deviation_penalty`, `stall_penalty`.
    - `vehicle`, `physics`, `loop`, `sensors`: the simulation's settings (`sim.loop`).

    ## Version history

    - v0: first version.
    """

    metadata = {"render_modes": [], "render_fps": CONTROL_RATE_HZ}

    def __init__(
        self,
        course: Course | str | Path | None = None,
        profile: str = "default",
        pilot: Pilot | None = None,
        preview_points: int = 10,
        preview_spacing_m: float = 0.5,
        ramps_ahead: int = 2,
        goal_reward: float = 10.0,
        flip_penalty: float = 100.0,
        wall_penalty: float = 100.0,
        deviation_penalty: float = 50.0,
        stall_penalty: float = 20.0,
        vehicle: VehicleParams | None = None,
        physics: PhysicsParams | None = None,
        loop: LoopParams | None = None,
        sensors: SensorParams | None = None,
        render_mode: str | None = None,
    ):
        if render_mode is not None:
            raise ProblemError(f"render_mode: {render_mode!r}: the environment does not render")
        self.render_mode = render_mode
        self.pilot: Pilot = pilot or PursuitPilot()
        self.layout = ObservationLayout(preview_points, preview_spacing_m, ramps_ahead)
        self.terminal_rewards = {
            "reached_goal": ("goal", goal_reward),
            "flipped": ("flip", -flip_penalty),
            "wall_contact": ("wall", -wall_penalty),
            "stalled": ("stall", -stall_penalty),
        }
        self.deviation_penalty = deviation_penalty
        self.vehicle = vehicle or VehicleParams()
        self._settings = (physics, loop, sensors)
        self._source = course_source(course, profile)
        top = self.vehicle.top_speed_mps
        self.action_space = spaces.Box(0.0, top, shape=(1,), dtype=np.float64)
        self.observation_space = self.layout.space()
        self.result: RunResult | None = None
        self._sim: Simulation | None = None
        if course is not None:  # a bad course fails here, not at the first reset
            self._simulation(self._source.next_course(None, np.random.default_rng(0)))
        self._drive: Drive | None = None
        self._obs: Observation | None = None

    # --- the episode -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode: the course (a new one if random), the vehicle at rest."""
        super().reset(seed=seed)
        if options:
            raise ProblemError(f"options: {sorted(options)}: the environment takes none")
        sim = self._simulation(self._source.next_course(seed, self.np_random))
        sim.reset()
        self._map: CourseMap = sim.course.robot_map()
        self.pilot.reset(self._map, sim.paths)
        self._sensed: list[PathSense] = sense_course(self._map, sim.paths)
        self._drive = drive = Drive(sim, self.pilot.active_path)
        self._obs = drive.observe(self.pilot.active_path)
        if self._obs is None:
            assert drive.ending is not None
            why = drive.ending.reason
            raise ProblemError(f"{sim.course.name}: (course): the run ends at the start: {why}")
        self.result, self._wall_s, self._cmd_mps = None, 0.0, 0.0
        self._along_m, self._violated = self._obs_along(), False
        vector = self._vector(self._obs)
        return vector, self._info(dict.fromkeys(REWARD_TERMS, 0.0), float(vector[2]))

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Applies the speed `action` for one 50 Hz tick; returns the Gymnasium 5-tuple."""
        drive, obs, sim = self._drive, self._obs, self._sim
        if drive is None or obs is None or sim is None:
            raise RuntimeError("step() before reset() or after the episode ended")
        v = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if not math.isfinite(v):
            raise ValueError(f"action: speed {v} is not finite")
        v = min(max(v, 0.0), self.vehicle.top_speed_mps)
        t0 = time.perf_counter()
        path_before = drive.progress.active
        w = self.pilot.yaw_rate_radps(obs, v)
        stepped = drive.apply(v, w, self.pilot.halted)
        self._obs = drive.observe(self.pilot.active_path) if stepped else None
        if stepped:
            self._cmd_mps = v
        self._wall_s += time.perf_counter() - t0
        terms = self._rewards(drive, path_before)
        # A halt or a stall ends the run before the physics steps: the state is `obs`'s.
        vector = self._vector(self._obs if stepped else obs)
        info = self._info(terms, float(vector[2]))
        ending = drive.ending
        reward = sum(terms.values())
        if ending is None:
            return vector, reward, False, False, info
        self._end(drive, sim, info)
        timed_out = ending.kind == "timed_out"
        return vector, reward, not timed_out, timed_out, info

    def close(self) -> None:
        """Drops the simulation."""
        self._sim = self._drive = self._obs = None

    @property
    def course(self) -> Course | None:
        """Returns the course of the current (or last) episode."""
        return self._sim.course if self._sim is not None else None

    @property
    def last_observation(self) -> Observation | None:
        """Returns the loop's `Observation` of the current tick (None once ended)."""
        return self._obs

    # --- parts -----------------------------------------------------------------------------
    def _simulation(self, course: Course) -> Simulation:
        """Returns the simulation of `course`, built again only when the course changes."""
        if self._sim is None or self._sim.course is not course:
            physics, loop, sensors = self._settings
            self._sim = Simulation(course, self.vehicle, physics, loop, sensors)
        return self._sim

    def _obs_along(self) -> float:
        """Returns the arc length of the vehicle's nearest point on the followed path."""
        assert self._drive is not None
        progress = self._drive.progress
        return progress.s_m[progress.hint]

    def _rewards(self, drive: Drive, path_before: int) -> dict[str, float]:
        """Returns this step's reward terms (and remembers the progress and the violation)."""
        terms = dict.fromkeys(REWARD_TERMS, 0.0)
        along = self._obs_along()
        if drive.progress.active == path_before:
            terms["progress"] = along - self._along_m
        self._along_m = along
        if not self._violated and drive.progress.max_dev > self._map.deviation_m:
            self._violated = True
            terms["deviation"] = -self.deviation_penalty
        if drive.ending is not None and drive.ending.kind in self.terminal_rewards:
            term, value = self.terminal_rewards[drive.ending.kind]
            terms[term] = value
        return terms

    def _vector(self, obs: Observation | None) -> np.ndarray:
        """Returns the observation vector of `obs`, or (None: the run has ended after the
        physics stepped) of the simulation's final state."""
        assert self._drive is not None and self._sim is not None
        progress = self._drive.progress
        if obs is not None:
            state = VehicleState(obs.yaw_rad, obs.speed_mps, obs.cmd_speed_mps,
                                 obs.deviation_m, obs.path_index)  # fmt: skip
        else:
            x, y, _, yaw = self._sim.pose()
            dev = progress.path.distance_m(x, y, progress.hint)
            state = VehicleState(yaw, self._sim.speed_mps(), self._cmd_mps, dev, progress.hint)
        return observation_vector(self.layout, self._sensed[progress.active], self._map, state)

    def _info(self, terms: dict[str, float], deviation_m: float) -> dict[str, Any]:
        """Returns the step's info: the run's metrics, the reward terms, the Observation."""
        assert self._drive is not None and self._sim is not None
        progress = self._drive.progress
        info: dict[str, Any] = {
            "time_s": float(self._sim.data.time),
            "progress_m": self._obs_along(),
            "deviation_m": deviation_m,
            "max_deviation_m": progress.max_dev,
            "path": self._sim.course.paths[progress.active].name,
            "tick": self._drive.tick,
        }
        info.update({f"reward_{k}": v for k, v in terms.items()})
        info["observation"] = self._obs
        return info

    def _end(self, drive: Drive, sim: Simulation, info: dict[str, Any]) -> None:
        """Adds the run's verdict and `terrain-speed run`'s summary to the final info."""
        pilot = self.pilot
        explained = getattr(pilot, "controller", pilot)  # a controller's decision trace
        result = self.result = sim.result(drive, explained, self._wall_s)
        assert drive.ending is not None
        info["ending"] = drive.ending.kind
        info["success"] = result.success
        info["abort_reason"] = result.abort_reason
        info["summary"] = run_summary(sim.course, pilot.name, pilot.speed_mps, [], result)
        self._drive = None
