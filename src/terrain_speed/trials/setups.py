"""The paper's two data-collection trials as runnable set-ups (sections V-B-1 and V-C-1),
the stopping trial behind Table I, and two flat trials of ours: the corner on a patch, and
the turn as an arc.

The turn and ramp trials start the vehicle already rolling at the commanded speed, so a
trial measures what happens when the vehicle *arrives* at the turn or ramp at that speed
(the speed the planner must have reached there). The flat and patch trials run on open
ground (no walls) and record the maximum deviation, so one run can be judged against any
delta up to the run's own.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.control.speed_interface import RAMP_RUN_OUT_M
from terrain_speed.sim.loop import LoopParams, RunResult, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course, build_course, parse_course
from terrain_speed.world.geometry import arc_points


@dataclasses.dataclass(frozen=True)
class FlatTrial:
    """Straight leg, a turn of `turn_rad` to the left, straight leg to the goal."""

    turn_rad: float
    mu: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        return build_course(parse_course(self.spec()))

    def spec(self) -> dict[str, Any]:
        """Returns the trial's course file contents."""
        corner = (self.leg_m, 0.0)
        goal = (
            self.leg_m + self.leg_m * math.cos(self.turn_rad),
            self.leg_m * math.sin(self.turn_rad),
        )
        return {
            "name": f"flat_turn_{math.degrees(self.turn_rad):.0f}deg_mu{self.mu:g}",
            "friction": self.mu,
            "deviation_m": self.delta_m,
            "walls": False,
            "paths": [{"name": "trial", "waypoints": [[0.0, 0.0], list(corner), list(goal)]}],
        }


@dataclasses.dataclass(frozen=True)
class PatchTrial:
    """A flat trial whose corner lies on a patch of lower friction (beyond the paper).

    `FlatTrial`'s leg, turn of `turn_rad` and leg on `floor_mu`, with a square of `mu` and
    half-size `patch_m` centred on the corner, its sides along the first leg: the vehicle
    meets the patch `patch_m` before the corner and is off it within `patch_m` of the corner
    along the first leg's heading. The flat trials have one mu everywhere; these measure
    what a corner on a small patch does, for study (no model trains on them; few corners
    of random courses lie on such a patch, docs/reliability.md "the patch trials").
    """

    turn_rad: float
    mu: float
    floor_mu: float
    patch_m: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        flat = FlatTrial(self.turn_rad, self.floor_mu, self.speed_mps, self.delta_m, self.leg_m)
        spec = flat.spec()
        h, x = self.patch_m, self.leg_m
        spec["name"] = (
            f"patch_turn_{math.degrees(self.turn_rad):.0f}deg_mu{self.mu:g}_"
            f"floor{self.floor_mu:g}_{2 * h:g}m"
        )
        spec["zones"] = [
            {"friction": self.mu, "polygon": [[x - h, -h], [x + h, -h], [x + h, h], [x - h, h]]}
        ]
        return build_course(parse_course(spec))


@dataclasses.dataclass(frozen=True)
class ArcTrial:
    """A flat trial whose turn is an arc (beyond the paper): a leg, an arc of `radius_m`
    turning by `turn_rad` to the left (waypoints 0.2 m apart on it), a leg; radius 0 is
    `FlatTrial`'s sharp corner. Paths from a path planner round their corners so; the flat
    trials, and so the planner, know only sharp ones (docs/reliability.md)."""

    turn_rad: float
    mu: float
    radius_m: float
    speed_mps: float
    delta_m: float = 4.0
    leg_m: float = 15.0

    def course(self) -> Course:
        """Returns the trial's course."""
        flat = FlatTrial(self.turn_rad, self.mu, self.speed_mps, self.delta_m, self.leg_m)
        spec = flat.spec()
        if self.radius_m > 0.0:
            arc = arc_points(np.array([self.leg_m, 0.0]), np.array([1.0, 0.0]), self.turn_rad,
                             self.radius_m, 0.2)  # fmt: skip
            out = np.array([math.cos(self.turn_rad), math.sin(self.turn_rad)])
            waypoints = [[0.0, 0.0], *arc.tolist(), (arc[-1] + self.leg_m * out).tolist()]
            spec["paths"][0]["waypoints"] = waypoints
        spec["name"] = (
            f"arc_turn_{math.degrees(self.turn_rad):.0f}deg_r{self.radius_m:g}_mu{self.mu:g}"
        )
        return build_course(parse_course(spec))


@dataclasses.dataclass(frozen=True)
class RampTrial:
    """Run-up, a ramp of `length_m` along the slope at signed `angle_rad`, run-out."""

    length_m: float
    angle_rad: float
    mu: float
    speed_mps: float
    delta_m: float = 1.0
    run_up_m: float = 1.5
    run_out_m: float = RAMP_RUN_OUT_M

    def course(self) -> Course:
        """Returns the trial's course (starting raised when the ramp descends)."""
        run = self.length_m * math.cos(self.angle_rad)
        end = self.run_up_m + run + self.run_out_m
        rise = self.length_m * math.sin(self.angle_rad)
        return build_course(
            parse_course(
                {
                    "name": f"ramp_{self.length_m:g}m_{self.angle_rad:+g}rad_mu{self.mu:g}",
                    "friction": self.mu,
                    "deviation_m": self.delta_m,
                    "walls": False,
                    "start_elevation_m": max(0.0, -rise),
                    "paths": [
                        {
                            "name": "trial",
                            "waypoints": [[0.0, 0.0], [end, 0.0]],
                            "ramps": [
                                {
                                    "at_m": self.run_up_m,
                                    "length_m": self.length_m,
                                    "angle_rad": self.angle_rad,
                                }
                            ],
                        }
                    ],
                }
            )
        )


@functools.lru_cache(maxsize=8)
def _simulation(
    trial: FlatTrial | PatchTrial | ArcTrial | RampTrial,
    vehicle: VehicleParams | None,
    physics: PhysicsParams | None,
    loop: LoopParams | None,
) -> Simulation:
    """Returns the simulation of a trial's course, built once for all its speeds.

    A sweep runs every speed of one course back to back; building the MuJoCo model is a few
    milliseconds, a tenth of a short ramp trial. `Simulation.run` resets the data fully, so a
    reused simulation gives exactly what a fresh one would (tests/test_trials.py).
    """
    return Simulation(trial.course(), vehicle, physics, loop)


def run_trial(
    trial: FlatTrial | PatchTrial | ArcTrial | RampTrial,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    loop: LoopParams | None = None,
) -> RunResult:
    """Runs one trial at its constant commanded speed and returns the outcome."""
    sim = _simulation(dataclasses.replace(trial, speed_mps=0.0), vehicle, physics, loop)
    return sim.run(ConstantSpeed(trial.speed_mps), initial_speed_mps=trial.speed_mps)


@dataclasses.dataclass(frozen=True)
class StoppingTrial:
    """Rolling straight at `speed_mps` on friction `mu`, the vehicle is commanded to stop."""

    mu: float
    speed_mps: float = 2.0
    stopped_below_mps: float = 0.02  # "stopped": forward speed below this
    track_m: float = 60.0  # straight path long enough for mu = 0.001 at top speed

    def course(self) -> Course:
        """Returns a long straight course on open ground."""
        return build_course(
            parse_course(
                {
                    "name": f"stopping_mu{self.mu:g}",
                    "friction": self.mu,
                    "deviation_m": 5.0,
                    "walls": False,
                    "paths": [{"name": "trial", "waypoints": [[0.0, 0.0], [self.track_m, 0.0]]}],
                }
            )
        )


@dataclasses.dataclass(frozen=True)
class StoppingResult:
    """How far and how long the vehicle took to stop."""

    mu: float
    speed_mps: float
    stopping_distance_m: float
    stopping_time_s: float
    stopped: bool  # False: still rolling when the track or the time ran out
    sim_steps: int
    wall_time_s: float


def run_stopping_trial(
    trial: StoppingTrial,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    max_time_s: float = 60.0,
) -> StoppingResult:
    """Brakes from `trial.speed_mps` (wheel speeds commanded to zero) and measures the stop."""
    import time

    import mujoco

    sim = Simulation(trial.course(), vehicle, physics, LoopParams(record_traces=False))
    sim.reset(trial.speed_mps)
    m, d = sim.model, sim.data
    x0, _, _, _ = sim.pose()
    t0 = time.perf_counter()
    steps = 0
    stopped = False
    d.ctrl[:] = 0.0
    while d.time < max_time_s:
        mujoco.mj_step(m, d, sim.nstep)
        steps += sim.nstep
        if abs(sim.speed_mps()) < trial.stopped_below_mps:
            stopped = True
            break
    x1, _, _, _ = sim.pose()
    return StoppingResult(
        mu=trial.mu,
        speed_mps=trial.speed_mps,
        stopping_distance_m=float(x1 - x0),
        stopping_time_s=float(d.time),
        stopped=stopped,
        sim_steps=steps,
        wall_time_s=time.perf_counter() - t0,
    )
