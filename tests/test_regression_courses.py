"""Random courses on which the adaptive planner once failed (seeds 1 to 7, 11 and 12 of
`courses random`, seeds 103 to 107 of `--profile wide`, and a few hand-made), run with real
MuJoCo: the safety verdicts hold on every one, and a course some constant speed finishes is
finished; two (seeds 6 and 11) are also driven with `route_cost=time`, and one (smooth seed
402) with `arc_speed`.
Courses it does not finish are strict xfails of the second test naming why
(tests/data/*/manifest.json); they stay in the first, so a safe halt that turns into a flip
fails; a course still unsafe (manifest "unsafe") is a strict xfail there too.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest

from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.sim.loop import RunResult, Simulation
from terrain_speed.studies.campaign import untraversable_entry
from terrain_speed.world.course import load_course

DATA = Path(__file__).parent / "data"


def _cases(folder: str, failing: bool, test: str) -> list:  # type: ignore[type-arg]
    """Returns the courses of a folder as pytest params; `test` is "safe" or "finishes"."""
    manifest = json.loads((DATA / folder / "manifest.json").read_text())["courses"]
    cases = []
    for name, info in sorted(manifest.items()):
        # A course no constant speed finishes has nothing to finish: no xfail there.
        finishable = info["best_constant_mps"] is not None
        why = (
            info.get("unsafe")
            if test == "safe"
            else (info["reason"] if failing and finishable else None)
        )
        marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
        cases.append(
            pytest.param(DATA / folder / name, info["best_constant_mps"], marks=marks, id=name)
        )
    return cases


def _all(test: str) -> list:  # type: ignore[type-arg]
    return _cases("regression_courses", False, test) + _cases(
        "regression_courses_failing", True, test
    )


@pytest.fixture(scope="module")
def models() -> LearnedSpeedModels:
    return LearnedSpeedModels.load()


@functools.cache
def _run(path: Path, models: LearnedSpeedModels) -> tuple[RunResult, str]:
    course = load_course(path)
    result = Simulation(course).run(AdaptivePlanner(models))
    return result, untraversable_entry(course, result)


@pytest.mark.parametrize(("path", "best_constant_mps"), _all("safe"))
def test_adaptive_is_safe(
    path: Path, best_constant_mps: float | None, models: LearnedSpeedModels
) -> None:
    """Every course, still-failing ones included: no flip, wall, delta violation or drive
    onto an untraversable ramp (a course that halts short of its goal is safe)."""
    result, entry = _run(path, models)
    assert not result.flipped
    assert not result.wall_contact
    assert not result.deviation_violation
    assert entry == ""


@pytest.mark.parametrize(("path", "best_constant_mps"), _all("finishes"))
def test_adaptive_finishes_what_a_constant_speed_finishes(
    path: Path, best_constant_mps: float | None, models: LearnedSpeedModels
) -> None:
    result, _ = _run(path, models)
    assert not result.wall_contact
    if best_constant_mps is not None:
        assert result.success, result.abort_reason


@pytest.mark.parametrize(
    ("name", "path_name"),
    [
        ("seed6_course_0048.yaml", "main"),  # longer, on grip: faster than the icy corner
        ("seed11_course_0034.yaml", "main"),  # the path it faces on split mu: no pivot
    ],
)
def test_route_by_predicted_time_takes_the_faster_path_safely(
    name: str, path_name: str, models: LearnedSpeedModels
) -> None:
    path = DATA / "regression_courses" / name
    course = load_course(path)
    result = Simulation(course).run(AdaptivePlanner(models, params_with(["routing.cost=time"])))
    assert result.success and not result.wall_contact, result.abort_reason
    assert untraversable_entry(course, result) == ""
    assert result.path_taken == path_name
    by_distance, _ = _run(path, models)
    assert result.time_s <= by_distance.time_s


def test_arc_speed_keeps_an_off_heading_start_on_ice_safe(models: LearnedSpeedModels) -> None:
    # The first form of arc_speed let this start, 28 deg off the path on mu 0.047, up to
    # 1.9 m/s as if on an 8 m arc, and the vehicle slid into the wall.
    path = DATA / "regression_courses" / "smooth402_course_0078.yaml"
    course = load_course(path)
    result = Simulation(course).run(
        AdaptivePlanner(models, params_with(["envelope.arc_speed=true"]))
    )
    assert result.success and not result.wall_contact, result.abort_reason
    assert not result.deviation_violation and not result.flipped
