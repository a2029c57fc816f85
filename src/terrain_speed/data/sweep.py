"""Data collection at scale: the paper's trial grids, executors, and a resumable Parquet store.

A sweep runs every trial of a grid (section V-B-1: 600 flat turns; V-C-1: 2880 ramps; plus
stopping distances for Table I) and writes one row per trial to `DIR/<kind>.parquet`.
Completed rows go to `DIR/.partial/<kind>/chunk-XXXX.parquet` as the sweep runs (each written
atomically), so a sweep killed at any moment resumes with the same command, redoing no
finished trial. Every trial is deterministic (MuJoCo is); results do not depend on the
executor or the number of workers.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.resources
import inspect
import itertools
import json
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import mujoco
import pyarrow as pa
import pyarrow.parquet as pq
import yaml

import terrain_speed
from terrain_speed.artifacts import ProblemError
from terrain_speed.sim.loop import LoopParams, RunResult
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.trials.setups import (
    ArcTrial,
    FlatTrial,
    PatchTrial,
    RampTrial,
    StoppingTrial,
    run_stopping_trial,
    run_trial,
)
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.vehicle.pursuit import PursuitParams

KINDS = ("flat", "ramp", "stopping", "patch", "arc")
# The kinds the speed models are trained on (`labels`, `demo`); patch and arc trials are for
# study.
MODEL_KINDS = ("flat", "ramp", "stopping")
PRESETS = ("seed", "paper", "quick")
# Sweeps record no per-tick traces: the outcome metrics do not depend on them.
SWEEP_LOOP = LoopParams(record_traces=False)
META_PREFIX = "terrain_speed."


class GridError(ProblemError):
    """A bad grid file or preset: each line of `problems` is 'where: field: reason'."""


class StoreError(ProblemError):
    """A sweep or label file that is missing, truncated, corrupt or from another sweep."""


# --- grids -------------------------------------------------------------------------------


def _exact(x: float) -> float:
    """Returns `x` rounded to 10 decimals, so grid values hash and compare stably."""
    return round(float(x), 10) + 0.0  # + 0.0 turns -0.0 into 0.0


def _product(grid: Any) -> list[dict[str, float]]:
    """Returns every combination of a grid's list fields, in field order (the first varies
    slowest), each with the grid's single-valued fields; `turn_deg` also gives `turn_rad`."""
    fields = [f.name for f in dataclasses.fields(grid)]
    lists = [n for n in fields if isinstance(getattr(grid, n), tuple)]
    fixed = {n: getattr(grid, n) for n in fields if n not in lists}
    out = []
    for values in itertools.product(*(getattr(grid, n) for n in lists)):
        row = dict(zip(lists, values, strict=True))
        if "turn_deg" in row:
            row = {"turn_rad": _exact(math.radians(row["turn_deg"])), **row}
        out.append({**row, **fixed})
    return out


@dataclasses.dataclass(frozen=True)
class FlatGrid:
    """Flat-turn trials (section V-B-1): every turn x mu x speed, all run at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, then mu, then speed)."""
        return _product(self)


@dataclasses.dataclass(frozen=True)
class RampGrid:
    """Ramp trials (section V-C-1): every length x signed angle x mu x speed."""

    length_m: tuple[float, ...]
    angle_rad: tuple[float, ...]
    mu: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 1.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (length, angle, mu, speed)."""
        return _product(self)


@dataclasses.dataclass(frozen=True)
class PatchGrid:
    """Patch trials (`trials.PatchTrial`): every turn x patch mu x floor mu x patch size x
    speed, all run at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    floor_mu: tuple[float, ...]
    patch_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, mu, floor mu, patch, speed)."""
        return _product(self)


@dataclasses.dataclass(frozen=True)
class ArcGrid:
    """Arc trials (`trials.ArcTrial`): every turn x mu x radius x speed, at one delta."""

    turn_deg: tuple[float, ...]
    mu: tuple[float, ...]
    radius_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    delta_m: float = 4.0

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (turn, mu, radius, speed)."""
        return _product(self)


@dataclasses.dataclass(frozen=True)
class StoppingGrid:
    """Stopping trials (Table I): brake from `speed_mps` on each mu."""

    mu: tuple[float, ...]
    speed_mps: float = 2.0
    max_time_s: float = 60.0  # a run still rolling after this is recorded as not stopped

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order (mu)."""
        return [{"mu": m, "speed_mps": self.speed_mps} for m in self.mu]


Grid = FlatGrid | RampGrid | StoppingGrid | PatchGrid | ArcGrid
_GRID_TYPES: dict[str, type[Grid]] = {
    "flat": FlatGrid,
    "ramp": RampGrid,
    "stopping": StoppingGrid,
    "patch": PatchGrid,
    "arc": ArcGrid,
}
# Inputs that identify a trial (the resume key) and lead its row, per kind.
INPUT_COLUMNS = {
    "flat": ("turn_rad", "turn_deg", "mu", "speed_mps", "delta_m"),
    "ramp": ("length_m", "angle_rad", "mu", "speed_mps", "delta_m"),
    "stopping": ("mu", "speed_mps"),
    "patch": ("turn_rad", "turn_deg", "mu", "floor_mu", "patch_m", "speed_mps", "delta_m"),
    "arc": ("turn_rad", "turn_deg", "mu", "radius_m", "speed_mps", "delta_m"),
}


def _values(where: str, raw: Any, problems: list[str]) -> tuple[float, ...]:
    """Parses a list of numbers or {start, stop, step} (inclusive) into exact values."""
    if isinstance(raw, dict):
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
        return tuple(_exact(start + k * step) for k in range(n))
    if isinstance(raw, list) and raw:
        out = []
        for i, v in enumerate(raw):
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                problems.append(f"{where}[{i}]: {v!r} is not a finite number")
            else:
                out.append(_exact(v))
        if len(set(out)) != len(out):
            problems.append(f"{where}: repeated values")
        return tuple(out)
    problems.append(f"{where}: expected a non-empty list or a {{start, stop, step}} range")
    return ()


def parse_grid(kind: str, raw: Any, source: str = "grid") -> Grid:
    """Builds the `kind` grid from its YAML mapping; raises GridError listing every problem."""
    if kind not in KINDS:
        raise GridError(f"{source}: kind: {kind!r} is not one of {', '.join(KINDS)}")
    if not isinstance(raw, dict):
        raise GridError(f"{source}: {kind}: expected a mapping")
    cls = _GRID_TYPES[kind]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    problems = [f"{source}: {kind}.{k}: unknown field" for k in raw if k not in fields]
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        where = f"{source}: {kind}.{name}"
        if name not in raw:
            if f.default is dataclasses.MISSING:
                problems.append(f"{where}: missing")
            continue
        if str(f.type).startswith("tuple"):
            kwargs[name] = _values(where, raw[name], problems)
        else:
            v = raw[name]
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                problems.append(f"{where}: {v!r} is not a positive number")
            else:
                kwargs[name] = _exact(v)
    ranges = {
        "mu": (1e-3, 1.5),
        "floor_mu": (1e-3, 1.5),
        "patch_m": (0.05, 20.0),
        "radius_m": (0.0, 50.0),
        "speed_mps": (0.01, VehicleParams().top_speed_mps),
    }
    for name, (lo, hi) in ranges.items():
        vals = kwargs.get(name, ())
        for v in vals if isinstance(vals, tuple) else (vals,):
            if not lo <= v <= hi:
                problems.append(f"{source}: {kind}.{name}: {v} is outside [{lo}, {hi}]")
    for v in kwargs.get("turn_deg", ()):
        if not 0.0 <= v <= 179.0:
            problems.append(f"{source}: {kind}.turn_deg: {v} is outside [0, 179]")
    for v in kwargs.get("angle_rad", ()):
        if v == 0.0 or abs(v) > 1.0:
            problems.append(f"{source}: ramp.angle_rad: {v} must be nonzero and within +-1")
    if problems:
        raise GridError(problems)
    return cls(**kwargs)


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


def _canonical(obj: Any) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()


def _trial_defaults(kind: str) -> dict[str, Any]:
    """Returns the trial set-up's fixed settings (leg lengths, thresholds) for provenance."""
    cls = {
        "flat": FlatTrial,
        "ramp": RampTrial,
        "stopping": StoppingTrial,
        "patch": PatchTrial,
        "arc": ArcTrial,
    }[kind]
    out: dict[str, Any] = {
        f.name: f.default for f in dataclasses.fields(cls) if f.default is not dataclasses.MISSING
    }
    if kind == "stopping":
        sig = inspect.signature(run_stopping_trial)
        out["run_stopping_trial"] = {
            k: p.default for k, p in sig.parameters.items() if p.default is not p.empty
        }
    return out


def provenance(kind: str, grid: Grid) -> dict[str, Any]:
    """Returns everything that decides a sweep's outcomes (hashed by `provenance_hash`)."""
    vehicle = VehicleParams()
    return {
        "kind": kind,
        "grid": grid_dict(grid),
        "vehicle": dataclasses.asdict(vehicle),
        "vehicle_hash": vehicle.hash(),
        "physics": dataclasses.asdict(PhysicsParams()),
        "loop": dataclasses.asdict(SWEEP_LOOP),
        "pursuit": dataclasses.asdict(PursuitParams()),
        "trial_defaults": _trial_defaults(kind),
        "mujoco_version": mujoco.__version__,
    }


def provenance_hash(kind: str, grid: Grid) -> str:
    """Returns a stable hash of the grid and every setting that decides the outcomes."""
    return hashlib.sha256(_canonical(provenance(kind, grid))).hexdigest()[:16]


def trial_key(kind: str, inputs: dict[str, Any]) -> tuple[float, ...]:
    """Returns the inputs that identify a trial (resume key)."""
    return tuple(float(inputs[c]) for c in INPUT_COLUMNS[kind])


def trial_seed(kind: str, inputs: dict[str, Any]) -> int:
    """Returns a per-trial seed derived from the trial's inputs (provenance; MuJoCo is
    deterministic, so no trial draws random numbers today)."""
    digest = hashlib.sha256(_canonical([kind, list(trial_key(kind, inputs))])).digest()
    return int.from_bytes(digest[:4], "big")


# --- one trial ---------------------------------------------------------------------------


def _error_metrics() -> dict[str, Any]:
    """Returns the metric columns of a trial that raised (same keys as RunResult.metrics)."""
    return RunResult(
        reached_goal=False,
        max_deviation_m=math.nan,
        deviation_violation=False,
        flipped=False,
        stalled=False,
        wall_contact=False,
        timed_out=False,
        halted=False,
        time_s=0.0,
        sim_steps=0,
        timestep_s=PhysicsParams().timestep_s,
        wall_time_s=0.0,
        deviation_m=math.nan,
        path_taken="",
        replans=0,
        abort_reason="error",
    ).metrics()


def run_one(kind: str, inputs: dict[str, Any], grid: Grid) -> dict[str, Any]:
    """Runs one trial and returns its row; a trial that raises becomes an error row."""
    row: dict[str, Any] = dict(inputs)
    if kind != "stopping":
        row["seed"] = trial_seed(kind, inputs)
    t0 = time.perf_counter()
    try:
        if kind == "flat":
            t = FlatTrial(inputs["turn_rad"], inputs["mu"], inputs["speed_mps"], inputs["delta_m"])
            row.update(run_trial(t, loop=SWEEP_LOOP).metrics())
        elif kind == "patch":
            q = PatchTrial(
                inputs["turn_rad"],
                inputs["mu"],
                inputs["floor_mu"],
                inputs["patch_m"],
                inputs["speed_mps"],
                inputs["delta_m"],
            )
            row.update(run_trial(q, loop=SWEEP_LOOP).metrics())
        elif kind == "arc":
            a = ArcTrial(
                inputs["turn_rad"],
                inputs["mu"],
                inputs["radius_m"],
                inputs["speed_mps"],
                inputs["delta_m"],
            )
            row.update(run_trial(a, loop=SWEEP_LOOP).metrics())
        elif kind == "ramp":
            r = RampTrial(
                inputs["length_m"],
                inputs["angle_rad"],
                inputs["mu"],
                inputs["speed_mps"],
                inputs["delta_m"],
            )
            row.update(run_trial(r, loop=SWEEP_LOOP).metrics())
        else:
            assert isinstance(grid, StoppingGrid)
            s = run_stopping_trial(
                StoppingTrial(inputs["mu"], inputs["speed_mps"]), max_time_s=grid.max_time_s
            )
            row.update(
                stopping_distance_m=s.stopping_distance_m,
                stopping_time_s=s.stopping_time_s,
                stopped=s.stopped,
                sim_steps=s.sim_steps,
                wall_time_s=s.wall_time_s,
            )
        row["error"] = ""
    except Exception as err:  # a trial that raises must not end the sweep
        if kind == "stopping":
            row.update(
                stopping_distance_m=math.nan,
                stopping_time_s=math.nan,
                stopped=False,
                sim_steps=0,
            )
        else:
            row.update(_error_metrics())
        row["wall_time_s"] = time.perf_counter() - t0
        row["error"] = f"{type(err).__name__}: {err}"[:2000] or type(err).__name__
    return row


def _run_batch(kind: str, batch: list[dict[str, Any]], grid: Grid) -> list[dict[str, Any]]:
    return [run_one(kind, inputs, grid) for inputs in batch]


def _column_types(kind: str) -> pa.Schema:
    """Returns the Arrow schema of a sweep table (fixed, so error rows and chunks agree)."""
    floats = {
        "turn_rad",
        "turn_deg",
        "mu",
        "floor_mu",
        "patch_m",
        "radius_m",
        "speed_mps",
        "delta_m",
        "length_m",
        "angle_rad",
    }
    if kind == "stopping":
        cols: list[tuple[str, pa.DataType]] = [
            ("mu", pa.float64()),
            ("speed_mps", pa.float64()),
            ("stopping_distance_m", pa.float64()),
            ("stopping_time_s", pa.float64()),
            ("stopped", pa.bool_()),
            ("sim_steps", pa.int64()),
            ("wall_time_s", pa.float64()),
            ("error", pa.string()),
        ]
        return pa.schema(cols)
    cols = [(c, pa.float64()) for c in INPUT_COLUMNS[kind] if c in floats]
    cols.append(("seed", pa.int64()))
    for key, value in _error_metrics().items():
        if isinstance(value, bool):
            cols.append((key, pa.bool_()))
        elif isinstance(value, int):
            cols.append((key, pa.int64()))
        elif isinstance(value, float):
            cols.append((key, pa.float64()))
        else:
            cols.append((key, pa.string()))
    cols.append(("error", pa.string()))
    return pa.schema(cols)


# --- the store: atomic Parquet with a checksum ---------------------------------------------


def _table_digest(table: pa.Table, meta: dict[str, str]) -> str:
    """Returns sha256 over the rows (canonical JSON) and the metadata, checksum excluded."""
    h = hashlib.sha256()
    h.update(_canonical({k: v for k, v in sorted(meta.items()) if k != "sha256"}))
    h.update(_canonical(table.schema.names))
    for row in table.to_pylist():
        h.update(_canonical([row[c] for c in table.schema.names]))
    return h.hexdigest()


def write_table(path: Path, table: pa.Table, meta: dict[str, Any]) -> None:
    """Writes `table` atomically with `meta` (JSON-encoded) and a sha256 in its metadata."""
    str_meta = {
        k: v if isinstance(v, str) else json.dumps(v, sort_keys=True) for k, v in meta.items()
    }
    str_meta["sha256"] = _table_digest(table, str_meta)
    table = table.replace_schema_metadata({META_PREFIX + k: v for k, v in str_meta.items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_table(path: Path) -> tuple[pa.Table, dict[str, str]]:
    """Reads a table written by `write_table`, verifying its checksum; returns (table, meta)."""
    path = Path(path)
    if not path.exists():
        raise StoreError(f"{path}: (file): no such file")
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as err:
        raise StoreError(f"{path}: (file): unreadable or truncated Parquet: {err}") from None
    raw = table.schema.metadata or {}
    meta = {
        k.decode()[len(META_PREFIX) :]: v.decode()
        for k, v in raw.items()
        if k.decode().startswith(META_PREFIX)
    }
    if "sha256" not in meta:
        raise StoreError(f"{path}: (metadata): no sha256 checksum; not written by terrain-speed")
    table = table.replace_schema_metadata(None)
    if _table_digest(table, meta) != meta["sha256"]:
        raise StoreError(f"{path}: (file): checksum mismatch; the file is corrupt")
    return table, meta


def load_sweep(directory: Path, kind: str) -> tuple[pa.Table, dict[str, Any]]:
    """Reads `DIR/<kind>.parquet` (verified); returns (table, metadata with JSON decoded)."""
    table, meta = read_table(Path(directory) / f"{kind}.parquet")
    decoded: dict[str, Any] = {}
    for k, v in meta.items():
        try:
            decoded[k] = json.loads(v)
        except json.JSONDecodeError:
            decoded[k] = v
    return table, decoded


# --- running a sweep ---------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SweepSettings:
    """How a sweep runs (none of these change its results)."""

    workers: int = max(1, os.cpu_count() or 1)
    executor: str = "local"  # "local" (process pool) or "ray"
    ray_address: str | None = None  # None: start a local Ray instance
    chunk_trials: int = 200  # write a chunk after this many new rows ...
    chunk_interval_s: float = 10.0  # ... or after this long, whichever comes first
    batch_trials: int = 4  # trials per task handed to a worker
    progress: bool | None = None  # None: a progress bar when stderr is a terminal


@dataclasses.dataclass
class SweepSummary:
    """What a sweep did."""

    kind: str
    path: Path
    provenance_hash: str
    trials: int  # in the grid
    ran: int  # run by this invocation
    skipped: int  # already done (resumed from chunks, or the final file was up to date)
    failures: dict[str, int]  # by kind, over the whole table
    wall_time_s: float
    sim_time_s: float  # simulated seconds of the trials run now
    interrupted: bool = False

    @property
    def trials_per_s(self) -> float:
        """Returns trials run now per wall second."""
        return self.ran / self.wall_time_s if self.wall_time_s > 0 else 0.0

    @property
    def sim_speedup(self) -> float:
        """Returns simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else 0.0


def failure_counts(kind: str, rows: Iterable[dict[str, Any]]) -> dict[str, int]:
    """Counts failed trials by cause (a trial counts once, under its first cause)."""
    if kind == "stopping":
        counts = {"not_stopped": 0, "error": 0}
        for r in rows:
            if r["error"]:
                counts["error"] += 1
            elif not r["stopped"]:
                counts["not_stopped"] += 1
        return counts
    counts = {k: 0 for k in ("flipped", "stalled", "deviation", "wall", "timeout", "error")}
    for r in rows:
        if r["error"]:
            counts["error"] += 1
        elif r["success"]:
            continue
        elif r["flipped"]:
            counts["flipped"] += 1
        elif r["stalled"]:
            counts["stalled"] += 1
        elif r["wall_contact"]:
            counts["wall"] += 1
        elif r["timed_out"]:
            counts["timeout"] += 1
        else:  # deviation beyond delta, or aborted for it
            counts["deviation"] += 1
    return counts


class _Chunks:
    """The resumable part of a sweep: completed rows in DIR/.partial/<kind>/chunk-*.parquet."""

    def __init__(self, directory: Path, kind: str, meta: dict[str, Any], schema: pa.Schema):
        self.dir = directory / ".partial" / kind
        self.kind, self.meta, self.schema = kind, meta, schema
        self.pending: list[dict[str, Any]] = []
        self.last_flush = time.monotonic()

    def load(self) -> list[dict[str, Any]]:
        """Returns the rows of every completed chunk of this same sweep."""
        rows: list[dict[str, Any]] = []
        if not self.dir.exists():
            return rows
        for tmp in self.dir.glob(".*.tmp"):  # a write cut short: its rows were never counted
            tmp.unlink(missing_ok=True)
        for chunk in sorted(self.dir.glob("chunk-*.parquet")):
            table, meta = read_table(chunk)
            if meta.get("provenance_hash") != self.meta["provenance_hash"]:
                raise StoreError(
                    f"{self.dir}: (partial sweep): from a different grid or settings "
                    f"(provenance {meta.get('provenance_hash')} != "
                    f"{self.meta['provenance_hash']}); delete it or use another --out"
                )
            rows.extend(table.to_pylist())
        return rows

    def add(self, rows: list[dict[str, Any]], settings: SweepSettings) -> None:
        """Buffers rows and writes a chunk when enough rows or time have accumulated."""
        self.pending.extend(rows)
        due = time.monotonic() - self.last_flush >= settings.chunk_interval_s
        if len(self.pending) >= settings.chunk_trials or (due and self.pending):
            self.flush()

    def flush(self) -> None:
        """Writes the buffered rows as one chunk (atomically)."""
        self.last_flush = time.monotonic()
        if not self.pending:
            return
        existing = sorted(self.dir.glob("chunk-*.parquet"))
        index = int(existing[-1].stem.split("-")[1]) + 1 if existing else 0
        table = pa.Table.from_pylist(self.pending, schema=self.schema)
        write_table(self.dir / f"chunk-{index:04d}.parquet", table, self.meta)
        self.pending = []

    def clean(self) -> None:
        """Removes the partial state once the final table is written."""
        for f in self.dir.glob("*"):
            f.unlink(missing_ok=True)
        self.dir.rmdir()
        with_parent = self.dir.parent
        if with_parent.exists() and not any(with_parent.iterdir()):
            with_parent.rmdir()


def _batches(todo: Sequence[dict[str, Any]], size: int) -> list[list[dict[str, Any]]]:
    return [list(todo[i : i + size]) for i in range(0, len(todo), size)]


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which saves the completed rows and stops them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_results(
    kind: str, todo: Sequence[dict[str, Any]], grid: Grid, settings: SweepSettings
) -> Iterator[list[dict[str, Any]]]:
    """Yields rows batch by batch from a local process pool (or in-process for 1 worker)."""
    if settings.workers <= 1:
        for inputs in todo:
            yield [run_one(kind, inputs, grid)]
        return
    import multiprocessing

    # spawn: a fresh interpreter per worker, no MuJoCo state inherited through fork.
    ctx = multiprocessing.get_context("spawn")
    pool = ctx.Pool(settings.workers, initializer=_ignore_sigint)
    try:
        args = [(kind, b, grid) for b in _batches(todo, settings.batch_trials)]
        yield from pool.imap_unordered(_star_batch, args)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def _star_batch(args: tuple[str, list[dict[str, Any]], Grid]) -> list[dict[str, Any]]:
    return _run_batch(*args)


def _ray_results(
    kind: str, todo: Sequence[dict[str, Any]], grid: Grid, settings: SweepSettings
) -> Iterator[list[dict[str, Any]]]:
    """Yields rows batch by batch from Ray tasks (a local instance or a cluster)."""
    import ray  # optional extra: terrain-speed[ray]

    if settings.ray_address:
        ray.init(address=settings.ray_address, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(num_cpus=settings.workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(_run_batch)
        grid_ref = ray.put(grid)
        pending = [remote.remote(kind, b, grid_ref) for b in _batches(todo, settings.batch_trials)]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield ray.get(ref)
    finally:
        ray.shutdown()


def _progress(total: int, done: int, enabled: bool) -> Any:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[failed]} failed"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
    )
    return progress


def run_sweep(
    kind: str,
    grid: Grid,
    out_dir: Path,
    settings: SweepSettings | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> SweepSummary:
    """Runs every trial of `grid` not done yet and writes `out_dir/<kind>.parquet`.

    `on_start(todo, skipped)` is called once the resumable state is loaded. On Ctrl-C the
    completed rows are saved and the summary comes back with `interrupted` set.
    """
    settings = settings or SweepSettings()
    if settings.executor not in ("local", "ray"):
        raise GridError(f"--executor: {settings.executor!r} is not one of local, ray")
    if settings.workers < 1:
        raise GridError(f"--workers: {settings.workers} must be at least 1")
    out_dir = Path(out_dir)
    final = out_dir / f"{kind}.parquet"
    prov = provenance(kind, grid)
    phash = provenance_hash(kind, grid)
    meta: dict[str, Any] = {
        "kind": kind,
        "grid": grid_dict(grid),
        "vehicle_params": prov["vehicle"],
        "vehicle_hash": prov["vehicle_hash"],
        "provenance": prov,
        "provenance_hash": phash,
        "package_version": terrain_speed.__version__,
        "mujoco_version": mujoco.__version__,
    }
    schema = _column_types(kind)
    all_inputs = grid.trials()
    order = {trial_key(kind, t): i for i, t in enumerate(all_inputs)}
    t_start = time.perf_counter()

    if final.exists():
        try:
            table, old = read_table(final)
        except StoreError:
            old = {}
        if old.get("provenance_hash") == phash:
            rows = table.to_pylist()
            if on_start:
                on_start(0, len(rows))
            return SweepSummary(
                kind, final, phash, len(all_inputs), 0, len(rows),
                failure_counts(kind, rows), time.perf_counter() - t_start, 0.0,
            )  # fmt: skip

    chunks = _Chunks(out_dir, kind, meta, schema)
    done_rows = {trial_key(kind, r): r for r in chunks.load()}
    done_rows = {k: r for k, r in done_rows.items() if k in order}
    todo = [t for t in all_inputs if trial_key(kind, t) not in done_rows]
    skipped = len(done_rows)
    if on_start:
        on_start(len(todo), skipped)
    results = (_ray_results if settings.executor == "ray" else _local_results)(
        kind, todo, grid, settings
    )
    enabled = sys.stderr.isatty() if settings.progress is None else settings.progress
    new_rows: list[dict[str, Any]] = []
    interrupted = False
    t_run = time.perf_counter()
    with _progress(len(all_inputs), skipped, enabled) as bar:
        task = bar.add_task(kind, total=len(all_inputs), completed=skipped, failed=0)
        failed = 0
        try:
            for rows in results:
                new_rows.extend(rows)
                chunks.add(rows, settings)
                failed += sum(
                    1 for r in rows if r["error"] or not r.get("success", r.get("stopped"))
                )
                bar.update(task, advance=len(rows), failed=failed)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            close = getattr(results, "close", None)
            if close is not None:
                close()  # stops the pool or Ray before the last chunk is saved
            chunks.flush()
    wall = time.perf_counter() - t_run
    sim_key = "stopping_time_s" if kind == "stopping" else "time_s"
    sim_time = sum(float(r[sim_key]) for r in new_rows if r[sim_key] == r[sim_key])
    for r in new_rows:
        done_rows[trial_key(kind, r)] = r
    if not interrupted:
        missing = len(all_inputs) - len(done_rows)
        if missing:  # cannot happen unless an executor dropped results; never write a gap
            raise StoreError(f"{out_dir}: {kind}: {missing} trials missing after the sweep")
        rows_sorted = sorted(done_rows.values(), key=lambda r: order[trial_key(kind, r)])
        meta["summary"] = {
            "ran": len(new_rows),
            "skipped": skipped,
            "wall_time_s": round(wall, 3),
            "workers": settings.workers,
            "executor": settings.executor,
        }
        write_table(final, pa.Table.from_pylist(rows_sorted, schema=schema), meta)
        chunks.clean()
    return SweepSummary(
        kind=kind,
        path=final,
        provenance_hash=phash,
        trials=len(all_inputs),
        ran=len(new_rows),
        skipped=skipped,
        failures=failure_counts(kind, done_rows.values()),
        wall_time_s=wall,
        sim_time_s=sim_time,
        interrupted=interrupted,
    )
