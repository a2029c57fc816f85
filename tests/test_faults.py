"""Fault injection: spec parsing, what the wrapped controller senses, and the weak motor."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.control.controller import Observation
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.faults import (
    DROPOUT_STRETCH_S,
    YAW_NOISE_PER_M,
    Fault,
    FaultyController,
    FaultyObservation,
    apply_faults,
    parse_faults,
)
from terrain_speed.world.course import MU_MAX, MU_MIN, build_course, parse_course
from terrain_speed.world.geometry import ResampledPath


def _course(friction: float = 0.5, zone_mu: float = 0.05, length_m: float = 8.0):
    return build_course(
        parse_course(
            {
                "name": "straight",
                "friction": friction,
                "deviation_m": 1.0,
                "walls": False,
                "paths": [{"name": "p", "waypoints": [[0, 0], [length_m, 0]]}],
                "zones": [{"friction": zone_mu, "polygon": [[2, -2], [4, -2], [4, 2], [2, 2]]}],
            }
        )
    )


class Recorder:
    """A controller that records what it is given and drives straight at 1 m/s."""

    def __init__(self):
        self.active_path = 0
        self.halted: str | None = None
        self.course = None
        self.seen: list[Observation] = []

    def reset(self, course, paths):
        self.course = course

    def __call__(self, obs):
        self.seen.append(obs)
        return 1.0, 0.0


def _obs(t: float, x: float = 1.0, y: float = 0.0, yaw: float = 0.0) -> Observation:
    return Observation(t, x, y, 0.0, yaw, 1.0, 10, 0.0)


def test_parse_faults_reads_every_kind():
    specs = ["mu-bias=1.5", "mu-noise=0.2", "odom-noise=0.1", "odom-dropout=0.3", "motor-loss=1"]
    faults = parse_faults(specs)
    assert [f.kind for f in faults] == [s.split("=")[0] for s in specs]
    assert [f.level for f in faults] == [1.5, 0.2, 0.1, 0.3, 1.0]
    assert [f.spec for f in faults] == specs
    assert parse_faults([]) == []


@pytest.mark.parametrize(
    ("spec", "reason"),
    [
        ("mu-bias", "KIND=LEVEL"),
        ("mu-bias=", "not a number"),
        ("mu-bias=abc", "not a number"),
        ("wheel-fire=1", "unknown kind"),
        ("mu-bias=0", "outside"),
        ("mu-bias=nan", "outside"),
        ("mu-noise=-0.1", "outside"),
        ("odom-dropout=1.0", "outside"),
        ("motor-loss=1.5", "outside"),
        ("odom-noise=inf", "outside"),
    ],
)
def test_bad_fault_specs_name_the_spec_and_why(spec, reason):
    with pytest.raises(ValueError) as info:
        parse_faults(["mu-noise=0.1", spec] if not spec.startswith("mu-noise") else [spec])
    message = str(info.value)
    assert repr(spec) in message and reason in message
    assert "\n" not in message


def test_a_kind_given_twice_is_refused():
    with pytest.raises(ValueError, match="more than once"):
        parse_faults(["mu-bias=2", "mu-bias=0.5"])


def test_mu_bias_scales_the_sensed_friction_only():
    course = _course(friction=0.5, zone_mu=0.05)
    inner = Recorder()
    wrapped = FaultyController(inner, [Fault("mu-bias", 4.0)])
    wrapped.reset(course.robot_map(), [])
    x, y = np.array([0.5, 3.0]), np.array([0.0, 0.0])
    # Floor 0.5 x 4 is clipped to the format's maximum; the zone's 0.05 x 4 is not.
    assert inner.course.friction_at(x, y).tolist() == [MU_MAX, 0.2]
    assert inner.course.friction.floor_mu == MU_MAX
    assert course.friction_at(x, y).tolist() == [0.5, 0.05]  # the ground is untouched


def test_mu_noise_is_log_normal_with_the_given_std():
    course = _course(friction=0.2, zone_mu=0.2)
    inner = Recorder()
    FaultyController(inner, [Fault("mu-noise", 0.3)], seed=1).reset(course.robot_map(), [])
    x = np.linspace(0.0, 8.0, 20000)
    sensed = inner.course.friction_at(x, np.zeros_like(x))
    log_ratio = np.log(sensed / 0.2)
    assert abs(log_ratio.mean()) < 0.01  # 20000 samples: the mean's std is 0.002
    assert log_ratio.std() == pytest.approx(0.3, rel=0.03)
    assert sensed.min() >= MU_MIN and sensed.max() <= MU_MAX
    # Everything but friction is the true course.
    assert inner.course.deviation_m == course.deviation_m
    assert inner.course.by_priority() == course.by_priority()


def test_odom_noise_perturbs_the_pose_and_recomputes_the_path_index():
    path = ResampledPath.from_waypoints(np.array([[0.0, 0.0], [20.0, 0.0]]))
    inner = Recorder()
    wrapped = FaultyController(inner, [Fault("odom-noise", 0.2)], seed=3)
    wrapped.reset(_course(length_m=20.0), [path])
    for k in range(5000):
        wrapped(_obs(0.02 * k, x=10.0, y=0.0))
    xs = np.array([o.x_m for o in inner.seen])
    ys = np.array([o.y_m for o in inner.seen])
    yaws = np.array([o.yaw_rad for o in inner.seen])
    assert (xs - 10.0).std() == pytest.approx(0.2, rel=0.05)
    assert ys.std() == pytest.approx(0.2, rel=0.05)
    assert yaws.std() == pytest.approx(YAW_NOISE_PER_M * 0.2, rel=0.05)
    last = inner.seen[-1]
    assert last.path_index == path.nearest_index(last.x_m, last.y_m)
    assert last.deviation_m == pytest.approx(abs(last.y_m), abs=1e-9)
    assert all(o.pose_age_s == 0.0 for o in inner.seen)


def test_odom_dropout_freezes_the_pose_for_the_given_share_of_ticks():
    level = 0.3
    inner = Recorder()
    wrapped = FaultyController(inner, [Fault("odom-dropout", level)], seed=5)
    path = ResampledPath.from_waypoints(np.array([[0.0, 0.0], [4000.0, 0.0]]), spacing_m=1.0)
    wrapped.reset(_course(), [path])
    dt = 0.02
    n = 100_000  # 2000 s: about 1200 stale stretches
    for k in range(n):
        wrapped(_obs(k * dt, x=0.02 * k))
    ages = np.array([o.pose_age_s for o in inner.seen])
    xs = np.array([o.x_m for o in inner.seen])
    stale = ages > 0.0
    assert stale.mean() == pytest.approx(level, abs=0.03)
    # A stale tick repeats the last fresh pose, and its age is the time since that pose.
    assert np.all(xs[1:][stale[1:]] == xs[:-1][stale[1:]])
    true_x = 0.02 * np.arange(n)
    np.testing.assert_allclose(true_x[stale] - xs[stale], ages[stale], atol=1e-9)
    assert ages.max() <= DROPOUT_STRETCH_S + dt + 1e-9
    assert isinstance(inner.seen[0], FaultyObservation)


def test_the_wrapper_delegates_the_controller_protocol():
    inner = Recorder()
    wrapped = FaultyController(inner, [])
    wrapped.active_path = 2
    assert inner.active_path == 2
    inner.halted = "no traversable path"
    assert wrapped.halted == "no traversable path"
    wrapped.reset(_course(), [])
    obs = _obs(0.0)
    assert wrapped(obs) == (1.0, 0.0)
    seen = inner.seen[0]
    assert (seen.x_m, seen.path_index, seen.deviation_m) == (obs.x_m, 10, 0.0)


def _straight_sim(length_m: float = 6.0) -> Simulation:
    return Simulation(_course(friction=1.0, zone_mu=1.0, length_m=length_m))


def test_motor_loss_caps_one_wheels_torque_in_the_physics():
    sim = _straight_sim()
    limit = float(sim.vehicle.wheel_torque_limit_nm)
    apply_faults(sim, ConstantSpeed(1.0), parse_faults(["motor-loss=0.75"]))
    fl = sim.model.actuator("front_left_motor").id
    others = [sim.model.actuator(f"{w}_motor").id for w in ("front_right", "rear_left")]
    assert sim.model.actuator_forcerange[fl].tolist() == [-0.25 * limit, 0.25 * limit]
    # Command top speed from rest: every motor saturates while the vehicle accelerates.
    sim.reset()
    sim.data.ctrl[:] = 2.0 / sim.vehicle.wheel_radius_m
    peak = np.zeros(sim.model.nu)
    for _ in range(50):
        mujoco.mj_step(sim.model, sim.data)
        peak = np.maximum(peak, np.abs(sim.data.actuator_force))
    assert peak[fl] <= 0.25 * limit + 1e-9
    assert all(peak[i] > 0.5 * limit for i in others)


def test_faulty_runs_are_seeded_and_still_drive():
    def run(seed: int):
        sim = _straight_sim()
        faults = parse_faults(["odom-noise=0.05", "odom-dropout=0.2"])
        return sim.run(apply_faults(sim, ConstantSpeed(1.0), faults, seed=seed))

    a, b, c = run(1), run(1), run(2)
    assert a.reached_goal
    np.testing.assert_array_equal(a.traces["cmd_yaw_rate_radps"], b.traces["cmd_yaw_rate_radps"])
    assert not np.array_equal(a.traces["cmd_yaw_rate_radps"], c.traces["cmd_yaw_rate_radps"])
    assert math.isfinite(a.max_deviation_m)
