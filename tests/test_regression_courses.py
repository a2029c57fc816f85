"""Random courses on which the adaptive planner once failed (seeds 1 to 7, 11 and 12 of
`courses random`, seeds 103 to 107 of `--profile wide`, and a few hand-made), run with real
MuJoCo: the safety verdicts hold on every one, and a course some constant speed finishes is
finished; two (seeds 6 and 11) are also driven with `route_cost=time`, and one (smooth seed
402) with `arc_speed`.
Courses it does not finish are strict xfails of the second test, expected to halt for the
reason their manifest records (tests/data/regression_courses_failing/manifest.json
"reason"): finishing, stalling, flipping or halting for another reason fails it. They stay in
the first, so a safe halt that turns into a flip fails; a course still unsafe (manifest
"unsafe") is a strict xfail there too.
"""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path
from typing import Any

import pytest

from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.sim.loop import RunResult, Simulation
from terrain_speed.studies.campaign import untraversable_entry
from terrain_speed.world.course import load_course

DATA = Path(__file__).parent / "data"
PASSING, FAILING = "regression_courses", "regression_courses_failing"
FOLDERS = (PASSING, FAILING)


class HaltedAsRecorded(Exception):
    """A course that still fails halted for the reason its manifest records: the expected
    failure of its strict xfail (any other failure fails the test)."""


# What a halt refuses: "<what> of path <name> (<where>) not traversable (<verdict>) ...".
_VERDICTS = (" not traversable", " not vouched for", " not reachable")
_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def _opening_parenthesis(text: str) -> str | None:
    """Returns what the parenthesis opening `text` (" (...") holds, nested ones kept."""
    if not text.startswith(" ("):
        return None
    depth = 0
    for j, ch in enumerate(text[1:], start=1):
        depth += (ch == "(") - (ch == ")")
        if depth == 0:
            return text[2:j]
    return None


def halts_as_recorded(abort_reason: str, recorded: str) -> bool:
    """Returns whether a run's abort reason is the recorded halt: the same thing refused on
    the same path, where the record gives it for the same verdict in the same words (its
    numbers, the networks' probabilities and speeds, may differ). The paths tried after it
    are not compared: their verdicts drift with the networks too."""
    found = [recorded.find(v) + len(v) for v in _VERDICTS if v in recorded]
    if not found:
        raise ValueError(f"no verdict in the recorded halt {recorded!r}")
    cut = min(found)
    if not abort_reason.startswith(recorded[:cut]):
        return False
    wanted = _opening_parenthesis(recorded[cut:])
    if wanted is None:  # recorded without the verdict's words
        return True
    got = _opening_parenthesis(abort_reason[cut:])
    pattern = _NUMBER.pattern.join(re.escape(part) for part in _NUMBER.split(wanted))
    return got is not None and re.fullmatch(pattern, got) is not None


def _manifest(folder: str) -> dict[str, Any]:
    return json.loads((DATA / folder / "manifest.json").read_text())["courses"]


def _safe_cases() -> list:  # type: ignore[type-arg]
    """Returns every course as a pytest param; one still unsafe (manifest "unsafe") is a
    strict xfail."""
    cases = []
    for folder in FOLDERS:
        for name, info in sorted(_manifest(folder).items()):
            why = info.get("unsafe")
            marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
            cases.append(
                pytest.param(DATA / folder / name, info["best_constant_mps"], marks=marks, id=name)
            )
    return cases


def _finish_cases() -> list:  # type: ignore[type-arg]
    """Returns every course as a pytest param with the halt it is recorded with: a course
    of the failing folder that some constant speed finishes is a strict xfail, expected to
    halt as its manifest "reason" says (a course no constant speed finishes has nothing to
    finish: no xfail there)."""
    cases = []
    for folder in FOLDERS:
        for name, info in sorted(_manifest(folder).items()):
            finishable = info["best_constant_mps"] is not None
            recorded = info["reason"] if folder == FAILING and finishable else None
            marks = (
                [pytest.mark.xfail(strict=True, raises=HaltedAsRecorded, reason=recorded)]
                if recorded
                else []
            )
            path = DATA / folder / name
            cases.append(
                pytest.param(path, info["best_constant_mps"], recorded, marks=marks, id=name)
            )
    return cases


@pytest.fixture(scope="module")
def models() -> LearnedSpeedModels:
    return LearnedSpeedModels.load()


@functools.cache
def _run(path: Path, models: LearnedSpeedModels) -> tuple[RunResult, str]:
    course = load_course(path)
    result = Simulation(course).run(AdaptivePlanner(models))
    return result, untraversable_entry(course, result)


@pytest.mark.parametrize(("path", "best_constant_mps"), _safe_cases())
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


@pytest.mark.parametrize(("path", "best_constant_mps", "recorded_halt"), _finish_cases())
def test_adaptive_finishes_what_a_constant_speed_finishes(
    path: Path,
    best_constant_mps: float | None,
    recorded_halt: str | None,
    models: LearnedSpeedModels,
) -> None:
    """A course some constant speed finishes is finished; one that still fails halts for
    the recorded reason (its expected failure), and fails the test if it finishes (strict),
    or stalls, flips or halts for another reason."""
    result, _ = _run(path, models)
    assert not result.wall_contact
    if best_constant_mps is None:
        return
    if recorded_halt is not None and not result.success:
        assert result.halted, f"expected the recorded halt, got: {result.abort_reason}"
        assert halts_as_recorded(result.abort_reason, recorded_halt), (
            f"halted for another reason: {result.abort_reason!r}, recorded: {recorded_halt!r}"
        )
        raise HaltedAsRecorded(result.abort_reason)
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
    path = DATA / PASSING / name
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
    path = DATA / PASSING / "smooth402_course_0078.yaml"
    course = load_course(path)
    result = Simulation(course).run(
        AdaptivePlanner(models, params_with(["envelope.arc_speed=true"]))
    )
    assert result.success and not result.wall_contact, result.abort_reason
    assert not result.deviation_violation and not result.flipped


def test_a_recorded_halt_is_the_same_blocker_and_verdict_whatever_its_numbers():
    recorded = (
        "halted: turn at s=4.2 m of path main (120 deg within 1.6 m, mu=0.0527) not vouched "
        "for (flat_feasible p=0.46: no tested speed kept a 78 deg turn within 0.39 m on mu "
        "0.0527) and no other path (detour: ramp 0 not traversable)"
    )
    drifted = recorded.replace("p=0.46", "p=0.35").replace("78 deg", "80 deg")
    assert halts_as_recorded(drifted.replace("(detour: ramp 0 not traversable)", ""), recorded)
    other_turn = recorded.replace("s=4.2 m", "s=9.0 m")
    other_path = recorded.replace("of path main", "of path detour")
    other_verdict = recorded.replace("flat_feasible p=0.46: no tested speed kept", "mu below")
    for wrong in (other_turn, other_path, other_verdict, "stalled (no progress)", "flipped"):
        assert not halts_as_recorded(wrong, recorded), wrong
    # Recorded without the verdict's words: the blocker alone is compared.
    bare = "halted: ramp 0 of path main (0.5 m at -0.70 rad, mu=1) not traversable: see notes"
    assert halts_as_recorded(
        "halted: ramp 0 of path main (0.5 m at -0.70 rad, mu=1) not traversable (p=0.06)", bare
    )
    assert not halts_as_recorded(
        "halted: ramp 1 of path main (0.5 m at -0.70 rad, mu=1) not traversable (p=0.06)", bare
    )
