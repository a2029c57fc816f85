"""The braking envelope (`planning.envelope`): the backward pass, braking per stretch
before ice, the arc speed, the goal stop and the turn reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import (
    AnalyticModels,
    ArcModels,
    command_at,
    course_of,
    envelope_at,
    observation,
    reset_planner,
    zoned_course_of,
)

from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.planning.envelope import braking_envelope, envelope_bound_mps


def test_braking_envelope_is_the_least_speed_that_still_brakes_in_time():
    grid = np.array([0.0, math.pi])
    curve = np.array([2.0, 0.2])  # turn speed falls linearly with theta
    theta = np.array([0.0, 0.0, math.pi / 2, math.pi])
    ahead = np.array([0.0, 1.0, 5.0, 9.0])
    v, k = braking_envelope(np.interp(theta, grid, curve), ahead, decel_mps2=0.1, margin_m=1.0)
    allowed = np.sqrt(np.array([2.0, 2.0, 1.1, 0.2]) ** 2 + 2 * 0.1 * np.array([0, 0, 4, 8]))
    # The sharp far turn binds, not the gentler near one: [2, 2, 1.42, 1.28].
    assert k == int(np.argmin(allowed)) == 3 and v == pytest.approx(allowed.min())
    # Within the margin the turn speed itself holds; the current point counts (ahead 0).
    v_now, k_now = braking_envelope(np.array([0.2, 2.0]), np.array([0.0, 3.0]), 1.0, 1.0)
    assert (v_now, k_now) == (pytest.approx(0.2), 0)
    assert envelope_bound_mps(1.0, 0.5, 2.0, 1.0) == 1.0  # inside the margin: the bound
    assert envelope_bound_mps(1.0, 3.0, 2.0, 1.0) == pytest.approx(math.sqrt(1.0 + 8.0))


def test_braking_envelope_with_a_deceleration_per_point_is_the_backward_pass():
    rng = np.random.default_rng(0)
    for _ in range(20):
        n = int(rng.integers(2, 60))
        ahead = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.5, n - 1)])
        v_turn = rng.uniform(0.1, 2.0, n)
        decel = rng.uniform(0.05, 8.0, n)  # from point k to point k + 1
        # Backward pass: the fastest speed at k that brakes to every later limit in time.
        v_sq = v_turn**2
        for k in range(n - 2, -1, -1):
            v_sq[k] = min(v_sq[k], v_sq[k + 1] + 2.0 * decel[k] * (ahead[k + 1] - ahead[k]))
        v, k_bind = braking_envelope(v_turn, ahead, decel, margin_m=0.0)
        assert v == pytest.approx(math.sqrt(v_sq[0]))
        assert v == pytest.approx(
            math.sqrt(v_turn[k_bind] ** 2 + 2 * (np.sum(decel[:k_bind] * np.diff(ahead)[:k_bind])))
        )
        # One deceleration everywhere: the same as the scalar form, with a margin too.
        for margin in (0.0, 0.7):
            same = braking_envelope(v_turn, ahead, np.full(n, 1.3), margin)
            assert same[0] == pytest.approx(braking_envelope(v_turn, ahead, 1.3, margin)[0])


def _grip_then_ice(corner_x: float, ice_from_x: float):  # type: ignore[no-untyped-def]
    """mu 1 up to `ice_from_x`, mu 0.02 after; a 90 deg corner at `corner_x` (delta 1 m)."""
    ice = [[ice_from_x, -5], [60, -5], [60, 40], [ice_from_x, 40]]
    return zoned_course_of([[0, 0], [corner_x, 0], [corner_x, 30]], ice)


def test_the_envelope_brakes_on_grip_at_grips_rate_before_ice():
    # A corner on ice 14 m ahead: "lowest" brakes from here at the ice's rate (its
    # envelope allows sqrt(v_turn^2 + 2 a_ice (d - reach)) < 2 m/s), "per_point" brakes on
    # the grip up to the ice at the grip's rate, so it may still drive at the top speed.
    course = _grip_then_ice(corner_x=24.0, ice_from_x=18.0)
    p, models = PlannerParams(), AnalyticModels()
    a_ice = p.braking.safety_factor * models.braking_decel_mps2(0.02)
    v_ice = models.flat_max_speed(0.02, math.pi / 2, 1.0).value_mps
    lowest = envelope_at(course, 10.0, "lowest")
    assert lowest == pytest.approx(math.sqrt(v_ice**2 + 2 * a_ice * (14.0 - p.envelope_reach_m)))
    assert lowest < 2.0 == envelope_at(course, 10.0, "per_point")
    # On the ice both read the same friction and allow the same.
    assert envelope_at(course, 20.0, "per_point") == pytest.approx(
        envelope_at(course, 20.0, "lowest")
    )
    # At the ice's edge "per_point" allows no more than braking on ice to the corner.
    edge = envelope_at(course, 18.0, "per_point")
    assert edge <= math.sqrt(v_ice**2 + 2 * a_ice * (6.0 - p.envelope_reach_m)) + 1e-9


def _bend_course(kind: str):  # type: ignore[no-untyped-def]
    """mu 0.05, open, delta 0.5 m: 20 m straight along x, then a 90 deg left turn (a sharp
    corner, or an arc of 8 m radius in waypoints 0.1 m apart), or a sine of amplitude 2 m and
    wavelength 8 m (bends both ways, down to a radius of 0.8 m)."""
    if kind == "corner":
        pts = [[0.0, 0.0], [20.0, 0.0], [20.0, 15.0]]
    elif kind == "arc":
        a = np.linspace(0.0, math.pi / 2, 126)
        arc = np.c_[20.0 + 8.0 * np.sin(a), 8.0 - 8.0 * np.cos(a)]
        pts = [[0.0, 0.0], *arc.round(4).tolist(), [28.0, 23.0]]
    else:
        x = np.arange(20.0, 44.0, 0.1)
        pts = [[0.0, 0.0], *np.c_[x, 2.0 * np.sin((x - 20.0) * 2 * math.pi / 8)].round(4).tolist()]
    return course_of([{"name": "p", "waypoints": pts}], 0.05, 0.5)


@pytest.mark.parametrize(
    ("kind", "at_m", "off_rad", "faster"),
    [("arc", 22.0, 0.0, True), ("arc", 22.0, 0.3, False), ("corner", 19.5, 0.0, False),
     ("sine", 22.0, 0.0, False)],
)  # fmt: skip
def test_arc_speed_takes_an_arc_at_the_arc_tables_speed_and_nothing_else(
    kind, at_m, off_rad, faster
):
    # On the 8 m arc the analytic flat speeds of the turn still to come bind at 1.89 m/s; the
    # arc table (here: 1.97 m/s on every bend of 1 m or more) takes over on the arc. A sharp
    # corner, a heading off the path (a turn of its own) and a sine's bends both ways (the
    # tightest 0.8 m, with a bend the other way before it) keep the sharp corner's speed.
    course = _bend_course(kind)
    commands = []
    for arc_speed in (False, True):
        planner = AdaptivePlanner(ArcModels(1.97), params_with([f"arc_speed={arc_speed}"]))
        (path,) = reset_planner(planner, course)
        planner.rolling_start(2.0)
        i = int(np.searchsorted(path.s_m, at_m))
        x, y = path.points_m[i]
        speed, _ = planner(observation(x, y, float(path.heading_rad[i]) + off_rad, path, v=2.0))
        commands.append(speed)
    assert commands[0] < 1.9
    if faster:
        assert commands[1] == pytest.approx(1.97)
    else:
        assert commands[1] == pytest.approx(commands[0])


@pytest.mark.parametrize("room", ["goal", "corridor"])
def test_brakes_so_it_could_stop_by_the_goal(room: str):
    # On mu 0.01 1 m before the goal: "goal" stops at the goal, "corridor" within the
    # corridor past it (delta 1 m here, as the flat model is asked, no walls).
    params = params_with([f"envelope.goal_room={room}"])
    assert params.envelope.stop_at_goal
    planner = AdaptivePlanner(AnalyticModels(), params)
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]]}], mu=0.01)
    (path,) = reset_planner(planner, course)
    planner.rolling_start(2.0)
    near = command_at(planner, path, 29.0, 0.0, 1.0)  # 1 m before the goal
    a = params.braking.safety_factor * AnalyticModels().braking_decel_mps2(0.01)
    room_m = course.deviation_m if room == "corridor" else 0.0
    assert near == pytest.approx(math.sqrt(2.0 * a * (1.0 + room_m)), rel=1e-6)
    far = AdaptivePlanner(AnalyticModels(), params)
    (path_far,) = reset_planner(
        far, course_of([{"name": "p", "waypoints": [[0, 0], [300, 0]]}], mu=0.01)
    )
    far.rolling_start(2.0)
    assert command_at(far, path_far, 29.0, 0.0, 1.0) > near
    # At (or, with a noisy pose, past) the path's end it still creeps on into the goal radius.
    if room == "goal":
        planner.rolling_start(0.2)
        assert command_at(planner, path, 30.0, 0.0, 0.2) == pytest.approx(
            params.alignment.creep_mps
        )


@pytest.mark.parametrize(("reference", "turn_deg"), [("yaw", 45.0), ("yaw_and_path", 90.0)])
def test_a_yaw_swung_into_the_next_turn_does_not_hide_it(reference: str, turn_deg: float):
    # A 90 degree corner 3 m ahead on mu 0.05; the vehicle's yaw points half-way into it.
    # Against the yaw alone both legs look 45 degrees off (and the nearer one binds);
    # against the path too, the corner is 90 degrees and it binds.
    course = course_of([{"name": "p", "waypoints": [[0, 0], [3, 0], [3, 10]]}], mu=0.05)
    planner = AdaptivePlanner(AnalyticModels(), params_with([f"turn_reference={reference}"]))
    path = reset_planner(planner, course)[0]
    planner(observation(0.0, 0.0, math.radians(45.0), path))
    trace = planner.decision_trace()
    assert math.degrees(trace["theta_rad"][-1]) == pytest.approx(turn_deg, abs=2.0)
