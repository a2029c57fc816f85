"""The planner's golden runs: which course, with which settings, faults and seed.

Every case is one closed-loop run of the adaptive planner (the case study's 10 cells, every
regression course, 20 random courses, random courses whose map is wrong or unknown, and runs
that exercise each non-default setting and fault kind). `record.py` runs them and stores
what they did; `test_planner_golden.py` runs them again and asserts that nothing changed.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

HERE = Path(__file__).parent
DATA = HERE.parent / "data"
COURSES = HERE / "courses"  # the case-study cells and the random courses, frozen as files
RECORD = HERE / "planner_golden.json"


@dataclasses.dataclass(frozen=True)
class Case:
    """One golden run: a course file and what `terrain-speed run` would be given."""

    name: str
    course: str  # relative to tests/
    params: tuple[str, ...] = ()  # --param NAME=VALUE
    faults: tuple[str, ...] = ()  # --fault KIND=LEVEL
    seed: int = 0  # --seed (the faults' noise)
    planner: str = "adaptive"  # --planner: adaptive, constant or curvature
    speed_mps: float | None = None  # --speed (constant)

    @property
    def path(self) -> Path:
        return HERE.parent / self.course


def _manifest(folder: Path) -> list[str]:
    return sorted(json.loads((folder / "manifest.json").read_text())["courses"])


def _rel(path: Path) -> str:
    return path.relative_to(HERE.parent).as_posix()


def cases() -> list[Case]:
    """Returns every golden case, in a fixed order."""
    out: list[Case] = []
    for f in sorted(COURSES.glob("case_*.yaml")):
        out.append(Case(f"case/{f.stem}", _rel(f)))
    for folder in ("regression_courses", "regression_courses_failing"):
        for name in _manifest(DATA / folder):
            out.append(Case(f"{folder}/{Path(name).stem}", _rel(DATA / folder / name)))
    for f in sorted(COURSES.glob("random_*.yaml")):
        out.append(Case(f"random/{f.stem}", _rel(f)))
    for f in sorted(COURSES.glob("map_*.yaml")):  # a map unlike the ground: the estimator
        out.append(Case(f"map/{f.stem}", _rel(f)))
    case = COURSES / "case_walls_mu0.09.yaml"
    open_05 = COURSES / "case_open_mu0.5.yaml"
    walls_1 = COURSES / "case_walls_mu1.yaml"
    reg = DATA / "regression_courses"
    smooth = sorted(COURSES.glob("random_smooth_*.yaml"))
    # Each non-default setting, on a course where it acts.
    options: list[tuple[Path, tuple[str, ...]]] = [
        (case, ("reaction_rule=table",)),
        (open_05, ("reaction_rule=table",)),
        (walls_1, ("route_cost=time",)),
        (reg / "seed6_course_0048.yaml", ("route_cost=time",)),
        (reg / "seed11_course_0034.yaml", ("route_cost=time",)),
        (reg / "smooth402_course_0078.yaml", ("arc_speed=true",)),
        (smooth[0], ("arc_speed=true",)),
        (smooth[1], ("arc_speed=true",)),
        (case, ("envelope_friction=lowest",)),
        (reg / "seed7_course_0058.yaml", ("envelope_friction=lowest",)),
        (case, ("corner_rule=disc",)),
        (case, ("alignment_eps_rule=fixed",)),
        (case, ("turn_reference=yaw",)),
        (case, ("stop_at_goal=false",)),
        (case, ("alignment_ticks=0",)),
        (case, ("traction_accel_share=0.5", "misaligned_ramp_share=0")),
        (open_05, ("pursuit.gain=1.5", "brake_safety_factor=0.5")),
    ]
    for path, params in options:
        out.append(Case(f"param/{path.stem}+{'+'.join(params)}", _rel(path), params=params))
    faults: list[tuple[Path, tuple[str, ...]]] = [
        (case, ("mu-bias=2",)),
        (case, ("mu-noise=0.5",)),
        (case, ("odom-noise=0.1",)),
        (open_05, ("odom-noise=0.3",)),
        (case, ("odom-dropout=0.3",)),
        (walls_1, ("motor-loss=0.5",)),
    ]
    for path, fault in faults:
        out.append(Case(f"fault/{path.stem}+{'+'.join(fault)}", _rel(path), faults=fault, seed=3))
    for path, planner, speed in (
        (case, "constant", 2.0),
        (COURSES / "random_default_9001_0003.yaml", "constant", 0.6),
        (open_05, "curvature", None),
    ):
        label = planner if speed is None else f"{planner}-{speed:g}"
        out.append(
            Case(f"baseline/{path.stem}+{label}", _rel(path), planner=planner, speed_mps=speed)
        )
    return out
