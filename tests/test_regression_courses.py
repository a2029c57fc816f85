"""Random courses on which the adaptive planner once failed (seed 1 of `courses random`), run
with real MuJoCo: the safety verdicts always hold, and a course some constant speed finishes
is finished. Courses it still fails are strict xfails naming why (tests/data/*/manifest.json).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from terrain_speed.campaign import untraversable_entry
from terrain_speed.course import load_course
from terrain_speed.planner import AdaptivePlanner
from terrain_speed.sim import Simulation
from terrain_speed.speed_models import LearnedSpeedModels

DATA = Path(__file__).parent / "data"


def _cases(folder: str, failing: bool) -> list:  # type: ignore[type-arg]
    manifest = json.loads((DATA / folder / "manifest.json").read_text())["courses"]
    cases = []
    for name, info in sorted(manifest.items()):
        marks = [pytest.mark.xfail(strict=True, reason=info["reason"])] if failing else []
        cases.append(
            pytest.param(DATA / folder / name, info["best_constant_mps"], marks=marks, id=name)
        )
    return cases


@pytest.fixture(scope="module")
def models() -> LearnedSpeedModels:
    return LearnedSpeedModels.load()


@pytest.mark.parametrize(
    ("path", "best_constant_mps"),
    _cases("regression_courses", False) + _cases("regression_courses_failing", True),
)
def test_adaptive_is_safe_and_finishes_what_a_constant_speed_finishes(
    path: Path, best_constant_mps: float | None, models: LearnedSpeedModels
) -> None:
    course = load_course(path)
    result = Simulation(course).run(AdaptivePlanner(models))
    assert not result.flipped
    assert not result.wall_contact
    assert not result.deviation_violation
    assert untraversable_entry(course, result) == ""
    if best_constant_mps is not None:
        assert result.success, result.abort_reason
