"""What the robot is told about a course (`world.course_map`, `world.friction_map`): the file's
optional `map` section, validated like the rest, and the planner reading only it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import AnalyticModels, observation, reset_planner

from terrain_speed.planning import AdaptivePlanner
from terrain_speed.world.course import build_course
from terrain_speed.world.course_schema import CourseError, parse_course

ZONE = [[4, -2], [8, -2], [8, 2], [4, 2]]
BASE = {
    "name": "m",
    "friction": 0.8,
    "deviation_m": 1.0,
    "walls": False,
    "paths": [{"name": "p", "waypoints": [[0, 0], [20, 0]]}],
    "zones": [{"friction": 0.05, "polygon": ZONE}],
}


def _course(**extra):  # type: ignore[no-untyped-def]
    return build_course(parse_course({**BASE, **extra}))


def test_without_a_map_section_the_robot_is_told_the_ground():
    course = _course()
    x, y = np.array([1.0, 6.0]), np.zeros(2)
    assert course.robot_map().friction_at(x, y).tolist() == [0.8, 0.05]
    assert course.robot_map().surface_at(x, y).tolist() == [0, 1]
    assert course.friction_at(x, y).tolist() == [0.8, 0.05]


def test_a_map_can_miss_a_zone_misstate_a_friction_or_leave_it_unknown():
    x, y = np.array([1.0, 6.0, 12.0]), np.zeros(3)
    unmapped = _course(map={"friction": 0.8}).robot_map()  # the ice patch is not on it
    assert unmapped.friction_at(x, y).tolist() == [0.8, 0.8, 0.8]
    zone_12 = [[10, -2], [14, -2], [14, 2], [10, 2]]
    told = {"friction": "unknown", "zones": [{"friction": 0.3, "polygon": zone_12}]}
    mapped = _course(map=told).robot_map()
    got = mapped.friction_at(x, y)
    assert math.isnan(got[0]) and math.isnan(got[1]) and got[2] == 0.3
    assert mapped.surface_at(x, y).tolist() == [0, 0, 1]
    # The ground is what the file's friction and zones say, whatever the map says.
    assert _course(map=told).friction_at(x, y).tolist() == [0.8, 0.05, 0.8]


@pytest.mark.parametrize(
    ("section", "field"),
    [
        ({"friction": 2.0}, "map.friction"),
        ({"friction": "slippery"}, "map.friction"),
        ({"friction": 0.5, "extra": 1}, "map.extra"),
        (
            {"friction": 0.5, "zones": [{"friction": "unknown", "polygon": [[0, 0], [1, 1]]}]},
            "map.zones.0.polygon",
        ),
        ({"zones": []}, "map.friction"),
    ],
)
def test_a_bad_map_section_is_refused_naming_the_field(section, field):
    with pytest.raises(CourseError) as info:
        parse_course({**BASE, "map": section}, source="c.yaml")
    assert any(field in p for p in info.value.problems), info.value.problems


def test_the_planner_plans_with_the_map_not_the_ground():
    # Ground: mu 0.8 with ice at x 4-8; map: mu 0.8 everywhere (the ice is unmapped).
    ground = _course()
    told = _course(map={"friction": 0.8})
    runs = {}
    for name, course in (("ground", ground), ("map", told)):
        planner = AdaptivePlanner(AnalyticModels())
        (path,) = reset_planner(planner, course)
        planner(observation(2.0, 0.0, 0.0, path))
        runs[name] = planner.decision_trace()["mu"][-1]
    assert runs["ground"] == pytest.approx(0.05)  # a perfect map shows the ice ahead
    assert runs["map"] == pytest.approx(0.8)  # the planner knows only what it is told
