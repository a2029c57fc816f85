"""The evaluation's figures: Fig. 7 (traversability, data vs prediction), the flat_feasible
map, and Fig. 8 (noisy and adjusted predictions against the data, flat and ramps), as PNGs."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display on a headless machine

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from terrain_speed.learning.evaluate import (  # noqa: E402
    FIG7_FILE,
    FIG8_FLAT_FILE,
    FIG8_RAMP_FILE,
    FIG_FEASIBLE_FILE,
    Classified,
    SpeedCheck,
)


def write_figures(
    out_dir: Path,
    checks: dict[str, SpeedCheck],
    traversability: Classified,
    feasible: Classified,
) -> list[Path]:
    """Writes the Fig. 7 and Fig. 8 equivalents and the flat_feasible map as PNGs; returns
    their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [
        out_dir / FIG7_FILE,
        out_dir / FIG8_FLAT_FILE,
        out_dir / FIG8_RAMP_FILE,
        out_dir / FIG_FEASIBLE_FILE,
    ]
    fig7_traversability(paths[0], traversability)
    fig_flat_feasible(paths[3], feasible)
    fig8_flat(paths[1], checks["flat"])
    fig8_ramps(paths[2], checks)
    return paths


def fig7_traversability(path: Path, rows: Classified) -> None:
    """Writes Fig. 7: traversability per mu, data (top) vs prediction (bottom), length x
    signed angle."""
    _classifier_figure(
        path, rows, (2, "mu"), (0, 1),
        ("ramp length (m)", "ramp angle (rad)", "traversable", "not"),
        "Fig. 7 equivalent: ramp traversability, training data vs network",
    )  # fmt: skip


def fig_flat_feasible(path: Path, rows: Classified) -> None:
    """Writes (beyond the paper) where some tested speed keeps a turn within delta, per delta
    up to 0.5 m (above it every turn is feasible on the seed grid), turn x log10 mu."""
    x_f, truth_f, pred_f = rows
    narrow = x_f[:, 2] <= 0.5 + 1e-9
    _classifier_figure(
        path, (x_f[narrow], truth_f[narrow], pred_f[narrow]), (2, "delta (m)"), (1, 0),
        ("turn (deg)", "mu", "some speed safe", "none"),
        "flat_feasible: is any tested speed safe through the turn? training data vs network",
        x_scale=math.degrees(1.0), log_y=True,
    )  # fmt: skip


def fig8_flat(path: Path, flat: SpeedCheck) -> None:
    """Writes Fig. 8 (flat): max safe speed vs turn angle per mu for the smallest and largest
    delta, noisy and adjusted predictions against the measured speed."""
    mus = sorted(set(flat.x_raw[:, 0].tolist()), reverse=True)
    deltas = sorted(set(flat.x_raw[:, 2].tolist()))
    show = sorted({deltas[0], deltas[-1]})
    fig, axes = plt.subplots(
        len(show), len(mus), figsize=(3.6 * len(mus), 3.2 * len(show)), squeeze=False, sharey=True
    )
    for i, d in enumerate(show):
        for j, mu in enumerate(mus):
            ax = axes[i, j]
            rows = np.isclose(flat.x_raw[:, 0], mu) & np.isclose(flat.x_raw[:, 2], d)
            turn_deg = np.degrees(flat.x_raw[rows, 1])
            order = np.argsort(turn_deg)
            k = flat.samples_mps.shape[1]
            ax.scatter(
                np.repeat(turn_deg, k),
                flat.samples_mps[rows].ravel(),
                s=4,
                c="tab:purple",
                alpha=0.4,
                label="noisy predictions",
            )
            ax.plot(
                turn_deg[order],
                flat.measured_mps[rows][order],
                "ks-",
                ms=3,
                label="measured max safe",
            )
            ax.plot(
                turn_deg[order],
                flat.adjusted_mps[rows][order],
                "-",
                c="tab:green",
                lw=2,
                label="adjusted (mean - 2 sigma)",
            )
            ax.set_title(f"mu = {mu:g}, delta = {d:g} m", fontsize=9)
            ax.set_xlabel("turn angle (deg)")
            ax.set_ylim(0, 2.1)
    axes[0, 0].set_ylabel("speed (m/s)")
    axes[0, 0].legend(loc="lower left", fontsize=7)
    fig.suptitle("Fig. 8 equivalent: flat network, noisy and adjusted predictions against the data")
    _save(fig, path)


def fig8_ramps(path: Path, checks: dict[str, SpeedCheck]) -> None:
    """Writes Fig. 8 (ramps): predicted vs measured bound of downhill, uphill and uphill_max."""
    names = ("downhill", "uphill", "uphill_max")
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4.5), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        c = checks[name]
        k = c.samples_mps.shape[1]
        ax.scatter(
            np.repeat(c.measured_mps, k),
            c.samples_mps.ravel(),
            s=4,
            c="tab:purple",
            alpha=0.4,
            label="noisy predictions",
        )
        ax.scatter(c.measured_mps, c.adjusted_mps, s=14, c="tab:green", label="adjusted")
        ax.plot([0, 2.1], [0, 2.1], "k--", lw=1)
        unsafe = "above" if c.side < 0 else "below"
        ax.set_title(f"{name}: unsafe {unsafe} the diagonal", fontsize=10)
        ax.set_xlabel("measured bound (m/s)")
        ax.set_ylabel("predicted bound (m/s)")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 8 equivalent: ramp speed bounds")
    _save(fig, path)


def _classifier_figure(
    path: Path,
    rows: Classified,
    panel: tuple[int, str],
    xy: tuple[int, int],
    names: tuple[str, str, str, str],
    title: str,
    x_scale: float = 1.0,
    log_y: bool = False,
) -> None:
    """Writes data (top) vs prediction (bottom) of a classifier, one column per value of input
    `panel` (index, label), input columns `xy` on the axes (x times `x_scale`, y on a log axis
    if `log_y`); `names`: x label, y label, positive, negative."""
    x_raw, truth, pred = rows
    col, label = panel
    values = sorted(set(x_raw[:, col].tolist()))
    fig, axes = plt.subplots(
        2, len(values), figsize=(4 * len(values), 7), squeeze=False, sharex=True, sharey=True
    )
    px, py = x_raw[:, xy[0]] * x_scale, x_raw[:, xy[1]]
    for j, value in enumerate(values):
        in_panel = np.isclose(x_raw[:, col], value)
        for i, (flags, what) in enumerate(((truth, "data"), (pred, "prediction"))):
            ax = axes[i, j]
            for ok, marker, colour, name in (
                (True, "o", "tab:green", names[2]),
                (False, "x", "tab:red", names[3]),
            ):
                sel = in_panel & (flags == ok)
                ax.scatter(px[sel], py[sel], marker=marker, c=colour, label=name)
            if i == 1:
                wrong = in_panel & (pred != truth)
                ax.scatter(
                    px[wrong], py[wrong], s=180, facecolors="none", edgecolors="k",
                    label="misclassified",
                )  # fmt: skip
            ax.set_title(f"{what}, {label} = {value:g}")
            ax.set_xlabel(names[0])
            ax.set_ylabel(names[1])
            if log_y:
                ax.set_yscale("log")
    axes[1, 0].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    _save(fig, path)


def _save(fig: Figure, path: Path) -> None:
    """Writes `fig` to `path` as a PNG via a temp file and a rename, and closes it."""
    fig.tight_layout()
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)
    tmp.replace(path)
