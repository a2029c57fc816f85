"""The Jackal's proprioceptive sensors: wheel encoders and an IMU, each with its noise.

The IMU is MuJoCo's gyro and accelerometer at the chassis site "imu" (body frame; the
accelerometer reads specific force, +g up at rest); the encoders are the wheel joints'
speeds. Each reading gets seeded Gaussian noise (white, per 50 Hz sample) and a constant
bias drawn once per run: defaults close to a UM7-class IMU (gyro noise density ~0.005
deg/s/sqrt(Hz), bias stability ~0.1 deg/s; accelerometer ~0.4 mg/sqrt(Hz) plus a vehicle's
vibration) and the Jackal's motor encoders (quadrature, ~0.01 rad/s at the wheel).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from terrain_speed.artifacts import setting, validate_settings


@dataclasses.dataclass(frozen=True)
class SensorParams:
    """The sensors' noise (standard deviations per 50 Hz sample) and its seed."""

    gyro_noise_radps: float = setting(0.002, lo=0.0)
    """White noise on each gyro axis."""
    gyro_bias_radps: float = setting(0.002, lo=0.0)
    """Std of each axis' constant bias (drawn once per run)."""
    accel_noise_mps2: float = setting(0.05, lo=0.0)
    """White noise on each accelerometer axis (sensor noise and vibration)."""
    accel_bias_mps2: float = setting(0.02, lo=0.0)
    """Std of each axis' constant bias."""
    encoder_noise_radps: float = setting(0.01, lo=0.0)
    """White noise on each wheel's speed."""
    seed: int = setting(0, lo=0)
    """Seeds every reading's noise (the same seed, the same readings)."""

    def __post_init__(self) -> None:
        validate_settings(self)


Reading = tuple[
    tuple[float, float, float, float], tuple[float, float, float], tuple[float, float, float]
]


class Sensors:
    """Reads the encoders and the IMU of one simulation, with noise."""

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, wheel_dofs: list[int], p: SensorParams
    ):
        self.params = p
        gyro, accel = model.sensor("imu_gyro").adr[0], model.sensor("imu_accel").adr[0]
        self._gyro = data.sensordata[gyro : gyro + 3]
        self._accel = data.sensordata[accel : accel + 3]
        self._wheels = [data.qvel[i : i + 1] for i in wheel_dofs]
        self._scale = np.array([p.encoder_noise_radps] * 4 + [p.gyro_noise_radps] * 3
                               + [p.accel_noise_mps2] * 3)  # fmt: skip
        self.reset()

    def reset(self) -> None:
        """Starts the noise again from the seed and draws the run's biases."""
        p = self.params
        self._rng = np.random.default_rng([p.seed, 7])
        bias_scale = np.array([0.0] * 4 + [p.gyro_bias_radps] * 3 + [p.accel_bias_mps2] * 3)
        self._bias = bias_scale * self._rng.standard_normal(10)

    def read(self) -> Reading:
        """Returns (wheel speeds FL FR RL RR, gyro, accelerometer), noisy."""
        clean = np.concatenate((*self._wheels, self._gyro, self._accel))
        r = (clean + self._bias + self._scale * self._rng.standard_normal(10)).tolist()
        return (r[0], r[1], r[2], r[3]), (r[4], r[5], r[6]), (r[7], r[8], r[9])
