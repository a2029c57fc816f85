"""The case study of section VI: the adaptive planner against the baselines, cell by cell.

A cell is (friction mu, variant, planner). The variants are the paper's two: walls at 1 m with
delta = 1 m, and open ground with delta = 3 m, both made from one course file by overriding
`walls` and `deviation_m`. Planners: the adaptive planner, constant 0.2 and 2.0 m/s (the
paper's), Nav2's curvature-regulated pure pursuit, and the best safe constant speed (found
by search, the bar adaptation must beat).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.resources
import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

import terrain_speed
from terrain_speed.artifacts import code_sha256, sha256_bytes, write_atomic
from terrain_speed.control.baselines import ConstantSpeed, CurvatureRegulated
from terrain_speed.control.controller import Controller
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.sim.loop import LoopParams, RunResult, Simulation
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.studies.best_constant import best_safe_constant_speed
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import Course, build_course, load_course
from terrain_speed.world.course_schema import parse_course

MUS = (1.0, 0.5, 0.09, 0.05, 0.009)  # section VI: the flat data's frictions
# best_constant: the fastest safe constant speed over every path (the planner's choice of
# route, so speed policies are compared); best_constant_shortest: on the shortest path only,
# as the paper's constant-speed runs drive (no replanning).
PLANNERS = (
    "adaptive",
    "adaptive_shortest",  # the paper's routing: the shortest path first, replanned when blocked
    "constant_0.2",
    "constant_2.0",
    "curvature",
    "best_constant",
    "best_constant_shortest",
)


@dataclasses.dataclass(frozen=True)
class Variant:
    """An obstacle configuration of the case study (section VI)."""

    name: str
    walls: bool
    deviation_m: float


VARIANTS = {
    "walls": Variant("walls", walls=True, deviation_m=1.0),
    "open": Variant("open", walls=False, deviation_m=3.0),
}


def course_path() -> Path:
    """Returns the packaged case-study course file."""
    return Path(str(importlib.resources.files("terrain_speed") / "courses" / "case_study.yaml"))


def with_variant(course: Course, variant: Variant, mu: float | None = None) -> Course:
    """Returns `course` with the variant's walls and delta (and friction `mu`, if given)."""
    data = course.spec.model_dump()
    data["walls"] = variant.walls
    data["deviation_m"] = variant.deviation_m
    if mu is not None:
        data["friction"] = mu
        for zone in data["zones"]:
            zone["friction"] = mu
    data["name"] = f"{course.name}_{variant.name}"
    return build_course(parse_course(data, source=f"{course.name} ({variant.name})"))


def write_cells(out_dir: Path, course: Course | None = None) -> list[Path]:
    """Writes every (variant, mu) cell of the case study as a course file into `out_dir`
    (case_<variant>_mu<mu>.yaml), so that a campaign can run them: the fault table of
    docs/reliability.md is `terrain-speed campaign` over these."""
    import yaml

    base = course or load_course(course_path())
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name, variant in VARIANTS.items():
        for mu in MUS:
            data = with_variant(base, variant, mu).spec.model_dump(mode="json")
            path = out / f"case_{name}_mu{mu:g}.yaml"
            header = (
                f"# case study cell: {name} (walls={variant.walls}, "
                f"delta {variant.deviation_m:g} m), mu {mu:g}\n"
            )
            write_atomic(path, header + yaml.safe_dump(data, sort_keys=False, width=100))
            files.append(path)
    return files


def make_controller(
    planner: str, models: SpeedModels | None, speed_mps: float | None = None
) -> Controller:
    """Returns the controller for a planner name ('adaptive', 'constant', 'constant_V',
    'curvature'); 'best_constant' is a search, not one controller (see `run_cell`)."""
    if planner in ("adaptive", "adaptive_shortest"):
        if models is None:
            raise ValueError("the adaptive planner needs speed models")
        if planner == "adaptive_shortest":
            return AdaptivePlanner(models, params_with(["routing.cost=distance"]))
        return AdaptivePlanner(models, PlannerParams())
    if planner == "curvature":
        return CurvatureRegulated()
    if planner.startswith("constant"):
        v = speed_mps if planner == "constant" else float(planner.split("_", 1)[1])
        if v is None:
            raise ValueError("a constant-speed planner needs a speed")
        return ConstantSpeed(v)
    raise ValueError(f"unknown planner {planner!r} (one of {', '.join(PLANNERS)})")


@dataclasses.dataclass
class Cell:
    """One case-study run: its row of the results table and the run itself (for figures)."""

    row: dict[str, Any]
    result: RunResult | None  # None: best_constant found no safe speed


def result_row(
    course: Course, variant: str, mu: float, planner: str, speed: float | None, r: RunResult | None
) -> dict[str, Any]:
    """Returns one results.json row (the report's contract)."""
    row: dict[str, Any] = {
        "course": course.name,
        "variant": variant,
        "mu": mu,
        "delta_m": course.deviation_m,
        "planner": planner,
        "speed_mps": speed,
    }
    if r is None:
        row.update(
            success=False,
            time_s=None,
            max_deviation_m=None,
            replans=0,
            path_taken=None,
            mean_speed_mps=None,
            abort_reason="no constant speed on the 0.1 m/s grid succeeds",
        )
        return row
    row.update(
        success=r.success,
        time_s=round(r.time_s, 3),
        max_deviation_m=round(r.max_deviation_m, 4),
        replans=r.replans,
        path_taken=r.path_taken,
        mean_speed_mps=round(r.mean_speed_mps, 4),
        reached_goal=r.reached_goal,
        flipped=r.flipped,
        stalled=r.stalled,
        wall_contact=r.wall_contact,
        halted=r.halted,
        abort_reason=r.abort_reason,
        wall_time_s=round(r.wall_time_s, 3),
    )
    return row


def run_cell(
    base: Course,
    variant: Variant,
    mu: float,
    planner: str,
    models: SpeedModels | None,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
    loop: LoopParams | None = None,
) -> Cell:
    """Runs one cell of the case study from rest at the start."""
    course = with_variant(base, variant, mu)
    if planner in ("best_constant", "best_constant_shortest"):
        found = best_safe_constant_speed(
            course, vehicle, physics, loop, all_paths=planner == "best_constant"
        )
        return Cell(
            result_row(course, variant.name, mu, planner, found.speed_mps, found.result),
            found.result,
        )
    controller = make_controller(planner, models)
    result = Simulation(course, vehicle, physics, loop).run(controller)
    speed = controller.speed_mps if isinstance(controller, ConstantSpeed) else None
    return Cell(result_row(course, variant.name, mu, planner, speed, result), result)


def cell_key(course: Course, variant: str, mu: float, planner: str, models: str) -> str:
    """Returns the cache key of a cell: everything its outcome depends on."""
    payload = {
        "course": course.spec.model_dump(mode="json"),
        "variant": variant,
        "mu": mu,
        "planner": planner,
        "models": models if planner.startswith("adaptive") else "",
        "vehicle": VehicleParams().hash(),
        "physics": dataclasses.asdict(PhysicsParams()),
        # Only the adaptive planner's cells depend on its settings.
        "planner_params": repr(PlannerParams()) if planner.startswith("adaptive") else "",
        "package": terrain_speed.__version__,
        "code": code_sha256(),  # a code change reruns the cells (planner, physics, loop)
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


# The cache stores what the report reads of a run: its outcome, its traces (figures) and the
# decisions that Fig. 11 draws; JSON, so that reading a cache folder runs no code.
CACHE_FORMAT = 1
_CACHED_DECISIONS = ("time_s", "theta_rad")
_RESULT_FIELDS = tuple(
    f.name for f in dataclasses.fields(RunResult) if f.name not in ("traces", "info")
)


def _jsonable(o: Any) -> Any:
    if hasattr(o, "tolist"):  # numpy arrays and scalars
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def cell_json(cell: Cell) -> bytes:
    """Returns a cell as the JSON the cache stores: its row and what the report needs of it."""
    result: dict[str, Any] | None = None
    if cell.result is not None:
        r = cell.result
        result = {name: getattr(r, name) for name in _RESULT_FIELDS}
        result["traces"] = {k: np.asarray(v, dtype=float) for k, v in r.traces.items()}
        decisions = r.info.get("decisions")
        if decisions is not None:
            result["decisions"] = {k: decisions[k] for k in _CACHED_DECISIONS}
    body = {"format": CACHE_FORMAT, "row": cell.row, "result": result}
    return json.dumps(body, default=_jsonable).encode()


def cell_from_json(data: bytes) -> Cell:
    """Returns the cell `cell_json` stored; raises ValueError, KeyError, TypeError or
    AttributeError where the data is not such a cell."""
    body = json.loads(data)
    if body["format"] != CACHE_FORMAT:
        raise ValueError(f"cache format {body['format']!r}, not {CACHE_FORMAT}")
    stored = body["result"]
    if stored is None:
        return Cell(dict(body["row"]), None)
    info: dict[str, Any] = {}
    if "decisions" in stored:
        info["decisions"] = {k: np.asarray(stored["decisions"][k]) for k in _CACHED_DECISIONS}
    traces = {k: np.asarray(v, dtype=float) for k, v in stored["traces"].items()}
    result = RunResult(**{name: stored[name] for name in _RESULT_FIELDS}, traces=traces, info=info)
    return Cell(dict(body["row"]), result)


def _cached(path: Path) -> Cell | None:
    """Returns the cell stored at `path` if its sha256 sidecar matches, else None."""
    side = path.with_name(path.name + ".sha256")
    if not (path.exists() and side.exists()):
        return None
    data = path.read_bytes()
    if hashlib.sha256(data).hexdigest() != side.read_text().strip():
        return None  # corrupt or truncated: recompute, never use it
    try:
        return cell_from_json(data)
    except (ValueError, KeyError, TypeError, AttributeError):
        return None  # not a cell this code stores: recompute


def _store(path: Path, cell: Cell) -> None:
    data = cell_json(cell)
    write_atomic(path, data)
    write_atomic(path.with_name(path.name + ".sha256"), sha256_bytes(data))


def run_case_study(
    models: SpeedModels | None,
    mus: Iterable[float] = MUS,
    variants: Iterable[str] = tuple(VARIANTS),
    planners: Iterable[str] = PLANNERS,
    course: Course | None = None,
    on_cell: Callable[[Cell], None] | None = None,
    cache_dir: Path | None = None,
    models_id: str = "",
) -> list[Cell]:
    """Runs every (mu, variant, planner) cell and returns them in that order.

    With `cache_dir`, a cell whose key (course, cell, `models_id`, vehicle, physics, planner
    settings, package version and code) was run before is read back instead of run again.
    """
    base = course or load_course(course_path())
    cells = []
    for mu in mus:
        for name in variants:
            for planner in planners:
                path = None
                cell = None
                if cache_dir is not None:
                    key = cell_key(base, name, mu, planner, models_id)
                    path = Path(cache_dir) / f"{key[:24]}.json"
                    cell = _cached(path)
                if cell is None:
                    cell = run_cell(base, VARIANTS[name], mu, planner, models)
                    if path is not None:
                        _store(path, cell)
                cells.append(cell)
                if on_cell is not None:
                    on_cell(cell)
    return cells
