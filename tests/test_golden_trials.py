"""The physics the shipped models were trained on has not drifted.

A sample of the seed sweeps' trials (tests/data/golden_trials.json, taken from the data the
shipped models in src/terrain_speed/models were trained on) is re-run: each must end as it
did then. A change to the vehicle, scene, contact settings, loop or pursuit that moves these
outcomes also moves the labels, so the sweeps must be re-run and the models retrained
(`terrain-speed demo` does both; then `terrain-speed train ... --out src/terrain_speed/models`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from terrain_speed.data.sweep import SWEEP_LOOP
from terrain_speed.trials import FlatTrial, RampTrial, run_trial

GOLDEN = json.loads((Path(__file__).parent / "data" / "golden_trials.json").read_text())


def _check(result, expected):
    assert result.success == expected["success"]
    assert result.flipped == expected["flipped"]
    assert result.stalled == expected["stalled"]
    # MuJoCo is deterministic on one build; a few mm of slack for other CPUs' float order.
    assert result.max_deviation_m == pytest.approx(expected["max_deviation_m"], abs=0.02)


@pytest.mark.parametrize(
    "t", GOLDEN["flat"], ids=lambda t: f"{t['turn_deg']}deg-{t['mu']}-{t['speed_mps']}"
)
def test_flat_trial_outcome_unchanged(t):
    trial = FlatTrial(math.radians(t["turn_deg"]), t["mu"], t["speed_mps"], delta_m=t["delta_m"])
    _check(run_trial(trial, loop=SWEEP_LOOP), t)  # exactly as the sweep ran it


@pytest.mark.parametrize(
    "t",
    GOLDEN["ramp"],
    ids=lambda t: f"{t['length_m']}m-{t['angle_rad']}-{t['mu']}-{t['speed_mps']}",
)
def test_ramp_trial_outcome_unchanged(t):
    trial = RampTrial(t["length_m"], t["angle_rad"], t["mu"], t["speed_mps"], delta_m=t["delta_m"])
    _check(run_trial(trial, loop=SWEEP_LOOP), t)  # exactly as the sweep ran it
