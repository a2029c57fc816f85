"""The planner's golden guard: every golden run does exactly what it did when recorded.

The runs are deterministic (MuJoCo, and the networks' seeded noise restarted at every reset),
so a refactor must reproduce every tick of every decision-trace and simulation column and
every field of the `run --json` summary. When a behaviour change is intended, re-record
(`make golden`) and say why in the commit; tests/golden/cases.py lists the runs.
"""

from __future__ import annotations

import json

import pytest
from golden import runner
from golden.cases import RECORD, Case, cases

RECORDED = json.loads(RECORD.read_text())["cases"]
CASES = cases()


def test_every_case_is_recorded() -> None:
    assert [c.name for c in CASES] == list(RECORDED)


def _first_change(got: dict, want: dict) -> str:
    for name in sorted(set(got) | set(want)):
        if name not in got or name not in want:
            return f"column {name}: only in the {'record' if name in want else 'run'}"
        g, w = got[name], want[name]
        if g["ticks"] != w["ticks"]:
            return f"column {name}: {g['ticks']} ticks, recorded {w['ticks']}"
        for k, (a, b) in enumerate(zip(g["chunks"], w["chunks"], strict=True)):
            if a != b:
                return f"column {name}: ticks {k * runner.CHUNK_TICKS}.. differ"
    return ""


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_golden_run_is_unchanged(case: Case) -> None:
    summary, traces = runner.run(case)
    want = RECORDED[case.name]
    assert summary == want["summary"]
    change = _first_change(runner.digest(traces), want["traces"])
    assert not change, change
