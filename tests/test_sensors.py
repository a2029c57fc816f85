"""The encoders and the IMU in the observation (`sim.sensors`): physical, noisy as set, and
seeded, and the command applied over the last tick."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fakes import course_of

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.control.controller import Observation
from terrain_speed.sim.loop import LoopParams, Simulation
from terrain_speed.sim.sensors import SensorParams

G = 9.81
STRAIGHT = [{"name": "s", "waypoints": [[0, 0], [40, 0]]}]
QUIET = SensorParams(0.0, 0.0, 0.0, 0.0, 0.0)


class Recorder(ConstantSpeed):
    """A constant speed that keeps every observation."""

    def __init__(self, speed_mps: float):
        super().__init__(speed_mps)
        self.seen: list[Observation] = []

    def __call__(self, obs: Observation) -> tuple[float, float]:
        self.seen.append(obs)
        return super().__call__(obs)


def _drive(sensors: SensorParams, speed: float = 1.0, seconds: float = 4.0) -> list[Observation]:
    sim = Simulation(course_of(STRAIGHT), sensors=sensors, loop=LoopParams(timeout_s=seconds))
    rec = Recorder(speed)
    sim.run(rec)
    return rec.seen


def test_at_rest_the_accelerometer_reads_gravity_and_the_gyro_nothing():
    first = _drive(QUIET, speed=0.0, seconds=0.5)[-1]
    assert first.accel_mps2 == pytest.approx((0.0, 0.0, G), abs=0.05)
    assert first.gyro_radps == pytest.approx((0.0, 0.0, 0.0), abs=1e-3)
    assert first.wheel_speeds_radps == pytest.approx((0.0,) * 4, abs=1e-3)


def test_at_a_steady_speed_the_encoders_read_it_and_the_command_is_the_last_applied():
    seen = _drive(QUIET, speed=1.0)
    late = seen[-1]
    r = 0.098  # the Jackal's wheel radius
    assert np.mean(late.wheel_speeds_radps) * r == pytest.approx(late.speed_mps, abs=0.02)
    assert late.cmd_speed_mps == 1.0 and late.cmd_yaw_rate_radps == pytest.approx(0.0, abs=0.1)
    assert seen[0].cmd_speed_mps == 0.0  # nothing applied before the first tick
    # Speeding up from rest, the accelerometer reads the forward acceleration.
    accel = [o.accel_mps2[0] for o in seen[1:10]]
    dv = (seen[10].speed_mps - seen[1].speed_mps) / (seen[10].time_s - seen[1].time_s)
    assert np.mean(accel) == pytest.approx(dv, rel=0.3)


def test_the_noise_has_the_std_it_is_given_and_the_seed_repeats_it():
    loud = SensorParams(gyro_noise_radps=0.05, gyro_bias_radps=0.0, accel_noise_mps2=0.2,
                        accel_bias_mps2=0.0, encoder_noise_radps=0.1, seed=4)  # fmt: skip
    quiet, noisy = _drive(QUIET, 0.0, 2.0), _drive(loud, 0.0, 2.0)
    gyro = np.array([o.gyro_radps for o in noisy]) - np.array([o.gyro_radps for o in quiet])
    accel = np.array([o.accel_mps2 for o in noisy]) - np.array([o.accel_mps2 for o in quiet])
    assert gyro.std() == pytest.approx(0.05, rel=0.15)
    assert accel.std() == pytest.approx(0.2, rel=0.15)
    again = _drive(loud, 0.0, 2.0)
    assert [o.gyro_radps for o in again] == [o.gyro_radps for o in noisy]
    other = _drive(SensorParams(seed=5), 0.0, 0.2)[-1]
    assert other.gyro_radps != _drive(SensorParams(seed=6), 0.0, 0.2)[-1].gyro_radps


def test_sensor_settings_are_validated():
    with pytest.raises(ValueError, match="SensorParams.gyro_noise_radps"):
        SensorParams(gyro_noise_radps=-1.0)
    assert math.isfinite(SensorParams().accel_noise_mps2)
