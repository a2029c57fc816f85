"""The Jackal-like skid-steer vehicle: physical parameters, MjSpec body, wheel kinematics.

Sources: Clearpath Robotics Jackal spec sheet and the `jackal_description` URDF
(chassis mass, box and inertia, wheel mass/radius/offsets), `jackal_control` (wheel
separation multiplier, limits). Everything here is SI: metres, kilograms, seconds, radians.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from typing import Any

import mujoco
import numpy as np

WHEEL_NAMES = ("front_left", "front_right", "rear_left", "rear_right")
TYRE_SHAPE = "sphere"  # the tyres' collision shape (see `_add_wheel`)


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """Physical parameters of the simulated Jackal, each with unit and source."""

    chassis_mass_kg: float = 16.523  # jackal_description URDF, chassis_link inertial
    chassis_length_m: float = 0.42  # URDF chassis collision box
    chassis_width_m: float = 0.31  # URDF chassis collision box
    chassis_height_m: float = 0.184  # URDF chassis collision box
    # URDF: chassis_link sits 0.0345 m below the wheel axles, so its box bottom is
    # 0.098 - 0.0345 = 0.0635 m above flat ground.
    chassis_bottom_clearance_m: float = 0.0635
    # URDF: chassis centre of mass 0.067 m above chassis_link (i.e. 0.13 m above ground).
    chassis_com_above_bottom_m: float = 0.067
    # URDF principal inertia of chassis_link (kg m^2).
    chassis_inertia_kgm2: tuple[float, float, float] = (0.3136, 0.3922, 0.4485)
    wheel_mass_kg: float = 0.477  # URDF wheel_link inertial
    wheel_radius_m: float = 0.098  # URDF / spec sheet
    wheel_width_m: float = 0.04  # URDF wheel cylinder length
    wheelbase_m: float = 0.262  # URDF: front/rear axle x offsets +-0.131
    track_m: float = 0.376  # URDF: wheel y offsets +-0.1878
    top_speed_mps: float = 2.0  # spec sheet maximum speed
    yaw_rate_limit_radps: float = 4.0  # jackal_control max angular velocity
    # jackal_control diff_drive_controller: skid-steer wheels slip sideways in a turn, so the
    # effective separation used to map yaw rate to wheel speeds is 1.5x the geometric track.
    wheel_separation_multiplier: float = 1.5
    # Wheel-velocity servo. The Jackal's four brushed motors deliver on the order of a few
    # N m at the wheel: 4 N m per wheel climbs a 0.6 rad ramp at mu = 1 (needs about 2.5 N m)
    # and is close to the traction limit mu*m*g/4*r = 4.4 N m at mu = 1, so on grippy ground
    # the wheels neither stall on the steepest ramp of the grid nor spin freely.
    wheel_torque_limit_nm: float = 12.0
    wheel_velocity_gain_nms: float = 10.0  # N m per rad/s of wheel-speed error (servo P gain)
    wheel_damping_nms: float = 0.01  # bearing friction, N m per rad/s (small, assumed)
    # Motor rotor inertia reflected through the gearbox (J_rotor * ratio^2): a small brushed
    # DC motor (~1e-5 kg m^2) behind a ~78:1 gearbox gives ~0.06 kg m^2 at the wheel.
    wheel_armature_kgm2: float = 0.06

    def description(self) -> dict[str, Any]:
        """Returns the vehicle's physical description: these parameters and the tyre shape."""
        # The tyre's collision shape (a sphere, `add_vehicle`) was once a field; it stays in the
        # description so that the hashes recorded in data sets and model files still match.
        return {**dataclasses.asdict(self), "tyre_shape": TYRE_SHAPE}

    def hash(self) -> str:
        """Returns a short, stable hash of these parameters (for data and model provenance)."""
        payload = json.dumps(self.description(), sort_keys=True).encode()
        return hashlib.sha256(payload).hexdigest()[:16]

    @property
    def effective_track_m(self) -> float:
        """Returns the wheel separation used by the (v, omega) -> wheel-speed mapping."""
        return self.track_m * self.wheel_separation_multiplier

    @property
    def half_width_m(self) -> float:
        """Returns the distance from the centre line to the outer face of a tyre."""
        return 0.5 * (self.track_m + self.wheel_width_m)

    @property
    def axle_height_m(self) -> float:
        """Returns the height of the wheel axles above flat ground."""
        return self.wheel_radius_m


def wheel_speeds_radps(
    speed_mps: float, yaw_rate_radps: float, params: VehicleParams
) -> tuple[float, float]:
    """Returns (left, right) wheel angular speeds for a commanded (v, omega), section III-A.

    v_L = v - omega W / 2 and v_R = v + omega W / 2 (W the effective separation), each divided
    by the wheel radius. Inputs are clipped to the vehicle's speed and yaw-rate limits.
    """
    v = min(max(speed_mps, -params.top_speed_mps), params.top_speed_mps)
    w = min(max(yaw_rate_radps, -params.yaw_rate_limit_radps), params.yaw_rate_limit_radps)
    half = 0.5 * params.effective_track_m * w
    r = params.wheel_radius_m
    return (v - half) / r, (v + half) / r


def add_vehicle(
    spec: mujoco.MjSpec,
    params: VehicleParams,
    pos_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    yaw_rad: float = 0.0,
    pitch_rad: float = 0.0,
) -> None:
    """Adds the vehicle (body 'chassis', joints/actuators per wheel) to `spec`.

    `pos_m` is the ground point under the vehicle's centre, `yaw_rad` its heading and
    `pitch_rad` a nose-up tilt (to start on a slope).
    """
    chassis = _add_chassis(spec, params, pos_m, yaw_rad, pitch_rad)
    for name in WHEEL_NAMES:
        _add_wheel(spec, chassis, name, params)


def _add_chassis(
    spec: mujoco.MjSpec,
    p: VehicleParams,
    pos_m: tuple[float, float, float],
    yaw_rad: float,
    pitch_rad: float,
) -> mujoco.MjsBody:
    """Adds the free-floating chassis: its collision box, mass, inertia and IMU site."""
    bottom = p.chassis_bottom_clearance_m
    # The chassis frame origin sits at the axle height above the ground point.
    chassis = spec.worldbody.add_body(name="chassis")
    chassis.pos = [pos_m[0], pos_m[1], pos_m[2] + p.axle_height_m]
    half_yaw, half_pitch = 0.5 * yaw_rad, 0.5 * pitch_rad
    # q = q_yaw * q_pitch (pitch about the body y axis, nose-up positive means negative y-rot)
    qy = np.array([math.cos(half_yaw), 0.0, 0.0, math.sin(half_yaw)])
    qp = np.array([math.cos(half_pitch), 0.0, -math.sin(half_pitch), 0.0])
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, qy, qp)
    chassis.quat = quat.tolist()
    chassis.add_freejoint(name="root")
    box_center_z = bottom + 0.5 * p.chassis_height_m - p.axle_height_m
    chassis.add_geom(
        name="chassis_box",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5 * p.chassis_length_m, 0.5 * p.chassis_width_m, 0.5 * p.chassis_height_m],
        pos=[0.0, 0.0, box_center_z],
        mass=0.0,  # mass comes from the explicit inertial below
        rgba=[0.95, 0.75, 0.1, 1.0],
    )
    chassis.explicitinertial = True
    chassis.mass = p.chassis_mass_kg
    chassis.ipos = [0.0, 0.0, bottom + p.chassis_com_above_bottom_m - p.axle_height_m]
    chassis.inertia = list(p.chassis_inertia_kgm2)
    chassis.add_site(name="imu", pos=[0.0, 0.0, 0.0], size=[0.01, 0.01, 0.01])
    return chassis


def _add_wheel(spec: mujoco.MjSpec, chassis: mujoco.MjsBody, name: str, p: VehicleParams) -> None:
    """Adds wheel `name` (one of WHEEL_NAMES): its axle, tyre, rim and velocity servo."""
    r = p.wheel_radius_m
    x = 0.5 * p.wheelbase_m * (1 if name.startswith("front") else -1)
    y = 0.5 * p.track_m * (1 if name.endswith("left") else -1)
    wheel = chassis.add_body(name=f"{name}_wheel", pos=[x, y, 0.0])
    wheel.add_joint(
        name=f"{name}_axle",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0.0, 1.0, 0.0],
        damping=p.wheel_damping_nms,
        armature=p.wheel_armature_kgm2,
    )
    # Collision: a sphere of the wheel radius (TYRE_SHAPE) gives one well-defined contact point
    # per wheel, robust on ramp edges and zone borders (a tyre's contact patch is small).
    wheel.add_geom(
        name=f"{name}_tyre",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[r, 0.0, 0.0],
        quat=[math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0],
        mass=0.0,
        condim=3,
        rgba=[0.1, 0.1, 0.1, 0.0],
    )
    # The real cylinder: carries the wheel's mass and inertia, takes no contacts.
    wheel.add_geom(
        name=f"{name}_rim",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[r, 0.5 * p.wheel_width_m, 0.0],
        quat=[math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0],
        mass=p.wheel_mass_kg,
        contype=0,
        conaffinity=0,
        rgba=[0.15, 0.15, 0.15, 1.0],
    )
    act = spec.add_actuator(name=f"{name}_motor", target=f"{name}_axle")
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_velocity(kv=p.wheel_velocity_gain_nms)
    act.forcelimited = True
    act.forcerange = [-p.wheel_torque_limit_nm, p.wheel_torque_limit_nm]
