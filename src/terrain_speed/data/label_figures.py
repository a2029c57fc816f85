"""Figures of the sweeps: max safe speed vs turn angle (the paper's Fig. 4), the ramp outcome
map, and the patch trials' deviation vs speed."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only; no display on a headless machine

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from terrain_speed.data.labels import DELTAS_M, flat_labels  # noqa: E402
from terrain_speed.data.store import StoreError, load_sweep  # noqa: E402

# Ramp outcome classes, in colour-map order.
OUTCOMES = ("success", "flipped", "stalled", "other failure")
OUTCOME_COLOURS = ("#4caf50", "#d32f2f", "#ffb300", "#9e9e9e")


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)
    return path


def plot_max_safe_speed(label_rows: Sequence[dict[str, Any]]) -> Figure:
    """Returns Fig. 4's equivalent: one panel per mu, max safe speed vs turn, a line per delta."""
    mus = sorted({r["mu"] for r in label_rows}, reverse=True)
    deltas = sorted({r["delta_m"] for r in label_rows})
    fig, axes = plt.subplots(1, len(mus), figsize=(3.2 * len(mus), 3.4), sharey=True)
    axes = np.atleast_1d(axes)
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(deltas)))
    for ax, mu in zip(axes, mus, strict=True):
        for colour, d in zip(colours, deltas, strict=True):
            rs = sorted((r for r in label_rows if r["mu"] == mu and r["delta_m"] == d),
                        key=lambda r: r["turn_rad"])  # fmt: skip
            turn_deg = [math.degrees(r["turn_rad"]) for r in rs]
            ax.plot(turn_deg, [r["max_safe_speed_mps"] for r in rs], "o-", ms=3,
                    color=colour, label=f"δ = {d:g} m")  # fmt: skip
        ax.set_title(f"μ = {mu:g}")
        ax.set_xlabel("turn angle ψ (deg)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("max safe speed (m/s)")
    axes[-1].legend(fontsize=7, loc="upper right")
    fig.suptitle("Maximum safe speed vs turn angle (cf. paper Fig. 4)")
    fig.tight_layout()
    return fig


def ramp_outcome(row: dict[str, Any]) -> int:
    """Returns the index into OUTCOMES of one ramp run."""
    if row["success"]:
        return 0
    if row["flipped"]:
        return 1
    if row["stalled"]:
        return 2
    return 3


def _cell_extent(xs: Sequence[float], ys: Sequence[float]) -> tuple[float, ...]:
    """Returns imshow's extent with each tested value at the centre of its cell."""

    def edges(v: Sequence[float]) -> tuple[float, float]:
        half = (v[-1] - v[0]) / (len(v) - 1) / 2 if len(v) > 1 else 0.5 * max(abs(v[0]), 0.1)
        return v[0] - half, v[-1] + half

    return (*edges(xs), *edges(ys))


def plot_ramp_outcomes(rows: Sequence[dict[str, Any]]) -> Figure:
    """Returns the ramp outcome map: a panel per (mu, angle), length x speed cells."""
    mus = sorted({r["mu"] for r in rows})
    angles = sorted({r["angle_rad"] for r in rows})
    lengths = sorted({r["length_m"] for r in rows})
    speeds = sorted({r["speed_mps"] for r in rows})
    fig, axes = plt.subplots(
        len(mus), len(angles), figsize=(1.9 * len(angles) + 1, 1.8 * len(mus) + 1),
        sharex=True, sharey=True, squeeze=False,
    )  # fmt: skip
    cmap = ListedColormap(OUTCOME_COLOURS)
    cell = {(r["mu"], r["angle_rad"], r["length_m"], r["speed_mps"]): r for r in rows}
    for i, mu in enumerate(mus):
        for j, a in enumerate(angles):
            grid = np.full((len(lengths), len(speeds)), np.nan)
            for li, L in enumerate(lengths):
                for si, v in enumerate(speeds):
                    r = cell.get((mu, a, L, v))
                    if r is not None:
                        grid[li, si] = ramp_outcome(r)
            ax = axes[i, j]
            ax.imshow(
                grid, cmap=cmap, vmin=-0.5, vmax=len(OUTCOMES) - 0.5, origin="lower",
                aspect="auto",
                extent=_cell_extent(speeds, lengths),
            )  # fmt: skip
            if i == 0:
                ax.set_title(f"{a:+g} rad", fontsize=8)
            if j == 0:
                ax.set_ylabel(f"μ={mu:g}\nlength (m)", fontsize=8)
            if i == len(mus) - 1:
                ax.set_xlabel("speed (m/s)", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.legend(
        handles=[Patch(color=c, label=n) for n, c in zip(OUTCOMES, OUTCOME_COLOURS, strict=True)],
        loc="lower center", ncol=len(OUTCOMES), fontsize=8,
    )  # fmt: skip
    fig.suptitle("Ramp outcomes: + climbs, - descends (rows μ, columns angle)")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def _deviation_panels(
    rows: Sequence[dict[str, Any]],
    row: tuple[str, str],
    line: tuple[str, str],
    title: str,
    dotted: bool = False,
) -> Figure:
    """Returns a panel per (row value, turn) of trials at constant speed: the maximum
    deviation vs speed, a line per line value (`row`, `line`: the key and a label format;
    `dotted`: a dotted line at each line value); a cross marks a failed trial."""
    (row_key, row_label), (line_key, line_label) = row, line
    row_values = sorted({r[row_key] for r in rows})
    turns = sorted({r["turn_deg"] for r in rows})
    lines = sorted({r[line_key] for r in rows})
    fig, axes = plt.subplots(
        len(row_values), len(turns), figsize=(2.3 * len(turns) + 1, 2.0 * len(row_values) + 1),
        sharex=True, sharey=True, squeeze=False,
    )  # fmt: skip
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(lines)))
    for i, rv in enumerate(row_values):
        for j, turn in enumerate(turns):
            ax = axes[i, j]
            for colour, lv in zip(colours, lines, strict=True):
                cell = (rv, turn, lv)
                rs = sorted((r for r in rows if (r[row_key], r["turn_deg"], r[line_key]) == cell),
                            key=lambda r: r["speed_mps"])  # fmt: skip
                v = [r["speed_mps"] for r in rs]
                d = [r["max_deviation_m"] for r in rs]
                ax.plot(v, d, "o-", ms=2.5, color=colour, label=line_label.format(lv))
                bad = [(x, y) for x, y, r in zip(v, d, rs, strict=True) if not r["success"]]
                if bad:
                    ax.plot(*zip(*bad, strict=True), "x", color="#d32f2f", ms=6)
                if dotted:
                    ax.axhline(lv, color=colour, ls=":", lw=0.8)
            if i == 0:
                ax.set_title(f"turn {turn:g} deg", fontsize=8)
            if j == 0:
                ax.set_ylabel(row_label.format(rv) + "\nmax deviation (m)", fontsize=8)
            if i == len(row_values) - 1:
                ax.set_xlabel("speed (m/s)", fontsize=8)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
    axes[0, -1].legend(fontsize=6, loc="upper left")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_patch_deviation(rows: Sequence[dict[str, Any]], floor_mu: float) -> Figure:
    """Returns the patch trials on one floor mu: a panel per (patch mu, turn), the maximum
    deviation vs speed, a line per patch half-size (dotted: that half-size); a cross marks a
    trial that failed (stalled, flipped or never reached the goal)."""
    return _deviation_panels(
        [r for r in rows if r["floor_mu"] == floor_mu],
        ("mu", "patch μ={:g}"),
        ("patch_m", "half-size {:g} m"),
        f"Corner on a square patch, floor μ = {floor_mu:g}: deviation vs speed "
        "(x: trial failed, dotted: the patch's half-size)",
        dotted=True,
    )


def plot_arc_deviation(rows: Sequence[dict[str, Any]]) -> Figure:
    """Returns the arc trials: a panel per (mu, turn), the maximum deviation vs speed, a line
    per radius (0: the sharp corner); a cross marks a failed trial."""
    return _deviation_panels(
        rows, ("mu", "μ={:g}"), ("radius_m", "radius {:g} m"),
        "Turn as an arc: deviation vs speed (radius 0: a sharp corner; x: trial failed)",
    )  # fmt: skip


def plot_all(data_dir: Path, out_dir: Path) -> list[Path]:
    """Writes every figure the sweeps in `data_dir` allow; returns their paths."""
    data_dir, out_dir = Path(data_dir), Path(out_dir)
    paths = []
    if (data_dir / "flat.parquet").exists():
        table, _ = load_sweep(data_dir, "flat")
        labels = flat_labels(table.to_pylist(), DELTAS_M).to_pylist()
        paths.append(_save(plot_max_safe_speed(labels), out_dir / "max_safe_speed_vs_turn.png"))
    if (data_dir / "ramp.parquet").exists():
        table, _ = load_sweep(data_dir, "ramp")
        paths.append(_save(plot_ramp_outcomes(table.to_pylist()), out_dir / "ramp_outcomes.png"))
    if (data_dir / "patch.parquet").exists():
        rows = load_sweep(data_dir, "patch")[0].to_pylist()
        for f in sorted({r["floor_mu"] for r in rows}):
            fig = plot_patch_deviation(rows, f)
            paths.append(_save(fig, out_dir / f"patch_deviation_floor_mu{f:g}.png"))
    if (data_dir / "arc.parquet").exists():
        rows = load_sweep(data_dir, "arc")[0].to_pylist()
        paths.append(_save(plot_arc_deviation(rows), out_dir / "arc_deviation.png"))
    if not paths:
        raise StoreError(f"{data_dir}: (directory): no flat, ramp, patch or arc sweep to plot")
    return paths
