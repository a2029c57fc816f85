"""The paper's physical phenomena, asserted on real, seeded MuJoCo trials (issue 2, section 6).

Each test runs the trials the claim is about and checks the claim, not a number tuned to
pass: see docs/physics.md for the measured values behind each.
"""

from __future__ import annotations

import math

import pytest

from terrain_speed.sim.loop import LoopParams
from terrain_speed.trials import (
    FlatTrial,
    RampTrial,
    StoppingTrial,
    run_stopping_trial,
    run_trial,
)

PAPER_MUS = (1.0, 0.5, 0.09, 0.05, 0.009)
FAST = LoopParams(record_traces=False)


def _flat(turn_deg: float, mu: float, speed: float, delta: float = 4.0):
    return run_trial(FlatTrial(math.radians(turn_deg), mu, speed, delta_m=delta), loop=FAST)


@pytest.mark.slow
@pytest.mark.parametrize("mu", PAPER_MUS)
@pytest.mark.parametrize("turn_deg", range(0, 166, 15))
def test_slow_speed_completes_every_turn_on_every_mu(turn_deg, mu):
    """Paper V-B-2: 'always able to reach the goal at the minimum tested speed of 0.2 m/s'."""
    result = _flat(turn_deg, mu, 0.2)
    assert result.success, result.metrics()


@pytest.mark.slow
def test_deviation_at_top_speed_grows_as_friction_falls():
    # delta = 20 m (abort at 21 m) lets the slide-outs on ice show their real size.
    devs = {mu: _flat(90, mu, 2.0, delta=20.0).max_deviation_m for mu in PAPER_MUS}
    # From mu = 0.5 down the growth is monotone; mu = 1.0 vs 0.5 is documented in physics.md
    # (skid-steer scrub resists yawing more on grippy ground), so it is compared to low mu.
    low = (0.5, 0.09, 0.05, 0.009)
    assert all(devs[a] < devs[b] for a, b in zip(low[:-1], low[1:], strict=True)), devs
    assert devs[1.0] < devs[0.09], devs


@pytest.mark.slow
def test_sharp_turn_at_top_speed_on_low_friction_breaks_one_metre():
    result = _flat(135, 0.05, 2.0)
    assert result.max_deviation_m > 1.0


def _fastest_success(turn_deg: float, mu: float, delta: float, speeds: tuple[float, ...]) -> float:
    """Returns the fastest speed such that it and every slower one succeed within delta."""
    best = 0.0
    for v in speeds:
        r = _flat(turn_deg, mu, v, delta=delta)
        ok = r.reached_goal and not (r.flipped or r.stalled) and r.max_deviation_m <= delta
        if not ok:
            break
        best = v
    return best


@pytest.mark.slow
def test_fastest_safe_speed_falls_with_sharper_turns_and_lower_friction():
    speeds = (0.2, 0.4, 0.8, 1.2, 1.6, 2.0)
    best = {
        (turn, mu): _fastest_success(turn, mu, 1.0, speeds)
        for turn in (30, 150)
        for mu in (1.0, 0.09, 0.009)
    }
    for mu in (1.0, 0.09, 0.009):
        assert best[(150, mu)] <= best[(30, mu)], best
    for turn in (30, 150):
        assert best[(turn, 0.009)] <= best[(turn, 0.09)] <= best[(turn, 1.0)], best
    assert best[(150, 0.009)] < best[(30, 1.0)], best


@pytest.mark.slow
def test_a_minimum_speed_exists_uphill_and_some_ramps_cannot_be_climbed():
    slow = run_trial(RampTrial(0.5, 0.4, 0.09, 0.1))
    fast = run_trial(RampTrial(0.5, 0.4, 0.09, 2.0))
    assert slow.stalled and not slow.success
    assert fast.success
    never = [run_trial(RampTrial(1.5, 0.6, 0.09, v)) for v in (0.1, 1.0, 2.0)]
    assert not any(r.success for r in never)


@pytest.mark.slow
def test_a_maximum_speed_exists_downhill():
    slow = run_trial(RampTrial(1.5, -0.6, 1.0, 0.1))
    fast = run_trial(RampTrial(1.5, -0.6, 1.0, 2.0))
    assert slow.success
    assert fast.flipped


@pytest.mark.slow
def test_stopping_distance_from_top_speed_grows_as_friction_falls():
    dists = [run_stopping_trial(StoppingTrial(mu)).stopping_distance_m for mu in PAPER_MUS]
    assert all(a < b for a, b in zip(dists[:-1], dists[1:], strict=True)), dists
    # Coulomb friction: v^2 / (2 mu g), plus a few centimetres while the wheel servos spin
    # the wheels down (it matters only on grippy ground, where the distance is short).
    for mu, d in zip(PAPER_MUS, dists, strict=True):
        coulomb = 2.0**2 / (2 * mu * 9.81)
        assert coulomb * 0.98 <= d <= coulomb * 1.05 + 0.05, (mu, d, coulomb)


def test_verdict_follows_from_the_named_metrics():
    result = _flat(90, 0.5, 1.0)
    m = result.metrics()
    expected = (
        m["reached_goal"]
        and not m["deviation_violation"]
        and not m["flipped"]
        and not m["stalled"]
        and not m["wall_contact"]
    )
    assert m["success"] == expected
    assert m["deviation_violation"] == (m["max_deviation_m"] > m["deviation_m"])
    assert m["sim_steps"] > 0 and m["timestep_s"] > 0


def test_runs_are_deterministic():
    a = _flat(60, 0.09, 1.2)
    b = _flat(60, 0.09, 1.2)
    assert a.max_deviation_m == b.max_deviation_m
    assert a.sim_steps == b.sim_steps
