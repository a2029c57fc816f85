"""Small builders shared by the planner tests (pytest puts tests/ on the import path)."""

from __future__ import annotations

from terrain_speed.planning import AdaptivePlanner
from terrain_speed.world.course import Course, build_course, parse_course
from terrain_speed.world.geometry import ResampledPath


def course_of(
    paths: list[dict], mu: float = 1.0, delta: float = 1.0, walls: bool = False
) -> Course:
    """Returns a course of the given paths on one friction."""
    return build_course(
        parse_course(
            {"name": "t", "friction": mu, "deviation_m": delta, "walls": walls, "paths": paths}
        )
    )


def zoned_course_of(
    waypoints: list[list[float]],
    zone: list[list[float]],
    floor_mu: float = 1.0,
    zone_mu: float = 0.02,
    delta: float = 1.0,
) -> Course:
    """Returns an open course of one path on `floor_mu` with one zone of `zone_mu`."""
    spec = {
        "name": "zoned",
        "friction": floor_mu,
        "deviation_m": delta,
        "walls": False,
        "paths": [{"name": "p", "waypoints": waypoints}],
        "zones": [{"friction": zone_mu, "polygon": zone}],
    }
    return build_course(parse_course(spec))


def reset_planner(planner: AdaptivePlanner, course: Course) -> list[ResampledPath]:
    """Resets `planner` on `course` as the loop would and returns the resampled paths."""
    paths = [ResampledPath.from_waypoints(p.waypoints_m, 0.1) for p in course.paths]
    planner.reset(course, paths)
    return paths
