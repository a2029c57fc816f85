"""The alignment check of eq. (4) (`planning.alignment`): the gate, the counter and its
hold, and the friction rule's wider epsilon."""

from __future__ import annotations

import math

import pytest
from fakes import G_MPS2, STRAIGHT, AnalyticModels, course_of, observation, reset_planner

from terrain_speed.planning import AdaptivePlanner, params_with
from terrain_speed.planning.alignment import alignment_gate, friction_eps_rad


def test_alignment_gate_holds_a_faster_speed_and_never_a_slower_one():
    assert alignment_gate(2.0, 1.0, aligned_ticks=3, required_ticks=10) == (1.0, True)
    assert alignment_gate(2.0, 1.0, aligned_ticks=10, required_ticks=10) == (2.0, False)
    assert alignment_gate(0.5, 1.0, aligned_ticks=0, required_ticks=10) == (0.5, False)


def test_alignment_check_delays_speeding_up_and_trace_says_why():
    # Eq. 4 as the paper has it (one epsilon): the friction rule is tested below.
    params = params_with(["traction_accel_share=inf", "alignment_eps_rule=fixed"])
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = reset_planner(planner, course_of(STRAIGHT))
    n_a = planner.params.alignment.ticks
    # Parked, lined up with the path: not mid-swing, so the first tick may speed up.
    assert planner(observation(0.0, 0.0, 0.0, path, t=0.0))[0] == 2.0
    planner.rolling_start(0.5)  # as if braked for a turn just passed
    # Misaligned by more than epsilon: the counter restarts and the speed is held...
    planner(observation(1.0, 0.0, 0.5, path, t=0.02))
    trace = planner.decision_trace()
    assert trace["aligned_ticks"][-1] == 0 and trace["bound"][-1] == "alignment_hold"
    assert trace["cmd_speed_mps"][-1] == 0.5 and "tick" in trace["why"][-1]
    # ...until it has been aligned for n_a consecutive ticks.
    vs = [planner(observation(1.0, 0.0, 0.0, path, t=0.04 + 0.02 * k))[0] for k in range(n_a)]
    assert vs[:-1] == [0.5] * (n_a - 1) and vs[-1] == 2.0
    assert planner.decision_trace()["bound"][-1] == "flat"


@pytest.mark.parametrize("mu, rises", [(1.0, True), (0.02, False)])
def test_friction_eps_counts_as_aligned_what_the_tyres_can_correct(mu, rises):
    # 0.3 rad off: outside the fixed epsilon (0.1 rad). Pure pursuit's correction at speed v
    # asks gain * v * 0.3 of lateral acceleration: on mu 1 far less than the tyres give, so
    # eq. 4 passes after n_a ticks; on mu 0.02 not, and the speed stays held.
    course = course_of(STRAIGHT, mu=mu)
    for rule in ("fixed", "friction"):
        params = params_with([f"alignment_eps_rule={rule}"])
        planner = AdaptivePlanner(AnalyticModels(), params)
        (path,) = reset_planner(planner, course)
        planner(observation(1.0, 0.0, 0.0, path, t=0.0))
        # As if a turn just passed had braked it and left it swinging (the count restarted).
        planner.rolling_start(0.2)
        n_a = params.alignment.ticks
        vs = [
            planner(observation(1.0, 0.0, 0.3, path, t=0.02 * (k + 1)))[0] for k in range(n_a + 1)
        ]
        assert vs[: n_a - 1] == [0.2] * (n_a - 1)
        assert (vs[-1] > 0.2) == (rises and rule == "friction"), (rule, vs)
    # The rule's epsilon (eq. 4 passes within the fixed one too): the correction's lateral
    # acceleration within sqrt(1 - 0.5^2) mu g, gain * v * e <= that ...
    planner = AdaptivePlanner(AnalyticModels(), params_with(["alignment_eps_rule=friction"]))
    (path,) = reset_planner(planner, course)
    on_path = observation(1.0, 0.0, 0.0, path)
    terrain, delta = planner.terrain(0), planner.delta_flat_m
    eps = friction_eps_rad(terrain, 10, 2.0, on_path, delta, planner.params)
    room = planner.delta_flat_m
    assert eps == pytest.approx(min(math.sqrt(0.75) * mu * G_MPS2 / 4.0, 2.0 * room / 2.0))
    # ... and the drift while correcting, v e / gain, within the room left beside the path.
    beside = observation(1.0, 0.5 * room, 0.0, path)
    slow = friction_eps_rad(terrain, 10, 0.1, beside, delta, planner.params)
    assert slow == pytest.approx(min(math.sqrt(0.75) * mu * G_MPS2 / 0.2, 2.0 * 0.5 * room / 0.1))


@pytest.mark.parametrize("rule, mu", [("fixed", 1.0), ("friction", 0.05)])
def test_a_vehicle_parked_off_heading_waits_for_eq_4(rule, mu):
    # 0.5 rad off at rest: eq. 4 holds it with one epsilon; the friction rule holds it where
    # pursuit's correction at the speed asked would slip (mu 0.05).
    planner = AdaptivePlanner(AnalyticModels(), params_with([f"alignment_eps_rule={rule}"]))
    (path,) = reset_planner(planner, course_of(STRAIGHT, mu=mu))
    assert planner(observation(0.0, 0.0, 0.5, path))[0] == 0.0
    assert planner.decision_trace()["bound"][-1] == "alignment_hold"
