"""The case study's report folder: results.json, the Markdown table, and Figs. 10-13.

Every file is written atomically (a temp file in the same folder, then os.replace);
results.json carries its sha256 in a sidecar `results.json.sha256`, which `read_results`
verifies.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.artifacts import ProblemError, temp_path, write_atomic
from terrain_speed.sim.loop import RunResult
from terrain_speed.studies.case_study import Cell
from terrain_speed.world.course import Course

ROW_KEYS = (
    "course",
    "mu",
    "delta_m",
    "planner",
    "speed_mps",
    "success",
    "time_s",
    "max_deviation_m",
    "replans",
)


class ReportError(ProblemError):
    """A report file that cannot be trusted (missing, corrupt, or not matching its checksum)."""


def write_results(path: Path, rows: Sequence[dict[str, Any]]) -> str:
    """Writes the rows as a JSON list with a sha256 sidecar; returns the digest."""
    data = (json.dumps(list(rows), indent=2, default=_jsonable) + "\n").encode()
    digest = hashlib.sha256(data).hexdigest()
    write_atomic(path, data)
    write_atomic(path.with_name(path.name + ".sha256"), f"{digest}  {path.name}\n".encode())
    return digest


def read_results(path: Path) -> list[dict[str, Any]]:
    """Returns the rows of a results.json after checking its sha256 sidecar."""
    side = path.with_name(path.name + ".sha256")
    try:
        data = path.read_bytes()
        expected = side.read_text().split()[0]
    except (FileNotFoundError, IndexError) as err:
        raise ReportError(f"{path}: (file): missing or without checksum sidecar ({err})") from None
    if hashlib.sha256(data).hexdigest() != expected:
        raise ReportError(f"{path}: (file): checksum mismatch; the file is corrupt")
    rows: list[dict[str, Any]] = json.loads(data)
    return rows


def _jsonable(o: Any) -> Any:
    if hasattr(o, "item"):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def _fmt(v: Any, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    """Returns the results table (success, time to goal, max deviation, replans) as Markdown."""
    head = (
        "| mu | variant | delta (m) | planner | speed (m/s) | success | time (s) "
        "| max dev (m) | replans | path | why it ended |\n"
        "|---:|---|---:|---|---:|---|---:|---:|---:|---|---|\n"
    )
    lines = []
    for r in rows:
        lines.append(
            f"| {r['mu']:g} | {r.get('variant', '')} | {r['delta_m']:g} | {r['planner']} "
            f"| {_fmt(r['speed_mps'], 1)} | {_fmt(r['success'])} | {_fmt(r['time_s'], 1)} "
            f"| {_fmt(r['max_deviation_m'])} | {r['replans']} | {r.get('path_taken') or '-'} "
            f"| {r.get('abort_reason') or ''} |"
        )
    return head + "\n".join(lines) + "\n"


def verdicts(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Returns the section-5 claims of issue 5, each checked against the rows, one a line."""
    out = []
    cells: dict[tuple[float, str], dict[str, dict[str, Any]]] = {}
    for r in rows:
        cells.setdefault((r["mu"], r.get("variant", "")), {})[r["planner"]] = r
    for (mu, variant), by in sorted(cells.items(), key=lambda kv: (-kv[0][0], kv[0][1])):
        a = by.get("adaptive")
        if a is None:
            continue
        where = f"mu={mu:g} {variant}"
        out.append(
            f"{where}: adaptive {'succeeds' if a['success'] else 'FAILS'}"
            + (f" in {a['time_s']:.1f} s" if a["success"] else f" ({a.get('abort_reason')})")
        )
        for name in ("best_constant", "best_constant_shortest", "curvature"):
            b = by.get(name)
            if b is not None and b["success"] and a["success"]:
                faster = a["time_s"] < b["time_s"]
                out.append(
                    f"{where}: adaptive {a['time_s']:.1f} s vs {name} {b['time_s']:.1f} s"
                    + (f" at {b['speed_mps']:.1f} m/s" if b["speed_mps"] else "")
                    + (" (faster)" if faster else " (NOT faster)")
                )
    return out


# --- figures -------------------------------------------------------------------------------
def pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_course(ax: Any, course: Course) -> None:
    for p in course.paths:
        wp = p.waypoints_m
        ax.plot(wp[:, 0], wp[:, 1], color="0.75", lw=1.0, zorder=1)
        for r in p.ramps:
            s = np.linspace(r.at_m, r.at_m + r.run_m, 5)
            xy = _points_at(wp, s)
            ax.plot(xy[:, 0], xy[:, 1], color="tab:red" if r.angle_rad > 0 else "tab:green", lw=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _points_at(wp: np.ndarray, s: np.ndarray) -> np.ndarray:
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    ends = np.concatenate([[0.0], np.cumsum(seg)])
    return np.stack([np.interp(s, ends, wp[:, 0]), np.interp(s, ends, wp[:, 1])], axis=1)


def plot_speed_map(
    ax: Any, course: Course, result: RunResult, title: str, vmax: float = 2.0
) -> Any:
    """Draws the course and the driven track coloured by commanded speed (Fig. 10 style)."""
    _draw_course(ax, course)
    tr = result.traces
    sc = ax.scatter(
        tr["x_m"], tr["y_m"], c=tr["cmd_speed_mps"], s=3, cmap="viridis", vmin=0, vmax=vmax
    )
    decisions = result.info.get("decisions")
    if decisions and len(tr["path"]) > 1:
        switch = np.flatnonzero(np.diff(tr["path"]) != 0)
        for k in switch:
            ax.plot(tr["x_m"][k + 1], tr["y_m"][k + 1], "r*", ms=12, zorder=5)
    status = "success" if result.success else f"fail: {result.abort_reason}"
    ax.set_title(f"{title}\n{status}, {result.time_s:.1f} s", fontsize=9)
    return sc


def save_speed_maps(
    path: Path, panels: Sequence[tuple[str, Course, RunResult]], title: str
) -> None:
    """Writes side-by-side speed maps (Figs. 10, 12 and 13)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 5), squeeze=False)
    sc = None
    for ax, (name, course, result) in zip(axes[0], panels, strict=True):
        sc = plot_speed_map(ax, course, result, name)
    if sc is not None:
        fig.colorbar(sc, ax=axes[0].tolist(), label="commanded speed (m/s)", shrink=0.8)
    fig.suptitle(title)
    save_figure(fig, path)


def save_speed_before_turn(path: Path, result: RunResult, title: str) -> None:
    """Writes commanded vs actual speed against time, turns marked (Fig. 11)."""
    plt = pyplot()
    tr = result.traces
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr["time_s"], tr["cmd_speed_mps"], label="commanded", lw=1.5)
    ax.plot(tr["time_s"], tr["speed_mps"], label="actual", lw=1.0)
    decisions = result.info.get("decisions")
    if decisions:
        th = np.degrees(decisions["theta_rad"])
        ax2 = ax.twinx()
        ax2.plot(decisions["time_s"], th, color="0.6", lw=0.8, ls=":", label="theta (eq. 3)")
        ax2.set_ylabel("turn angle ahead theta (deg)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("speed (m/s)")
    ax.legend(loc="upper right")
    ax.set_title(title)
    save_figure(fig, path)


def save_speed_profiles(
    path: Path, panels: Sequence[tuple[str, Sequence[tuple[str, RunResult]]]], title: str
) -> None:
    """Writes commanded speed against distance along the path, one panel per case with one
    line per run (Fig. 13: the same course with a tight and a loose delta)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.6), squeeze=False)
    for ax, (panel_title, runs) in zip(axes[0], panels, strict=True):
        for label, result in runs:
            tr = result.traces
            mean = result.mean_speed_mps
            ax.plot(
                tr["progress_m"],
                tr["cmd_speed_mps"],
                lw=1.2,
                label=f"{label}: {result.time_s:.1f} s, mean {mean:.2f} m/s",
            )
        ax.set_title(panel_title, fontsize=10)
        ax.set_xlabel("distance along the path (m)")
        ax.set_ylabel("commanded speed (m/s)")
        ax.set_ylim(0.0, 2.1)
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(title)
    save_figure(fig, path)


def save_figure(fig: Any, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    fig.savefig(tmp, dpi=110, bbox_inches="tight", format=path.suffix.lstrip(".") or "png")
    os.replace(tmp, path)
    pyplot().close(fig)


def _traced(cells: Sequence[Cell], mu: float, variant: str, planner: str) -> RunResult | None:
    """Returns the run of a cell, if the cells hold it with its traces (figures need them)."""
    for c in cells:
        r = c.row
        if r["mu"] == mu and r.get("variant") == variant and r["planner"] == planner:
            return c.result if c.result is not None and c.result.traces else None
    return None


_Panel = tuple[str, Course, RunResult]


class _Figures:
    """The case study's figures, each drawn where the cells hold the runs it shows."""

    def __init__(
        self, out_dir: Path, cells: Sequence[Cell], courses: dict[tuple[float, str], Course]
    ):
        self.out_dir, self.cells, self.courses = out_dir, cells, courses

    def panel(self, mu: float, variant: str, planner: str, label: str) -> _Panel | None:
        """Returns a speed-map panel of one cell's run, or None without it."""
        result = _traced(self.cells, mu, variant, planner)
        return None if result is None else (label, self.courses[(mu, variant)], result)

    def speed_maps(
        self, name: str, panels: list[_Panel | None], title: str, least: int
    ) -> list[Path]:
        """Draws the panels there are as speed maps, if at least `least` of them are."""
        there = [p for p in panels if p is not None]
        if len(there) < least:
            return []
        path = self.out_dir / name
        save_speed_maps(path, there, title)
        return [path]

    def fig10(self) -> list[Path]:
        """Fig. 10: constant vs adaptive speed on a slippery floor (the paper uses mu = 0.09)."""
        panels = [
            self.panel(0.09, "walls", "constant_0.2", "constant 0.2 m/s"),
            self.panel(0.09, "walls", "constant_2.0", "constant 2.0 m/s"),
            self.panel(0.09, "walls", "adaptive", "adaptive"),
        ]
        title = "Fig. 10: constant vs adaptive speed, mu = 0.09"
        return self.speed_maps("fig10_speed_map_mu0.09.png", panels, title, least=3)

    def fig11(self) -> list[Path]:
        """Fig. 11: commanded vs actual speed before turns on mu = 0.05."""
        result = _traced(self.cells, 0.05, "walls", "adaptive")
        if result is None:
            return []
        path = self.out_dir / "fig11_cmd_vs_actual_mu0.05.png"
        save_speed_before_turn(path, result, "Fig. 11: commanded vs actual speed, mu = 0.05")
        return [path]

    def fig12(self) -> list[Path]:
        """Fig. 12: replanning around ramps B (mu = 0.5) and ramps A (mu = 0.09)."""
        panels = [
            self.panel(1.0, "walls", "adaptive", "mu = 1"),
            self.panel(0.5, "walls", "adaptive", "mu = 0.5"),
            self.panel(0.09, "walls", "adaptive", "mu = 0.09"),
        ]
        title = "Fig. 12: replanning (red star: path switch)"
        return self.speed_maps("fig12_replanning.png", panels, title, least=2)

    def fig13(self) -> list[Path]:
        """Fig. 13: delta = 1 m (walls) vs 3 m (open): the course as maps at mu = 0.09 (the
        paper's case), and the commanded speed along the path on each slippery floor."""
        panels = [
            self.panel(0.09, "walls", "adaptive", "delta = 1 m (walls)"),
            self.panel(0.09, "open", "adaptive", "delta = 3 m (open)"),
        ]
        title = "Fig. 13: delta = 1 m vs 3 m, mu = 0.09"
        files = self.speed_maps("fig13_delta1_vs_3.png", panels, title, least=2)
        profiles = []
        for mu in (0.09, 0.05, 0.009):
            runs = [
                (label, result)
                for label, variant in (("delta 1 m", "walls"), ("delta 3 m", "open"))
                if (result := _traced(self.cells, mu, variant, "adaptive")) is not None
            ]
            if len(runs) == 2:
                profiles.append((f"mu = {mu:g}", runs))
        if profiles:
            path = self.out_dir / "fig13_delta1_vs_3_profiles.png"
            save_speed_profiles(path, profiles, "Fig. 13: commanded speed with delta = 1 m vs 3 m")
            files.append(path)
        return files


def write_report(
    out_dir: Path, cells: Sequence[Cell], courses: dict[tuple[float, str], Course]
) -> list[Path]:
    """Writes results.json (+ sha256), results.md and the figures that the cells allow."""
    out_dir = Path(out_dir)
    rows = [c.row for c in cells]
    files = [out_dir / "results.json", out_dir / "results.md"]
    write_results(files[0], rows)
    md = "# Case study (section VI)\n\n" + markdown_table(rows) + "\n## Verdicts\n\n"
    md += "".join(f"- {v}\n" for v in verdicts(rows))
    write_atomic(files[1], md.encode())
    figures = _Figures(out_dir, cells, courses)
    return files + figures.fig10() + figures.fig11() + figures.fig12() + figures.fig13()
