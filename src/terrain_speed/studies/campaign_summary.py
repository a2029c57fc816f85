"""A campaign's summary: counts by verdict, time against the best safe constant, and where
the time went.

The time ratio of a course is the planner's time over that of the course's best safe
constant speed, where both succeed. It is reported over every such course, and separately
over the courses whose best constant is the top speed (there the planner can at best tie)
and those that need a slower one.
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from terrain_speed.studies.run_summary import TOP_SPEED_MPS
from terrain_speed.studies.time_lost import add_up

_SPEED_TOL_MPS = 1e-6


def _spread(values: list[float], percentile: int, digits: int) -> dict[str, Any]:
    """Returns {n, median, p<percentile>} of `values`, rounded (None where there are none)."""
    key = f"p{percentile}"
    if not values:
        return {"n": 0, "median": None, key: None}
    return {
        "n": len(values),
        "median": round(statistics.median(values), digits),
        key: round(float(np.percentile(values, percentile)), digits),
    }


def _ratio_stats(ratios: list[float]) -> dict[str, Any]:
    """Returns {n, median, p90} of time ratios (None where there are none)."""
    return _spread(ratios, 90, 4)


def _count(runs: list[dict[str, Any]], key: str) -> int:
    return sum(1 for r in runs if r.get("metrics", {}).get(key))


def _overestimate_stats(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Returns {n, median, p95} of the runs' metres driven on an over-estimated mu (None
    where no run recorded a belief)."""
    metres = [r["mu_overestimate_m"] for r in runs if r.get("mu_overestimate_m") is not None]
    return _spread(metres, 95, 3)


def _felt_stats(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Returns {stretches, near, share} over the runs' `mu_bound_after_m`: how many stretches
    of one surface were driven 5 m or more, and in how many the bound was by then within a
    factor 2 of the ground's mu (share None where there were none)."""
    felt = [f for r in runs for f in (r.get("mu_bound_after_m") or [])]
    near = sum(1 for f in felt if f["near"])
    return {
        "stretches": len(felt),
        "near": near,
        "share": round(near / len(felt), 3) if felt else None,
    }


def _unsafe(r: dict[str, Any]) -> bool:
    m = r.get("metrics", {})
    return bool(
        m.get("flipped")
        or m.get("wall_contact")
        or m.get("deviation_violation")
        or r.get("untraversable_entry")
    )


def summarise(
    label: str, runs: list[dict[str, Any]], best: dict[str, dict[str, Any]]
) -> dict[str, Any]:
    """Returns the campaign summary of `runs` (campaign records) against `best` (the best
    safe constant per course; empty when not computed)."""
    ratios: dict[str, list[float]] = {"all": [], "top": [], "slower": []}
    failed = []
    finishable = finished_of_finishable = 0
    for r in runs:
        m = r.get("metrics", {})
        b = best.get(r["course"], {})
        if b.get("speed_mps") is not None:
            finishable += 1
            finished_of_finishable += bool(m.get("success"))
        if m.get("success") and b.get("time_s"):
            ratio = m["time_s"] / b["time_s"]
            top = b["speed_mps"] >= TOP_SPEED_MPS - _SPEED_TOL_MPS
            ratios["all"].append(ratio)
            ratios["top" if top else "slower"].append(ratio)
        if not m.get("success"):
            why = r["error"] or m.get("abort_reason", "")
            failed.append(
                {
                    "course": r["course"],
                    "why": why,
                    "ramp": r.get("untraversable_entry"),
                    "unsafe": _unsafe(r),
                    "mu_overestimate_entry": r.get("mu_overestimate_entry"),
                }
            )
    return {
        "planner": label,
        "courses": len(runs),
        "succeeded": _count(runs, "success"),
        "flips": _count(runs, "flipped"),
        "wall_contacts": _count(runs, "wall_contact"),
        "deviation_violations": _count(runs, "deviation_violation"),
        "stalls": _count(runs, "stalled"),
        "timeouts": _count(runs, "timed_out"),
        "halted": _count(runs, "halted"),
        "untraversable_entries": sum(1 for r in runs if r.get("untraversable_entry")),
        "unsafe": sum(1 for r in runs if _unsafe(r)),
        "errors": sum(1 for r in runs if r["error"]),
        "courses_with_safe_constant": finishable,
        "finished_of_those": finished_of_finishable,
        "time_ratio_n": len(ratios["all"]),
        "median_time_ratio_vs_best_constant": _ratio_stats(ratios["all"])["median"],
        "time_ratio_top_speed_courses": _ratio_stats(ratios["top"]),
        "time_ratio_slower_courses": _ratio_stats(ratios["slower"]),
        "time_lost_s": add_up([r.get("time_lost_s", {}) for r in runs]),
        "mu_overestimate_m": _overestimate_stats(runs),
        "mu_bound_after_m": _felt_stats(runs),
        "failed": failed,
    }


def markdown_row(course_set: str, s: dict[str, Any]) -> str:
    """Returns one row of `markdown_table` for the summary `s` of a course set."""
    top, slow = s.get("time_ratio_top_speed_courses", {}), s.get("time_ratio_slower_courses", {})
    share = (
        f"{s['finished_of_those']}/{s['courses_with_safe_constant']}"
        if s.get("courses_with_safe_constant")
        else "-"
    )

    def fmt(v: Any) -> str:
        return "-" if v is None else f"{v:.3f}"

    cells = [
        course_set,
        s["planner"],
        str(s["courses"]),
        str(s["succeeded"]),
        share,
        f"{s['flips']}/{s['wall_contacts']}/{s['deviation_violations']}/"
        f"{s['untraversable_entries']}",
        f"{fmt(top.get('median'))} ({top.get('n', 0)})",
        fmt(top.get("p90")),
        f"{fmt(slow.get('median'))} ({slow.get('n', 0)})",
        _overestimate_cell(s.get("mu_overestimate_m", {})),
        _felt_cell(s.get("mu_bound_after_m", {})),
    ]
    return "| " + " | ".join(cells) + " |"


def _overestimate_cell(stats: dict[str, Any]) -> str:
    """Returns "median / p95" of the metres driven on an over-estimated mu ("-": no belief)."""
    if not stats.get("n"):
        return "-"
    return f"{stats['median']:.1f} / {stats['p95']:.1f}"


def _felt_cell(stats: dict[str, Any]) -> str:
    """Returns "near / stretches" of the bounds judged 5 m onto a surface ("-": none)."""
    if not stats.get("stretches"):
        return "-"
    return f"{stats['near']}/{stats['stretches']}"


TABLE_HEADER = (
    "| courses | planner | n | finished | finished / constant-finishable "
    "| flip/wall/δ/untrav. | ratio, top-speed courses: median (n) | p90 "
    "| ratio, slower courses: median (n) | m on over-estimated μ: median / p95 "
    "| bound within 2x of μ 5 m onto a surface |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|"
)


def markdown_table(rows: list[tuple[str, dict[str, Any]]]) -> str:
    """Returns the campaign results table: one row per (course set, summary)."""
    return "\n".join([TABLE_HEADER, *(markdown_row(name, s) for name, s in rows)])


UNSAFE_HEADER = (
    "| courses | planner | course | verdict | δ (m) | came onto μ (planned → ground) "
    "| at speed (m/s) | stop in (m) | tightest turn radius (m) |\n"
    "|---|---|---|---|---|---|---|---|---|"
)


def unsafe_table(
    rows: list[tuple[str, dict[str, Any]]], deltas: dict[tuple[str, str], float]
) -> str:
    """Returns a row per unsafe run of the summaries: where it last came onto ground more
    slippery than planned (its `mu_overestimate_entry`) and what that mu allows from the
    speed it came with, against the course's delta (`deltas`, keyed (set, course file))."""
    lines = [UNSAFE_HEADER]
    for course_set, s in rows:
        for f in s.get("failed", []):
            if not f.get("unsafe"):
                continue
            e = f.get("mu_overestimate_entry") or {}
            delta = deltas.get((course_set, f["course"]))
            cells = [
                course_set,
                s["planner"],
                f["course"],
                f["why"] or "δ violation",
                "-" if delta is None else f"{delta:.2f}",
                f"{e['mu_planned']:g} → {e['mu_ground']:g}" if e else "-",
                f"{e['speed_mps']:.2f}" if e else "-",
                f"{e['stop_m']:.2f}" if e else "-",
                f"{e['turn_radius_m']:.2f}" if e else "-",
            ]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
