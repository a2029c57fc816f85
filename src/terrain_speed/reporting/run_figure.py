"""The figure of one run (`terrain-speed run --plot`): the track coloured by speed, the speed
along the distance driven with the bound that set each tick's command, and (when the planner
recorded its traction belief) the ground's mu, the map's and the planning mu with its bound.

The distance axis is the distance driven (from the recorded poses), so a path switch does not
fold it back; the lower panel's title gives the seconds each bound cost against the top speed
(`studies.time_lost`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.reporting.report import plot_speed_map, pyplot, save_figure
from terrain_speed.sim.loop import RunResult
from terrain_speed.studies.time_lost import CONSTANT, distances_m, time_lost_s
from terrain_speed.world.course import Course

# A colour per bound (tab10), so the same bound has the same colour in every figure.
BOUND_COLOURS = {
    CONSTANT: "tab:gray",
    "flat": "tab:blue",
    "alignment_hold": "tab:orange",
    "traction": "tab:green",
    "uphill_min": "tab:red",
    "uphill_max": "tab:purple",
    "downhill_max": "tab:brown",
    "ramp_entry": "tab:pink",
    "stale_pose": "tab:olive",
    "switch": "tab:cyan",
    "runaway": "black",
    "fallback": "gold",
    "halt": "darkred",
}


def plot_speed_by_bound(ax: Any, result: RunResult, top_speed_mps: float = 2.0) -> None:
    """Draws commanded and measured speed against the distance driven, the command's
    points coloured by the bound that set it."""
    tr = result.traces
    driven = np.cumsum(distances_m(tr)) - distances_m(tr)
    decisions = result.info.get("decisions")
    n = len(driven)
    bounds = list(decisions["bound"][:n]) if decisions else [CONSTANT] * n
    ax.plot(driven, tr["speed_mps"], color="0.55", lw=0.8, label="measured", zorder=1)
    cmd = np.asarray(tr["cmd_speed_mps"])
    for bound in dict.fromkeys(bounds):
        at = np.array([b == bound for b in bounds])
        colour = BOUND_COLOURS.get(bound, "tab:gray")
        ax.scatter(driven[at], cmd[at], s=4, color=colour, label=bound, zorder=2)
    lost = time_lost_s(tr, result.time_s, top_speed_mps, decisions)
    worst = ", ".join(f"{b} {s:.1f} s" for b, s in list(lost["by_bound"].items())[:4])
    ax.set_title(f"time lost against {top_speed_mps:g} m/s: {lost['total_s']:.1f} s ({worst})",
                 fontsize=9)  # fmt: skip
    ax.set_xlabel("distance driven (m)")
    ax.set_ylabel("speed (m/s)")
    ax.set_ylim(0.0, top_speed_mps * 1.1)
    ax.legend(loc="lower right", fontsize=7, markerscale=3, ncol=2)


def plot_friction(ax: Any, course: Course, result: RunResult) -> None:
    """Draws, against the distance driven, the ground's mu under the vehicle (which only the
    study knows), the map's (gaps where it says unknown) and the mu the planner planned the
    surface under the vehicle with, its bound shaded below."""
    tr = result.traces
    driven = np.cumsum(distances_m(tr)) - distances_m(tr)
    n = len(driven)
    x, y = np.asarray(tr["x_m"], dtype=float), np.asarray(tr["y_m"], dtype=float)
    ax.plot(driven, course.friction_at(x, y), color="black", lw=1.2, label="ground")
    told = course.robot_map().friction_at(x, y)
    ax.plot(driven, told, color="tab:orange", lw=1.0, ls="--", label="map (file)")
    decisions = result.info.get("decisions") or {}
    planned = np.asarray(decisions.get("mu_surface", [np.nan] * n)[:n], dtype=float)
    bound = np.asarray(decisions.get("mu_bound", [np.nan] * n)[:n], dtype=float)
    ax.plot(driven[: len(planned)], planned, color="tab:blue", lw=1.0, label="planned")
    low = np.where(np.isfinite(bound), np.minimum(bound, planned), planned)
    ax.fill_between(driven[: len(planned)], low, planned, color="tab:blue", alpha=0.2,
                    label="bound")  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel("distance driven (m)")
    ax.set_ylabel("friction mu")
    ax.legend(loc="lower right", fontsize=7, ncol=4)


def save_run_figure(path: Path, course: Course, result: RunResult, title: str) -> None:
    """Writes the run's figure: the track map, the speed-by-bound panel and, when the run
    recorded a traction belief, the friction panel."""
    plt = pyplot()
    decisions = result.info.get("decisions") or {}
    belief = "mu_surface" in decisions and np.isfinite(decisions["mu_surface"]).any()
    rows, ratios = (3, [3, 2, 1.5]) if belief else (2, [3, 2])
    fig, axes = plt.subplots(rows, 1, figsize=(9, 4 + 3 * rows),
                             gridspec_kw={"height_ratios": ratios})  # fmt: skip
    sc = plot_speed_map(axes[0], course, result, title)
    fig.colorbar(sc, ax=axes[0], label="commanded speed (m/s)", shrink=0.8)
    plot_speed_by_bound(axes[1], result)
    if belief:
        plot_friction(axes[2], course, result)
    fig.tight_layout()
    save_figure(fig, path)
