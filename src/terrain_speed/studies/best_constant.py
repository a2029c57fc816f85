"""The best safe constant speed of a course: the bar a speed policy must beat."""

from __future__ import annotations

import dataclasses

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.sim.loop import LoopParams, RunResult, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course


@dataclasses.dataclass(frozen=True)
class ConstantSearch:
    """The outcome of `best_safe_constant_speed`: the speed found and every run tried."""

    speed_mps: float | None  # None: no tested constant speed succeeds on any path searched
    path_name: str | None  # the path it was driven on
    result: RunResult | None  # the run at `speed_mps`
    tried: tuple[tuple[str, float, bool], ...]  # (path, speed, success) in search order


def best_safe_constant_speed(
    course: Course,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    loop: LoopParams | None = None,
    top_speed_mps: float = 2.0,
    step_mps: float = 0.1,
    min_speed_mps: float = 0.1,
    all_paths: bool = True,
) -> ConstantSearch:
    """Returns the constant speed on the `step_mps` grid that reaches the goal soonest.

    Per path (every path by priority, or only the shortest), the search walks down from the
    top speed and stops at the first success, the fastest by construction: success need not
    be monotone in speed (a steep descent can flip the vehicle at middle speeds and not at
    the top one). Searching every path gives the constant-speed baseline the same choice of
    route the planner has, so the comparison is of speed policies, not of routes. A slower
    speed on a later path is skipped once it cannot beat the best time so far.
    """
    sim = Simulation(course, vehicle, physics, loop)
    n = round((top_speed_mps - min_speed_mps) / step_mps)
    order = course.by_priority() if all_paths else course.by_priority()[:1]
    tried: list[tuple[str, float, bool]] = []
    best: tuple[float, str, RunResult] | None = None
    for k in order:
        name = course.paths[k].name
        length = sim.paths[k].length_m
        for j in range(n + 1):
            v = round(top_speed_mps - j * step_mps, 6)
            if best is not None and length / v >= best[2].time_s:
                break  # even at a constant v all the way it cannot arrive sooner
            # Only the verdict matters here: a run that has left delta has failed already.
            result = sim.run(ConstantSpeed(v, path_name=name), stop_at_failure=True)
            tried.append((name, v, result.success))
            if result.success:
                if best is None or result.time_s < best[2].time_s:
                    best = (v, name, result)
                break
    if best is None:
        return ConstantSearch(None, None, None, tuple(tried))
    return ConstantSearch(best[0], best[1], best[2], tuple(tried))
