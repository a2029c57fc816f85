"""The package's layers only look down (docs/architecture.md).

Every module of src/terrain_speed belongs to the layer its folder names; it may import
(at module level or inside a function) only from its own layer or an earlier one. The
runtime layers below `learning` never import JAX.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "terrain_speed"
# The pipeline, bottom up: each layer imports only from those before it.
LAYERS = (
    "artifacts",  # atomic files, checksums, the one-line-per-problem error
    "world",  # course schema, terrain queries, geometry
    "vehicle",  # the Jackal's body and wheel kinematics, pure pursuit
    "control",  # Observation, Controller, the SpeedModels protocol, baselines
    "planning",  # the adaptive planner
    "sim",  # scene and the closed loop
    "trials",  # the data-collection set-ups
    "data",  # sweeps, store, labels
    "learning",  # training, evaluation, the numpy runtime and model files
    "studies",  # case study, campaigns, random courses, faults
    "envs",  # Gymnasium environments over the closed loop
    "reporting",  # figures, tables, reports
    "cli",  # the command line
)
RUNTIME = ("world", "vehicle", "control", "planning", "sim")


def _layer(module: str) -> str:
    """Returns the layer of a module named relative to the package ('planning.envelope')."""
    head = module.split(".")[0]
    return "artifacts" if head in ("artifacts", "__init__", "") else head


def _modules() -> list[tuple[str, Path]]:
    out = []
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE).with_suffix("").as_posix().replace("/", ".")
        out.append((rel.removesuffix(".__init__"), f))
    return out


def _imports(path: Path) -> list[tuple[int, str]]:
    """Returns (line, module) for every import of the package or of a third party."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.lineno, node.module))
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
    return out


def test_every_folder_is_a_known_layer() -> None:
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert folders <= set(LAYERS), folders - set(LAYERS)


def _upward(module: str, path: Path) -> list[str]:
    """Returns every import in `path` (module `module`) of a layer above its own."""
    own = LAYERS.index(_layer(module))
    bad = []
    for line, imported in _imports(path):
        if not imported.startswith("terrain_speed"):
            continue
        target = _layer(imported.removeprefix("terrain_speed").removeprefix("."))
        if target not in LAYERS or LAYERS.index(target) > own:
            bad.append(
                f"{path.name}:{line} imports {imported} ({target} is above {_layer(module)})"
            )
    return bad


@pytest.mark.parametrize(("module", "path"), _modules(), ids=lambda m: str(m))
def test_layers_import_only_downwards(module: str, path: Path) -> None:
    bad = _upward(module, path)
    assert not bad, "\n".join(bad)


def test_an_upward_import_inside_a_function_is_caught(tmp_path: Path) -> None:
    src = tmp_path / "x.py"
    src.write_text("import math\n\ndef f():\n    from terrain_speed.sim.loop import Simulation\n")
    assert _upward("planning.x", src) == [
        "x.py:4 imports terrain_speed.sim.loop (sim is above planning)"
    ]
    assert _upward("studies.x", src) == []


@pytest.mark.parametrize(("module", "path"), _modules(), ids=lambda m: str(m))
def test_the_runtime_never_imports_jax(module: str, path: Path) -> None:
    if _layer(module) not in RUNTIME:
        return
    jax = [m for _, m in _imports(path) if m.split(".")[0] in ("jax", "jaxlib", "optax", "equinox")]
    assert not jax, jax


GROUND = "terrain_speed.world.course"  # the built course, whose friction is the ground's


@pytest.mark.parametrize(("module", "path"), _modules(), ids=lambda m: str(m))
def test_controllers_never_see_the_ground(module: str, path: Path) -> None:
    """The planner and the baselines get a `CourseMap` (what the robot is told); the module
    with the ground's friction is not theirs to import."""
    if _layer(module) not in ("control", "planning"):
        return
    assert GROUND not in [m for _, m in _imports(path)]
