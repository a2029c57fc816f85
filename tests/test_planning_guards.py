"""The guards on the command (`planning.guards`): the traction limit, the stale-pose cap,
the observation checks, unpinning and the split-mu runaway; each alone and in the planner."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import (
    STRAIGHT,
    AnalyticModels,
    BrokenModels,
    command_at,
    course_of,
    observation,
    reset_planner,
    zoned_course_of,
)

from terrain_speed.control.controller import Observation
from terrain_speed.planning import AdaptivePlanner, PlannerParams, params_with
from terrain_speed.planning.guards import (
    Runaway,
    Unpin,
    halt_command_mps,
    observation_fault,
    stale_pose_cap,
    traction_limit_mps,
)
from terrain_speed.planning.settings import VEHICLE_TRACK_M
from terrain_speed.planning.terrain import split_mu_at
from terrain_speed.planning.trace import BOUND_RUNAWAY
from terrain_speed.studies.faults import FaultyObservation
from terrain_speed.world.course import build_course, parse_course
from terrain_speed.world.geometry import ResampledPath


def test_the_traction_ramp_rises_slower_while_eq4_withholds_a_speed_up():
    """Target 1.5 m/s held by eq. 4 (heading 0.5 rad off), command and speed at 0.5 on mu 1:
    the ramp rises by `misaligned_ramp_share` of one tick's mu g (0.196 m/s at share 1)."""
    course = course_of([{"name": "p", "waypoints": [[0, 0], [30, 0]]}], 1.0, 3.0)
    tick = 9.81 * 0.02
    for share in (1.0, 0.5, 0.0):
        planner = AdaptivePlanner(AnalyticModels(), params_with([f"misaligned_ramp_share={share}"]))
        (path,) = reset_planner(planner, course)
        command_at(planner, path, 2.0, 0.5, 0.5)  # the first tick passes eq. 4 parked
        planner.rolling_start(0.5, target_mps=1.5)
        v = command_at(planner, path, 2.0, 0.5, 0.5)
        assert planner.decision_trace()["bound"][-1] in ("alignment_hold", "traction")
        assert v == pytest.approx(0.5 + share * tick), share
    with pytest.raises(ValueError, match="misaligned_ramp_share"):
        params_with([f"misaligned_ramp_share={1.5}"])


@pytest.mark.parametrize("mu", [1.0, 0.1])
def test_the_command_rises_at_most_mu_g_and_falls_at_once(mu):
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT, mu=mu))
    vs = [planner(observation(1.0, 0.0, 0.0, path, t=0.02 * k))[0] for k in range(5)]
    step = planner.params.traction.accel_share * mu * 9.81 * planner.params.control_dt_s
    assert np.diff([0.0, *vs]) == pytest.approx([step] * 5)
    trace = planner.decision_trace()
    assert trace["bound"][-1] == "traction" and "mu g" in trace["why"][-1]
    slow = AdaptivePlanner(BrokenModels(0.5))  # every network says 0.5 m/s
    (path,) = reset_planner(slow, course_of(STRAIGHT, mu=mu))
    slow.rolling_start(2.0)  # as if at top speed: the lower speed is taken at once
    assert slow(observation(1.0, 0.0, 0.0, path))[0] == pytest.approx(0.5)


def test_eq_4_holds_the_target_and_the_ramp_goes_on_to_it():
    """Once eq. 4 has let the target rise, misaligned ticks hold the target, not the ramp:
    under odometry noise eq. 4 passes for single ticks, and holding the ramping command
    would let it rise by one tick's worth per pass."""
    planner = AdaptivePlanner(AnalyticModels())
    (path,) = reset_planner(planner, course_of(STRAIGHT, mu=0.1))
    step = planner.params.traction.accel_share * 0.1 * 9.81 * planner.params.control_dt_s
    vs = [planner(observation(1.0, 0.0, 0.0, path))[0]]  # parked and aligned: the target is 2 m/s
    for k in range(9):
        yaw = 0.5 if k % 2 == 0 else 0.0  # misaligned every other tick
        vs.append(planner(observation(1.0, 0.0, yaw, path, t=0.02 * (k + 1)))[0])
    assert np.diff([0.0, *vs]) == pytest.approx([step] * 10)
    # The ramp starts from the measured speed when the vehicle is faster than the command.
    fast = planner(observation(1.0, 0.0, 0.0, path, t=0.3, v=1.0))[0]
    assert fast == pytest.approx(1.0 + step)


def test_the_traction_limit_reads_the_lowest_mu_under_the_tyres():
    """A vehicle whose centre has just left an icy patch still has its rear tyres on it."""
    ice = {"friction": 0.05, "polygon": [[0, -2], [5, -2], [5, 2], [0, 2]]}
    course = build_course(
        parse_course(
            {
                "name": "t",
                "friction": 1.0,
                "deviation_m": 1.0,
                "walls": False,
                "paths": STRAIGHT,
                "zones": [ice],
            }
        )
    )
    dt = PlannerParams().control_dt_s
    for x, mu in ((5.1, 0.05), (5.5, 1.0)):  # 0.1 m past the patch: rear tyres on it
        planner = AdaptivePlanner(AnalyticModels())
        (path,) = reset_planner(planner, course)
        v = planner(observation(x, 0.0, 0.0, path))[0]
        assert v == pytest.approx(mu * 9.81 * dt), x


def test_standing_still_under_a_command_caps_the_yaw_rate_for_a_while():
    """Pinned (a turn's inner wheels braking on grip, the outer ones spinning on ice): after
    1 s without moving under >= 0.2 m/s, |omega| is capped so the inner wheels turn at half
    the speed, for 1 s; a vehicle that moves is never capped."""
    course = course_of([{"name": "p", "waypoints": [[0, 0], [0.5, 0], [0.5, 20]]}], 1.0, 3.0)
    planner = AdaptivePlanner(AnalyticModels())
    path = reset_planner(planner, course)[0]
    # Beside the corner, facing away from the path: pursuit asks for a hard turn.
    caps = []
    for tick in range(150):
        v, w = planner(observation(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.0))
        caps.append((v, w))
    speeds = [v for v, _ in caps]
    assert max(speeds) >= 0.2  # the creep keeps a command on while it stands still
    limited = [
        i
        for i, (v, w) in enumerate(caps)
        if v > 0 and abs(w) == pytest.approx(2.0 * 0.5 * v / VEHICLE_TRACK_M)
    ]
    assert limited and 45 <= limited[0] <= 110, limited[:3]
    assert any("unpin" in e for e in planner.decision_trace()["events"])
    # Moving: never capped.
    planner = AdaptivePlanner(AnalyticModels())
    path = reset_planner(planner, course)[0]
    for tick in range(150):
        planner(observation(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.3))
    assert not any("unpin" in e for e in planner.decision_trace()["events"])


@pytest.mark.parametrize("split", [True, False])
def test_grinding_on_split_mu_counts_as_standing_still(split: bool):
    """Creeping at 0.08 m/s (over the 0.05 m/s of standing still, under half the command)
    without turning: on split mu that is grinding and is unpinned; on uniform mu it is not
    (a creeping vehicle lags its command on ice too)."""
    zone = {"friction": 0.05, "polygon": [[-3, 0], [3, 0], [3, 2], [-3, 2]]}
    spec = {
        "name": "t",
        "friction": 1.0,
        "deviation_m": 3.0,
        "zones": [zone] if split else [],
        "paths": [{"name": "p", "waypoints": [[0, 0], [0.5, 0], [0.5, 20]]}],
    }
    planner = AdaptivePlanner(AnalyticModels())
    path = reset_planner(planner, build_course(parse_course(spec)))[0]
    for tick in range(150):  # facing away from the path: a hard turn asked, none made
        planner(observation(0.0, 0.0, math.pi, path, t=0.02 * tick, v=0.08))
    unpinned = any("unpin" in e for e in planner.decision_trace()["events"])
    assert unpinned == split


def _edge_course(zone_mu: float):  # type: ignore[no-untyped-def]
    """Floor mu 0.03; a zone of `zone_mu` under the right track of a vehicle driving along y=0."""
    zone = [[0, -0.05], [30, -0.05], [30, -3], [0, -3]]
    return zoned_course_of([[0, 0], [30, 0]], zone, floor_mu=0.03, zone_mu=zone_mu, delta=2.0)


@pytest.mark.parametrize(
    ("zone_mu", "speed_mps", "last_speed_mps", "stops"),
    [
        (0.6, 0.9, 0.85, True),  # split mu, 0.4 m/s over the command and speeding up
        (0.03, 0.9, 0.85, False),  # the same on uniform mu (no zone to speak of)
        (0.6, 0.9, 0.95, False),  # over the command but slowing: braking to it
        (0.6, 0.75, 0.7, False),  # speeding up, but within the excess of the command
        (0.6, -0.4, -0.35, True),  # backwards (the grippy inner track turning back) and falling
        (0.6, -0.2, -0.15, False),  # backwards, but slower than the excess
    ],
)
def test_a_vehicle_pushed_faster_than_commanded_on_split_mu_stops(
    zone_mu, speed_mps, last_speed_mps, stops
):
    params = PlannerParams()
    course = _edge_course(zone_mu)
    events: list[str] = []
    guard = Runaway(params, lambda o: split_mu_at(course, o.x_m, o.y_m, o.yaw_rad), events.append)

    def at(v: float) -> Observation:
        return Observation(0.0, 5.1, 0.0, 0.0, 0.0, v, 51, 0.0)

    why = guard.check(
        at(speed_mps), previous_mps=0.5, last_speed_mps=last_speed_mps, on_ramp=lambda: False
    )
    assert bool(why) is stops
    if not stops:
        return
    assert "runaway" in events[-1]
    # Stopped for runaway.stop_s whatever it then measures, then it goes on.
    ticks = round(params.runaway.stop_s / params.control_dt_s)
    for _ in range(ticks - 1):
        assert guard.check(at(0.3), 0.0, 0.3, on_ramp=lambda: False)
    assert guard.check(at(0.0), 0.0, 0.3, on_ramp=lambda: False) == ""
    # Off split mu, or on a ramp (where gravity may push), it never fires.
    assert guard.check(at(speed_mps), 0.5, last_speed_mps, on_ramp=lambda: True) == ""


def test_the_planner_stops_for_a_runaway_and_then_goes_on():
    params = PlannerParams()
    planner = AdaptivePlanner(AnalyticModels(), params)
    (path,) = reset_planner(planner, _edge_course(0.6))
    planner(observation(5.0, 0.0, 0.0, path, v=0.0))
    planner.rolling_start(0.5)
    v, w = planner(observation(5.1, 0.0, 0.0, path, v=0.9))  # pushed 0.4 m/s over the command
    trace = planner.decision_trace()
    assert (v, w) == (0.0, 0.0) and trace["bound"][-1] == BOUND_RUNAWAY
    ticks = round(params.runaway.stop_s / params.control_dt_s)
    for _ in range(ticks - 1):
        assert planner(observation(5.1, 0.0, 0.0, path, v=0.3))[0] == 0.0
    assert planner(observation(5.1, 0.0, 0.0, path, v=0.0))[0] > 0.0


# --- each guard alone ----------------------------------------------------------------------
DT_S = PlannerParams().control_dt_s


@pytest.mark.parametrize(
    ("previous_mps", "speed_mps", "mu", "share", "expected_mps"),
    [
        (0.5, 0.3, 1.0, 1.0, 0.5 + 9.81 * DT_S),  # from the last command: one tick of mu g
        (0.5, 1.0, 1.0, 1.0, 1.0 + 9.81 * DT_S),  # from the measured speed, when higher
        (0.5, 0.3, 0.1, 1.0, 0.5 + 0.981 * DT_S),  # the friction under the tyres sets it
        (0.5, 0.3, 1.0, 0.5, 0.5 + 0.5 * 9.81 * DT_S),  # eq. 4 withholding: half the rate
        (0.5, 0.3, 1.0, 0.0, 0.5),  # share 0 holds the command
    ],
)
def test_traction_limit_rises_by_a_share_of_mu_g_per_tick(
    previous_mps, speed_mps, mu, share, expected_mps
):
    limit = traction_limit_mps(previous_mps, speed_mps, mu, share, PlannerParams())
    assert limit == pytest.approx(expected_mps, rel=1e-12)


def test_traction_limit_scales_with_accel_share_and_an_unlimited_one_holds_at_share_0():
    double = params_with(["traction.accel_share=2"])
    assert traction_limit_mps(0.5, 0.0, 1.0, 1.0, double) == pytest.approx(0.5 + 2 * 9.81 * DT_S)
    unlimited = params_with(["traction.accel_share=inf"])
    assert traction_limit_mps(0.5, 0.0, 1.0, 1.0, unlimited) == math.inf
    assert traction_limit_mps(0.5, 0.0, 1.0, 0.0, unlimited) == 0.5  # not 0 x inf = nan


@pytest.mark.parametrize(
    ("age_s", "overrides", "cap_mps"),
    [
        (0.0, (), 2.0),
        (0.125, (), 1.5),
        (0.25, (), 1.0),  # half the stop age: half the top speed
        (0.5, (), 0.0),  # the stop age: stopped
        (2.0, (), 0.0),  # never below 0
        (0.25, ("stale_pose.stop_age_s=1",), 1.5),
        (0.25, ("top_speed_mps=1",), 0.5),
    ],
)
def test_stale_pose_cap_falls_linearly_to_a_stop_at_the_stop_age(age_s, overrides, cap_mps):
    assert stale_pose_cap(age_s, params_with(list(overrides))) == pytest.approx(cap_mps)


_PATH = ResampledPath.from_waypoints(np.array([[0.0, 0.0], [30.0, 0.0]]), 0.1)  # 301 points


def _seen(
    x: float = 1.0, yaw: float = 0.0, v: float = 1.0, index: object = 10, age: object = None
) -> Observation:
    if age is None:
        return Observation(0.0, x, 0.0, 0.0, yaw, v, index, 0.0)  # type: ignore[arg-type]
    return FaultyObservation(0.0, x, 0.0, 0.0, yaw, v, index, 0.0, pose_age_s=age)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("obs", "fault"),
    [
        (_seen(), ""),
        (_seen(index=len(_PATH) - 1), ""),  # the last point
        (_seen(index=np.int64(5)), ""),  # a numpy index is an index
        (_seen(age=0.3), ""),  # old but usable: the stale-pose cap's business
        (_seen(x=math.nan), "pose not usable"),
        (_seen(yaw=math.inf), "pose not usable"),
        (_seen(index=len(_PATH)), "pose not usable"),  # one past the last point
        (_seen(index=-1), "pose not usable"),
        (_seen(index=3.0), "pose not usable"),  # not an index
        (_seen(v=math.nan), "speed not finite (nan)"),
        (_seen(x=math.nan, v=math.nan), "pose not usable"),  # the pose is checked first
        (_seen(age=math.nan), "pose age not usable (nan)"),
        (_seen(age=math.inf), "pose age not usable (inf)"),
        (_seen(age=-0.1), "pose age not usable (-0.1)"),
    ],
)
def test_observation_fault_names_what_cannot_be_used(obs: Observation, fault: str):
    found = observation_fault(obs, len(_PATH))
    assert found.startswith(fault) if fault else found == ""
    assert bool(found) is bool(fault)


def _standing(tick: int, v: float = 0.0) -> Observation:
    """The vehicle at rest (or moving at v) heading along x, at tick `tick`."""
    return Observation(tick * DT_S, 0.0, 0.0, 0.0, 0.0, v, 0, 0.0)


def test_unpin_caps_the_yaw_rate_after_after_s_standing_still_for_for_s():
    # 2 rad/s asked under 0.5 m/s: capped so the inner wheels turn at half the speed,
    # |omega| = 2 (1 - 0.5) 0.5 / track, from the tick that completes 1 s standing still,
    # for 1 s (50 ticks) whatever the vehicle does meanwhile, with the sign of the turn.
    p = PlannerParams()
    events: list[str] = []
    unpin = Unpin(p, lambda obs: False, events.append)
    still = round(p.unpin.after_s / DT_S)
    cap = 2.0 * (1.0 - p.unpin.inner_share) * 0.5 / VEHICLE_TRACK_M
    for tick in range(still - 1):
        assert unpin.yaw_rate(_standing(tick), 0.5, 2.0, 0.5, 2.0) == (2.0, "")
    assert events == []
    w, why = unpin.yaw_rate(_standing(still - 1), 0.5, 2.0, 0.5, 2.0)
    assert w == pytest.approx(cap) and why == f"standing still: yaw rate capped at {cap:.2f} rad/s"
    assert events == ["t=0.98 s: standing still under 0.50 m/s: unpin"]
    capped = round(p.unpin.for_s / DT_S)
    moving = [
        unpin.yaw_rate(_standing(still + k, v=0.3), 0.5, -2.0, 0.5, 2.0)[0]
        for k in range(capped - 1)
    ]
    assert moving == pytest.approx([-cap] * (capped - 1))
    assert unpin.yaw_rate(_standing(still + capped, v=0.3), 0.5, -2.0, 0.5, 2.0) == (-2.0, "")


def test_unpin_leaves_a_yaw_rate_within_the_cap_and_a_command_below_the_creep_alone():
    p = PlannerParams()
    unpin = Unpin(p, lambda obs: False, lambda text: None)
    still = round(p.unpin.after_s / DT_S)
    for tick in range(still):
        w, _ = unpin.yaw_rate(_standing(tick), 0.5, 0.1, 0.5, 0.1)
    assert w == 0.1  # unpinning, but 0.1 rad/s is within the cap
    creeping = Unpin(p, lambda obs: False, lambda text: None)  # under 0.1 m/s < the creep
    assert all(
        creeping.yaw_rate(_standing(tick), 0.1, 2.0, 0.1, 2.0) == (2.0, "")
        for tick in range(4 * still)
    )


@pytest.mark.parametrize("split", [True, False])
def test_unpin_counts_grinding_only_on_split_mu_and_from_the_second_tick(split: bool):
    # 0.08 m/s (moving, by the 0.05 m/s of standing still) under a 0.5 m/s command, not
    # turning under 2 rad/s: grinding on split mu. The first tick has no yaw rate to judge
    # (no last yaw), so the count completes a tick late.
    p = PlannerParams()
    unpin = Unpin(p, lambda obs: split, lambda text: None)
    still = round(p.unpin.after_s / DT_S)
    capped = [
        bool(unpin.yaw_rate(_standing(k, v=0.08), 0.5, 2.0, 0.5, 2.0)[1]) for k in range(3 * still)
    ]
    assert (capped.index(True) if any(capped) else None) == (still if split else None)


def test_a_halt_with_room_lowers_the_command_at_the_halt_share_of_mu_g():
    p = PlannerParams()
    tick = p.braking.halt_share * 0.1 * 9.81 * p.control_dt_s
    # 20 m of room: 1.4 m/s stops in 1.4^2 / (2 0.5 0.1 9.81) = 2.0 m at the gentle rate.
    assert halt_command_mps(1.4, 1.4, 20.0, 0.1, p) == pytest.approx(1.4 - tick)
    # 1 m of room asks for 1.4^2 / 2 = 0.98 m/s^2, more than the gentle 0.49.
    assert halt_command_mps(1.4, 1.4, 1.0, 0.1, p) == pytest.approx(1.4 - 0.98 * p.control_dt_s)
    assert halt_command_mps(1.4, 1.4, 0.0, 0.1, p) == 0.0  # no room: stop at once
    assert halt_command_mps(1.4, 1.4, -math.inf, 0.1, p) == 0.0
    assert halt_command_mps(0.001, 0.3, 20.0, 0.1, p) == 0.0  # never below 0
