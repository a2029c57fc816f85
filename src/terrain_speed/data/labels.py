"""Training labels from the sweeps: delta post-processing, ramp speed bands, look-ahead table.

- Flat (section V-B-1): every flat run is judged against each delta in `DELTAS_M` (a run
  records its maximum deviation, so one run at delta = 4 m can be judged at any smaller delta)
  and the maximum safe speed of each (turn, mu, delta) is the largest tested speed such that it
  and every slower tested speed succeed.
- Ramp (section V-C-3): per (length, angle, mu), traversable at any tested speed, and the ends
  of the longest contiguous run of successful speeds (ties to the faster run): the minimum
  safe speed matters uphill, the maximum downhill. Beyond the paper, a speed counts as safe
  on a grid descent only if it also succeeded on the next longer and the next steeper grid
  descent (same mu; see `ramp_labels`), so a label holds for the descents between it and its
  harder neighbours, where the planner's ramps lie.
- Descent fast bands (ours): per grid descent, the lowest tested speed from which it and its
  harder neighbours were crossed at every faster tested speed (`descent_band_labels`).
- Look-ahead (section V-B-3, Table I): from stopping distances at top speed.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from terrain_speed.artifacts import write_atomic
from terrain_speed.data.store import StoreError, load_sweep, write_table

# Section V-B-1 judges the runs at 0.5 ... 4 m. Below that (beyond the paper): walls at delta
# leave the body's centre delta - 0.31 m (PlannerParams.wall_clearance_m), and random courses
# put walls as close as 0.6 m, so the centre's allowed deviation goes down to 0.29 m. Without
# labels there the planner could only treat such a corridor as out of domain and crawl
# everywhere, straights included. Pure pursuit cuts a 90-degree corner by ~0.43 m even at
# 0.2 m/s, so many turns have no safe speed at 0.25-0.4 m (label 0.0, see `max_safe_speed`).
# Course files allow any delta > 0, and the planner floors the centre's allowance at 0.05 m:
# 0.05-0.2 m say which bends are feasible there at all (at 0.1 m only up to 15 degrees, at
# 0.05 m only a straight); they train `flat_feasible`, not the flat speed network
# (`FLAT_SPEED_MIN_DELTA_M`), which would learn nothing there but its floor.
DELTAS_M = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0)
FLAT_SPEED_MIN_DELTA_M = 0.25
# Table I of the paper: (mu_min, mu_max, look-ahead); mu_max None is unbounded.
PAPER_TABLE_I = ((0.2, None, 2.5), (0.04, 0.2, 5.0), (0.009, 0.04, 10.0), (0.0, 0.009, 15.0))
LOOKAHEAD_ROUND_M = 0.5
ARC_LABELS = "arc_labels.parquet"
CRAWL_LABELS = "crawl_labels.parquet"  # the crawl trials', labelled as the arc trials are
DESCENT_BAND_LABELS = "descent_band_labels.parquet"
LOOKAHEAD_RULE = (
    "look-ahead of a mu bin = stopping distance from top speed at the bin's lowest mu "
    "(log-log interpolation between measured mus; the open lowest bin uses the lowest "
    "measured mu), rounded up to 0.5 m"
)


def flat_success(row: dict[str, Any], delta_m: float) -> bool:
    """Returns the verdict of a flat run judged at `delta_m` (the team's data contract)."""
    return bool(
        row["reached_goal"]
        and not row["flipped"]
        and not row["stalled"]
        and not row["wall_contact"]
        and row["max_deviation_m"] <= delta_m
    )


def max_safe_speed(speeds_mps: Sequence[float], ok: Sequence[bool]) -> float:
    """Returns the largest speed such that it and every slower speed succeed (0.0 if none)."""
    best = 0.0
    for v, good in sorted(zip(speeds_mps, ok, strict=True)):
        if not good:
            break
        best = v
    return best


def safe_band(speeds_mps: Sequence[float], ok: Sequence[bool]) -> tuple[float, float] | None:
    """Returns (min, max) of the longest contiguous run of successes, ties to the faster."""
    best: tuple[int, float, float] | None = None  # (length, lo, hi)
    run: list[float] = []
    for v, good in [*sorted(zip(speeds_mps, ok, strict=True)), (math.inf, False)]:
        if good:
            run.append(v)
            continue
        if run and (best is None or len(run) >= best[0]):  # >=: a later run is faster
            best = (len(run), run[0], run[-1])
        run = []
    return None if best is None else (best[1], best[2])


def flat_labels(rows: Sequence[dict[str, Any]], deltas_m: Sequence[float] = DELTAS_M) -> pa.Table:
    """Returns max safe speed per (turn, mu, delta) for every delta up to the runs' own."""
    groups: dict[tuple[float, float], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["turn_rad"], r["mu"])].append(r)
    out = []
    for (turn, mu), rs in sorted(groups.items()):
        run_delta = min(r["delta_m"] for r in rs)
        speeds = [r["speed_mps"] for r in rs]
        for d in deltas_m:
            if d > run_delta + 1e-9:  # a run aborted past its own delta says nothing beyond
                continue
            ok = [flat_success(r, d) for r in rs]
            out.append(
                {
                    "turn_rad": turn,
                    "mu": mu,
                    "delta_m": d,
                    "max_safe_speed_mps": max_safe_speed(speeds, ok),
                    "n_speeds": len(rs),
                }
            )
    schema = pa.schema(
        [
            ("turn_rad", pa.float64()),
            ("mu", pa.float64()),
            ("delta_m", pa.float64()),
            ("max_safe_speed_mps", pa.float64()),
            ("n_speeds", pa.int64()),
        ]
    )
    return pa.Table.from_pylist(out, schema=schema)


def _harder_neighbours(
    cells: set[tuple[float, float, float]], length: float, angle: float, mu: float
) -> list[tuple[float, float, float]]:
    """Returns the grid ramps one step longer, one steeper, and both (those in `cells`)."""
    longer = sorted(c[0] for c in cells if c[0] > length and c[1] == angle and c[2] == mu)
    steeper = sorted(
        abs(c[1])
        for c in cells
        if c[0] == length and c[2] == mu and c[1] * angle > 0 and abs(c[1]) > abs(angle)
    )
    lengths = [length] + longer[:1]
    angles = [angle] + [math.copysign(a, angle) for a in steeper[:1]]
    return [(ln, a, mu) for ln in lengths for a in angles if (ln, a, mu) in cells]


def ramp_labels(rows: Sequence[dict[str, Any]], robust: bool = True) -> pa.Table:
    """Returns traversability and the safe speed band per (length, angle, mu).

    With `robust` (the default) a speed is safe on a grid descent only if it succeeded there
    and on its harder neighbours: the next longer length, the next steeper angle and both,
    at the same mu, where the grid has them. The networks are asked about ramps between grid
    points, and descents past about 0.6 rad are chaotic in the trials: 0.5 m at -0.8 rad on
    mu 1 crossed at 0.1 and 1.4-2.0 m/s and flipped in between, 1 m at -0.8 rad flipped at
    all but 2.0 m/s; labels from single cells let the planner take four steep descents of
    random courses at "safe" speeds and flip on them. A speed that also holds one grid step
    harder holds on the descents in between, as far as the grid can tell. Climbs keep their
    own cell's band: their failures are ordered (stalls below a speed that grows with length
    and angle, flips above one), and the same rule there refused climbs sitting on a grid
    point whose steeper neighbour is past the traversable edge (random courses: 4 of 5
    climbs it newly refused had been crossed safely).

    A climb's band is the longest run of safe speeds (`safe_band`): the planner holds a climb
    between its minimum and maximum. A descent's is the run up from the slowest tested speed
    (`max_safe_speed`), since the planner takes its bound as a maximum and any slower speed
    as safe. Descents flip at middle speeds and cross slow and fast: 0.5 m at -0.7 rad on
    mu 0.5 crossed at 0.1-0.6 and 1.4-2.0 m/s; its robust band was 2.0-2.0, the network's
    maximum 1.03 m/s, and the vehicle, let down it at up to that, flipped.
    """
    groups: dict[tuple[float, float, float], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["length_m"], r["angle_rad"], r["mu"])].append(r)
    ok_at = {cell: {r["speed_mps"]: bool(r["success"]) for r in rs} for cell, rs in groups.items()}
    cells = set(groups)
    out = []
    for (length, angle, mu), rs in sorted(groups.items()):
        speeds = [r["speed_mps"] for r in rs]
        near = (
            _harder_neighbours(cells, length, angle, mu)
            if robust and angle < 0
            else [(length, angle, mu)]
        )
        ok = [
            all(ok_at[c].get(v, True) for c in near) and ok_at[(length, angle, mu)][v]
            for v in speeds
        ]
        band = _ramp_band(speeds, ok, descent=angle < 0)
        out.append(
            {
                "length_m": length,
                "angle_rad": angle,
                "mu": mu,
                "traversable": band is not None,
                "min_safe_speed_mps": math.nan if band is None else band[0],
                "max_safe_speed_mps": math.nan if band is None else band[1],
                "n_speeds": len(rs),
            }
        )
    return pa.Table.from_pylist(out, schema=RAMP_LABEL_SCHEMA)


RAMP_LABEL_SCHEMA = pa.schema(
    [
        ("length_m", pa.float64()),
        ("angle_rad", pa.float64()),
        ("mu", pa.float64()),
        ("traversable", pa.bool_()),
        ("min_safe_speed_mps", pa.float64()),
        ("max_safe_speed_mps", pa.float64()),
        ("n_speeds", pa.int64()),
    ]
)


def descent_band_labels(rows: Sequence[dict[str, Any]]) -> pa.Table:
    """Returns per grid descent (length, angle < 0, mu) the lowest tested speed from which
    every faster tested speed crossed it and its harder neighbours (as `ramp_labels` judges
    a descent; nan where the fastest tested speed failed on one of them).

    Short steep descents flip at middle speeds and are crossed slow and fast (0.5 m at
    -0.8 rad on mu 0.5: 0.1-0.4 and 1.5-2.0 m/s): the vehicle leaves the crest fast enough to
    land past the slope. `ramp_labels` keeps only the slow run; this is the fast one."""
    groups: dict[tuple[float, float, float], dict[float, bool]] = defaultdict(dict)
    for r in rows:
        if r["angle_rad"] < 0:
            groups[(r["length_m"], r["angle_rad"], r["mu"])][r["speed_mps"]] = bool(r["success"])
    cells = set(groups)
    out = []
    for (length, angle, mu), ok_at in sorted(groups.items()):
        near = _harder_neighbours(cells, length, angle, mu)
        lowest = math.nan
        for v in sorted(ok_at, reverse=True):
            if not all(groups[c].get(v, True) for c in near):
                break
            lowest = v
        out.append({"length_m": length, "angle_rad": angle, "mu": mu,
                    "fast_min_speed_mps": lowest, "n_speeds": len(ok_at)})  # fmt: skip
    schema = pa.schema(
        [(c, pa.float64()) for c in ("length_m", "angle_rad", "mu", "fast_min_speed_mps")]
        + [("n_speeds", pa.int64())]
    )
    return pa.Table.from_pylist(out, schema=schema)


def _ramp_band(
    speeds: Sequence[float], ok: Sequence[bool], descent: bool
) -> tuple[float, float] | None:
    """Returns a ramp cell's safe band (None: no speed is safe), see `ramp_labels`."""
    if descent:
        # A descent's bound is a maximum: every slower speed must be safe too.
        hi = max_safe_speed(speeds, ok)
        return (min(speeds), hi) if hi > 0.0 else None
    return safe_band(speeds, ok)


def stopping_distance_at(stopping: Sequence[tuple[float, float]], mu: float) -> float:
    """Returns the stopping distance at `mu`, log-log interpolated (clamped at the ends)."""
    pts = sorted((m, d) for m, d in stopping)
    log_mu = np.log([m for m, _ in pts])
    log_d = np.log([max(d, 1e-6) for _, d in pts])
    return float(np.exp(np.interp(math.log(mu), log_mu, log_d)))


def lookahead_table(stopping_rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Returns the look-ahead table by the paper's Table I bins, from measured distances."""
    good = [r for r in stopping_rows if not r["error"] and r["stopping_distance_m"] > 0]
    if not good:
        raise StoreError("stopping sweep: no usable stopping trial (all failed)")
    stopping = sorted((float(r["mu"]), float(r["stopping_distance_m"])) for r in good)
    lowest = stopping[0][0]
    bins = []
    for lo, hi, paper in PAPER_TABLE_I:
        at_mu = lo if lo > 0 else lowest
        dist = stopping_distance_at(stopping, at_mu)
        bins.append(
            {
                "mu_min": lo,
                "mu_max": hi,
                "lookahead_m": math.ceil(dist / LOOKAHEAD_ROUND_M - 1e-9) * LOOKAHEAD_ROUND_M,
                "paper_lookahead_m": paper,
                "at_mu": at_mu,
                "stopping_distance_m": round(dist, 4),
            }
        )
    not_stopped = sorted(float(r["mu"]) for r in good if not r["stopped"])
    return {
        "rule": LOOKAHEAD_RULE,
        "speed_mps": float(good[0]["speed_mps"]),
        "bins": bins,
        "stopping": [[m, round(d, 4)] for m, d in stopping],
        # Runs still rolling at the time limit: their distance is a lower bound.
        "not_stopped_mu": not_stopped,
    }


def write_json(path: Path, obj: dict[str, Any]) -> None:
    """Writes a JSON report atomically with a sha256 of its content under "sha256"."""
    import hashlib

    body = {k: v for k, v in obj.items() if k != "sha256"}
    digest = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps({**body, "sha256": digest}, indent=2) + "\n")


def read_json(path: Path) -> dict[str, Any]:
    """Reads a JSON report written by `write_json`, verifying its checksum."""
    import hashlib

    try:
        obj = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise StoreError(f"{path}: (file): no such file") from None
    except json.JSONDecodeError as err:
        raise StoreError(f"{path}: (file): not valid JSON (truncated?): {err}") from None
    body = {k: v for k, v in obj.items() if k != "sha256"}
    if hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest() != obj.get("sha256"):
        raise StoreError(f"{path}: (file): checksum mismatch; the file is corrupt")
    return body


@dataclasses.dataclass
class LabelsWritten:
    """What `write_labels` produced."""

    files: list[Path]
    lookahead: dict[str, Any] | None


def _source_meta(meta: dict[str, Any], path: Path) -> dict[str, Any]:
    return {
        "source": str(path),
        "source_provenance_hash": meta.get("provenance_hash", ""),
        "vehicle_hash": meta.get("vehicle_hash", ""),
        "package_version": meta.get("package_version", ""),
        "mujoco_version": meta.get("mujoco_version", ""),
    }


def arc_labels(rows: Sequence[dict[str, Any]], deltas_m: Sequence[float] = DELTAS_M) -> pa.Table:
    """Returns max safe speed per (turn, mu, radius, delta) of the arc trials, as
    `flat_labels` judges the flat ones (radius 0 is the sharp corner)."""
    groups: dict[tuple[float, float, float], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["turn_rad"], r["mu"], r["radius_m"])].append(r)
    out = []
    for (turn, mu, radius), rs in sorted(groups.items()):
        run_delta = min(r["delta_m"] for r in rs)
        speeds = [r["speed_mps"] for r in rs]
        for d in (d for d in deltas_m if d <= run_delta + 1e-9):
            ok = [flat_success(r, d) for r in rs]
            speed = max_safe_speed(speeds, ok)
            out.append({"turn_rad": turn, "mu": mu, "radius_m": radius, "delta_m": d,
                        "max_safe_speed_mps": speed, "n_speeds": len(rs)})  # fmt: skip
    schema = pa.schema(
        [(c, pa.float64()) for c in ("turn_rad", "mu", "radius_m", "delta_m", "max_safe_speed_mps")]
        + [("n_speeds", pa.int64())]
    )
    return pa.Table.from_pylist(out, schema=schema)


def _write_descent_bands(
    data_dir: Path, out_dir: Path, ramp_rows: list[dict[str, Any]], ramp_meta: dict[str, Any]
) -> Path:
    """Writes the descent band labels of the ramp trials and, where present, the descent
    trials between their lengths; the file's `sources` name both sweeps."""
    rows, sources = (
        list(ramp_rows),
        [{"kind": "ramp", **_source_meta(ramp_meta, data_dir / "ramp.parquet")}],
    )
    if (data_dir / "descent.parquet").exists():
        table, meta = load_sweep(data_dir, "descent")
        rows += table.to_pylist()
        sources.append({"kind": "descent", **_source_meta(meta, data_dir / "descent.parquet")})
    path = out_dir / DESCENT_BAND_LABELS
    write_table(path, descent_band_labels(rows), {"sources": sources})
    return path


def write_labels(data_dir: Path, out_dir: Path) -> LabelsWritten:
    """Derives every label file from the sweeps present in `data_dir` (at least one)."""
    data_dir, out_dir = Path(data_dir), Path(out_dir)
    kinds = ("flat", "ramp", "stopping", "arc")
    present = [k for k in kinds if (data_dir / f"{k}.parquet").exists()]
    if not present:
        raise StoreError(f"{data_dir}: (directory): no flat, ramp, stopping or arc .parquet sweep")
    files: list[Path] = []
    lookahead = None
    if "flat" in present:
        table, meta = load_sweep(data_dir, "flat")
        path = out_dir / "flat_labels.parquet"
        meta_out = {**_source_meta(meta, data_dir / "flat.parquet"), "deltas_m": list(DELTAS_M)}
        write_table(path, flat_labels(table.to_pylist()), meta_out)
        files.append(path)
    if "ramp" in present:
        table, meta = load_sweep(data_dir, "ramp")
        path = out_dir / "ramp_labels.parquet"
        rows = table.to_pylist()
        write_table(path, ramp_labels(rows), _source_meta(meta, data_dir / "ramp.parquet"))
        files.append(path)
        files.append(_write_descent_bands(data_dir, out_dir, rows, meta))
    if "stopping" in present:
        table, meta = load_sweep(data_dir, "stopping")
        lookahead = lookahead_table(table.to_pylist())
        path = out_dir / "lookahead.json"
        write_json(path, {**lookahead, **_source_meta(meta, data_dir / "stopping.parquet")})
        files.append(path)
    for kind, name in (("arc", ARC_LABELS), ("crawl", CRAWL_LABELS)):
        if (data_dir / f"{kind}.parquet").exists():
            table, meta = load_sweep(data_dir, kind)
            path = out_dir / name
            source = _source_meta(meta, data_dir / f"{kind}.parquet")
            write_table(path, arc_labels(table.to_pylist()), {**source, "deltas_m": list(DELTAS_M)})
            files.append(path)
    return LabelsWritten(files, lookahead)
