"""Trial grids from YAML: presets, grid files, and the checks that list every problem.

A grid field is a list of numbers or an inclusive {start, stop, step} range (swept), or one
positive number (fixed); the grid's kind (`trials.registry.KINDS`) says which fields it has
and the range each value must lie in.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import math
from pathlib import Path
from typing import Any

import yaml

from terrain_speed.artifacts import ProblemError
from terrain_speed.trials.grid import exact
from terrain_speed.trials.kind import Grid, TrialKind
from terrain_speed.trials.registry import KINDS as TRIAL_KINDS

KINDS = tuple(TRIAL_KINDS)
# The kinds the speed models are trained on (`labels`, `demo`); patch and arc trials are for
# study.
MODEL_KINDS = tuple(name for name, kind in TRIAL_KINDS.items() if kind.for_models)
PRESETS = ("seed", "paper", "quick")


class GridError(ProblemError):
    """A bad grid file or preset: each line of `problems` is 'where: field: reason'."""


def _values(where: str, raw: Any, problems: list[str]) -> tuple[float, ...]:
    """Parses a list of numbers or {start, stop, step} (inclusive) into exact values."""
    if isinstance(raw, dict):
        return _range_values(where, raw, problems)
    if isinstance(raw, list) and raw:
        out = []
        for i, v in enumerate(raw):
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                problems.append(f"{where}[{i}]: {v!r} is not a finite number")
            else:
                out.append(exact(v))
        if len(set(out)) != len(out):
            problems.append(f"{where}: repeated values")
        return tuple(out)
    problems.append(f"{where}: expected a non-empty list or a {{start, stop, step}} range")
    return ()


def _range_values(where: str, raw: dict[str, Any], problems: list[str]) -> tuple[float, ...]:
    """Parses {start, stop, step} (inclusive) into exact values."""
    if set(raw) != {"start", "stop", "step"}:
        problems.append(f"{where}: a range needs exactly start, stop and step")
        return ()
    try:
        start, stop, step = (float(raw[k]) for k in ("start", "stop", "step"))
    except (TypeError, ValueError):
        problems.append(f"{where}: start, stop and step must be numbers")
        return ()
    if not (step > 0 and stop >= start) or not all(map(math.isfinite, (start, stop))):
        problems.append(f"{where}: need step > 0 and stop >= start")
        return ()
    n = math.floor((stop - start) / step + 1e-9) + 1
    # start + k * step, not repeated addition, so 0.1 * 3 stays 0.3 after rounding.
    return tuple(exact(start + k * step) for k in range(n))


def _fields(
    kind: TrialKind, raw: dict[str, Any], where: str, problems: list[str]
) -> dict[str, Any]:
    """Returns the grid's fields parsed from `raw` (swept lists and fixed positive numbers)."""
    fields = {f.name: f for f in dataclasses.fields(kind.grid)}
    problems += [f"{where}.{k}: unknown field" for k in raw if k not in fields]
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        if name not in raw:
            if f.default is dataclasses.MISSING:
                problems.append(f"{where}.{name}: missing")
            continue
        if str(f.type).startswith("tuple"):
            kwargs[name] = _values(f"{where}.{name}", raw[name], problems)
        else:
            v = raw[name]
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                problems.append(f"{where}.{name}: {v!r} is not a positive number")
            else:
                kwargs[name] = exact(v)
    return kwargs


def _range_problems(kind: TrialKind, kwargs: dict[str, Any], where: str) -> list[str]:
    """Returns a line for every grid value outside its kind's range, then the kind's checks."""
    problems = []
    for name, lo, hi in kind.ranges:
        vals = kwargs.get(name, ())
        for v in vals if isinstance(vals, tuple) else (vals,):
            if not lo <= v <= hi:
                problems.append(f"{where}.{name}: {v} is outside [{lo}, {hi}]")
    return problems + kind.check(where, kwargs)


def parse_grid(kind: str, raw: Any, source: str = "grid") -> Grid:
    """Builds the `kind` grid from its YAML mapping; raises GridError listing every problem."""
    if kind not in TRIAL_KINDS:
        raise GridError(f"{source}: kind: {kind!r} is not one of {', '.join(KINDS)}")
    if not isinstance(raw, dict):
        raise GridError(f"{source}: {kind}: expected a mapping")
    trial_kind, where = TRIAL_KINDS[kind], f"{source}: {kind}"
    problems: list[str] = []
    kwargs = _fields(trial_kind, raw, where, problems)
    problems += _range_problems(trial_kind, kwargs, where)
    if problems:
        raise GridError(problems)
    return trial_kind.grid(**kwargs)


def preset_path(name: str) -> Path:
    """Returns the packaged YAML file of preset `name`."""
    if name not in PRESETS:
        raise GridError(f"--preset: {name!r} is not one of {', '.join(PRESETS)}")
    return Path(str(importlib.resources.files("terrain_speed") / "configs" / f"{name}.yaml"))


def load_grid(kind: str, preset: str | None = None, path: Path | None = None) -> Grid:
    """Loads the `kind` grid from a preset name or a grid YAML file."""
    if (preset is None) == (path is None):
        raise GridError("give exactly one of --preset and --grid")
    file = preset_path(preset) if preset is not None else Path(path)  # type: ignore[arg-type]
    try:
        raw = yaml.safe_load(file.read_text())
    except FileNotFoundError:
        raise GridError(f"{file}: (file): no such file") from None
    except yaml.YAMLError as err:
        raise GridError(f"{file}: (file): not valid YAML: {err}") from None
    if not isinstance(raw, dict) or kind not in raw:
        raise GridError(f"{file}: {kind}: the file has no '{kind}' section")
    return parse_grid(kind, raw[kind], str(file))


def grid_dict(grid: Grid) -> dict[str, Any]:
    """Returns the grid as plain JSON data."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(grid).items()}
