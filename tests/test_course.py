"""Course files: the schema contract, validation messages, derived geometry."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from terrain_speed.world.course import CourseError, build_course, load_course, parse_course

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "courses" / "example.yaml"


def test_example_course_from_the_issue_loads():
    course = load_course(EXAMPLE)
    assert [p.name for p in course.paths] == ["direct", "detour"]
    direct = course.paths[0]
    # Up 3 m at 0.4 rad, flat, down again: back to the ground after the second ramp.
    assert direct.elevation.at(0.0) == 0.0
    assert math.isclose(float(direct.elevation.at(10.0)), 3.0 * math.sin(0.4))
    assert math.isclose(float(direct.elevation.at(30.0)), 0.0, abs_tol=1e-12)
    assert course.by_priority() == [0, 1]  # direct (35 m) before detour (45 m)


def test_friction_map_later_zone_wins():
    data = yaml.safe_load(EXAMPLE.read_text())
    data["zones"].append({"friction": 0.9, "polygon": [[4, -1], [6, -1], [6, 1], [4, 1]]})
    course = build_course(parse_course(data))
    mu = course.friction_at(np.array([0.0, 3.0, 5.0]), np.array([5.0, 0.0, 0.0]))
    assert mu.tolist() == [0.5, 0.05, 0.9]


def _problems(data: dict) -> list[str]:
    with pytest.raises(CourseError) as info:
        parse_course(data, source="c.yaml")
    return info.value.problems


def _base() -> dict:
    return yaml.safe_load(EXAMPLE.read_text())


@pytest.mark.parametrize(
    ("mutate", "expected"),
    [
        (lambda d: d.update(friction=2.0), "friction"),
        (lambda d: d.update(deviation_m=-1), "deviation_m"),
        (lambda d: d["paths"][0].update(waypoints=[[0, 0]]), "paths.0.waypoints"),
        (lambda d: d["paths"][0].update(waypoints=[[0, 0], [0, 0], [20, 15]]), "repeat"),
        (
            lambda d: d["paths"][0]["ramps"].append(
                {"at_m": 34.0, "length_m": 3, "angle_rad": 0.4}
            ),
            "past the end",
        ),
        (
            lambda d: d["paths"][0]["ramps"].append(
                {"at_m": 19.0, "length_m": 3, "angle_rad": 0.4}
            ),
            "turn",
        ),
        (
            lambda d: d["zones"].append(
                {"friction": 0.1, "polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}
            ),
            "polygon",
        ),
        (lambda d: d.update(colour="red"), "colour"),
        (
            lambda d: d["paths"][1].update(waypoints=[[0, 0], [0, 10], [20, 10], [20, 16]]),
            "common goal",
        ),
    ],
)
def test_invalid_courses_name_field_and_reason(mutate, expected):
    data = _base()
    mutate(data)
    problems = _problems(data)
    assert any(expected in p for p in problems), problems
    assert all(p.startswith("c.yaml: ") for p in problems)


def test_descending_below_the_ground_is_rejected_unless_the_start_is_raised():
    data = {
        "name": "down",
        "friction": 0.5,
        "deviation_m": 1.0,
        "paths": [
            {
                "name": "p",
                "waypoints": [[0, 0], [10, 0]],
                "ramps": [{"at_m": 3.0, "length_m": 1.0, "angle_rad": -0.5}],
            }
        ],
    }
    assert any("below 0" in p for p in _problems(data))
    data["start_elevation_m"] = 0.5
    course = build_course(parse_course(data))
    assert math.isclose(float(course.paths[0].elevation.at(10.0)), 0.5 - math.sin(0.5))


def test_a_raised_path_of_many_short_segments_builds():
    # A quarter circle in 23 segments on raised ground: its segment sum exceeds its
    # cumulative sum by an ulp, and the plateau's end at the goal was taken for a vertex
    # (IndexError from load_course, found on the smooth random profile).
    a = np.linspace(0.0, math.pi / 2, 24)
    pts = np.round(np.c_[5 * np.sin(a), 5 - 5 * np.cos(a)], 3)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert seg.sum() > np.cumsum(seg)[-1]  # the case itself
    path = {"name": "p", "waypoints": pts.tolist()}
    data = {"name": "arc", "friction": 1.0, "deviation_m": 0.5, "walls": False,
            "start_elevation_m": 0.3, "paths": [path]}  # fmt: skip
    course = build_course(parse_course(data))
    assert math.isclose(float(course.paths[0].elevation.at(7.0)), 0.3)


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(CourseError, match="no such file"):
        load_course(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(CourseError, match="not valid YAML"):
        load_course(bad)
