"""Course + vehicle -> MuJoCo model (MjSpec): floor, friction zones, ramps, raised ground, walls.

Friction: every ground geom has contact priority 1 and the tyres 0, so a contact takes the
ground's friction alone (MuJoCo uses the higher-priority geom's parameters), which makes mu
in a course file the Coulomb coefficient of the wheel-ground contact. The cone is elliptic
(isotropic Coulomb friction) with condim 3 (sliding friction, no torsional/rolling terms).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from terrain_speed.vehicle.jackal import VehicleParams, add_vehicle
from terrain_speed.world.course import Course
from terrain_speed.world.ground import ground_pieces

GROUND_PRIORITY = 1
BASE_DEPTH_M = 0.05  # raised ground and ramps extend this far below the floor
# With friction zones the ground is slabs this deep whose tops are flush at z = 0: the zones
# and, around them, the floor (the plane then lies below). Zones laid on a plane as 2 mm slabs
# made every zone border a 2 mm lip, and a vehicle on mu < ~0.2 cannot push its front tyres
# over a lip whose corner contact leans back arccos(1 - h / r) = 11.6 deg (it needs mu >=
# tan 11.6 deg = 0.2): random courses stalled at zone borders (docs/physics.md).
GROUND_SLAB_DEPTH_M = 0.01
# Walls are thin: any touch ends a run (a wall contact is a failure), so they need not hold
# the vehicle, and a box stands on the wall side of its segment, so inside a sharp wall corner
# (the tip between a hairpin's legs, ~27 deg) a thicker box reaches through to the free space
# on the corner's other side: 5 cm boxes came 4.5 cm closer to the path than delta.
WALL_THICKNESS_M = 0.01
WALL_CLEARANCE_ABOVE_M = 0.6  # walls stand this far above the highest ground
WALL_FRICTION = 0.5


@dataclasses.dataclass(frozen=True)
class PhysicsParams:
    """Simulation settings of the scene (see docs/physics.md for why each value)."""

    timestep_s: float = 0.002  # 500 Hz physics; 10 steps per 50 Hz control tick
    # Ground contact: a stiffer-than-default time constant (default 0.02 s) keeps the
    # 18.4 kg vehicle's static penetration below a millimetre at this timestep.
    ground_solref: tuple[float, float] = (0.01, 1.0)
    ground_solimp: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    solver_iterations: int = 20
    impratio: float = 1.0
    noslip_iterations: int = 0
    # Contacts are kept from this distance on, so a rolling tyre's contact never flickers
    # on and off between steps (the vehicle rides this high above the surface: negligible).
    ground_margin_m: float = 0.0


def _friction(mu: float) -> list[float]:
    # Sliding, torsional, rolling (the latter two unused with condim 3).
    return [mu, 0.005, 0.0001]


def _add_ground_geom(
    body: mujoco.MjsBody, physics: PhysicsParams, mu: float, rgba: list[float], **kwargs: object
) -> mujoco.MjsGeom:
    geom = body.add_geom(**kwargs)
    geom.friction = _friction(mu)
    geom.priority = GROUND_PRIORITY
    geom.condim = 3
    geom.solref = list(physics.ground_solref)
    geom.solimp = list(physics.ground_solimp)
    geom.margin = physics.ground_margin_m
    geom.rgba = rgba
    return geom


def _mu_rgba(mu: float) -> list[float]:
    """Returns a colour from icy blue (mu -> 0) to earthy brown (mu >= 1)."""
    t = min(1.0, max(0.0, math.log10(max(mu, 1e-3)) / 3.0 + 1.0))  # 0.001 -> 0, 1 -> 1
    return [0.55 + 0.2 * t, 0.8 - 0.35 * t, 1.0 - 0.7 * t, 1.0]


def _add_convex_ground(
    spec: mujoco.MjSpec, name: str, verts: list[list[float]], mu: float, physics: PhysicsParams
) -> None:
    """Adds a static ground geom: the convex hull of `verts` (x, y, z rows) with friction mu."""
    mesh = spec.add_mesh(name=name)
    mesh.uservert = np.asarray(verts, dtype=float).ravel().tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL  # static: volume irrelevant
    _add_ground_geom(
        spec.worldbody,
        physics,
        mu,
        _mu_rgba(mu),
        name=name,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=name,
    )


def _add_slabs(
    spec: mujoco.MjSpec, name: str, region: shapely.Geometry, mu: float, physics: PhysicsParams
) -> int:
    """Adds `region` as triangular ground slabs with their tops at z = 0; returns how many."""
    k = 0
    for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(region)):
        coords = np.asarray(tri.exterior.coords)[:3]
        if abs(Polygon(coords).area) < 1e-9:
            continue
        verts = [[x, y, z] for z in (-GROUND_SLAB_DEPTH_M, 0.0) for x, y in coords]
        _add_convex_ground(spec, f"{name}_{k}", verts, mu, physics)
        k += 1
    return k


def _add_floor(
    spec: mujoco.MjSpec, course: Course, physics: PhysicsParams, centre: np.ndarray, half: float
) -> None:
    """Adds the floor and the friction zones, flush with each other at z = 0."""
    mu = course.spec.friction
    zones = course.spec.zones
    # The plane: the floor itself on a course without zones, else only below the slabs.
    _add_ground_geom(
        spec.worldbody,
        physics,
        mu,
        _mu_rgba(mu),
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[half, half, 0.1],
        pos=[float(centre[0]), float(centre[1]), -GROUND_SLAB_DEPTH_M if zones else 0.0],
    )
    if not zones:
        return
    covered = shapely.Polygon()
    # Later zones lie on top: paint from the last, each one only where no later zone is.
    for idx in reversed(range(len(zones))):
        poly = Polygon(zones[idx].polygon)
        visible = poly.difference(covered)
        covered = covered.union(poly)
        if not visible.is_empty:
            _add_slabs(spec, f"zone{idx}", visible, zones[idx].friction, physics)
    x, y = float(centre[0]), float(centre[1])
    square = shapely.box(x - half, y - half, x + half, y + half)
    _add_slabs(spec, "floor", square.difference(covered), mu, physics)


def _add_raised_ground(spec: mujoco.MjSpec, course: Course, physics: PhysicsParams) -> None:
    """Adds every ramp and plateau piece (`ground.ground_pieces`) as a convex ground mesh."""
    for piece in ground_pieces(course.paths, course.deviation_m):
        fp = piece.footprint_m
        top = piece.height_at(fp[:, 0], fp[:, 1])
        verts = [[x, y, z] for (x, y), z in zip(fp.tolist(), top.tolist(), strict=True)]
        verts += [[x, y, -BASE_DEPTH_M] for x, y in fp.tolist()]
        c = fp.mean(axis=0)
        mu = float(course.friction_at(c[0], c[1]))
        _add_convex_ground(spec, piece.name, verts, mu, physics)


def wall_segments(course: Course) -> list[tuple[np.ndarray, np.ndarray]]:
    """Returns the wall segments (a, b): the boundary of the corridor union, free space left."""
    return [(a, b) for a, b, _, _ in wall_boxes(course)]


def wall_boxes(course: Course) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """Returns (a, b, ext_a, ext_b) per wall segment: how far its box runs on past each end.

    A box stands on the wall side of its segment. Where the boundary turns left (free space
    on the left, so a corner bulging into the wall, e.g. a buffer's round end) neighbouring
    boxes leave a wedge-shaped gap behind the corner, closed by running both boxes on by half
    a thickness. Where it turns right (the wall's corner points into free space, e.g. between
    the legs of a hairpin) the boxes already overlap behind the corner, and running on would
    poke a stub into the free space: a wedge tip would reach ~6 cm closer than delta.
    """
    out = []
    for poly in shapely.get_parts(course.corridor().simplify(0.02)):  # the free space
        poly = orient(poly, sign=1.0)
        for ring in [poly.exterior, *poly.interiors]:
            c = np.asarray(ring.coords)[:-1]
            keep = np.linalg.norm(np.roll(c, -1, axis=0) - c, axis=1) > 1e-6
            c = c[keep]
            n = len(c)
            if n < 3:
                continue
            d = np.roll(c, -1, axis=0) - c  # segment k: c[k] -> c[k + 1]
            prev = np.roll(d, 1, axis=0)  # at vertex k: segment k-1 -> k
            turn = prev[:, 0] * d[:, 1] - prev[:, 1] * d[:, 0]  # z of prev x d
            run = np.where(turn > 0.0, 0.5 * WALL_THICKNESS_M, 0.0)
            for k in range(n):
                out.append((c[k], c[(k + 1) % n], float(run[k]), float(run[(k + 1) % n])))
    return out


def wall_geometry(course: Course) -> list[tuple[float, float, float, float, float]]:
    """Returns each wall box as (centre x, centre y, yaw, length, height): a box per segment
    of the corridor's edge, its inner face on the edge, as tall as the course's top plus
    clearance."""
    height = course.max_elevation_m() + WALL_CLEARANCE_ABOVE_M
    out = []
    for a, b, ext_a, ext_b in wall_boxes(course):
        d = b - a
        length = float(np.linalg.norm(d))
        u = d / length
        right = np.array([u[1], -u[0]])  # into the wall
        c = 0.5 * (a + b) + 0.5 * WALL_THICKNESS_M * right + 0.5 * (ext_b - ext_a) * u
        yaw = math.atan2(u[1], u[0])
        out.append((float(c[0]), float(c[1]), yaw, length + ext_a + ext_b, height))
    return out


def _add_walls(spec: mujoco.MjSpec, course: Course, physics: PhysicsParams) -> None:
    walls = spec.worldbody.add_body(name="walls")
    for i, (x, y, yaw, length, height) in enumerate(wall_geometry(course)):
        geom = walls.add_geom(
            name=f"wall_{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * length, 0.5 * WALL_THICKNESS_M, 0.5 * height],
            pos=[x, y, 0.5 * height],
            quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)],
        )
        geom.friction = _friction(WALL_FRICTION)
        geom.rgba = [0.6, 0.6, 0.65, 0.5]


def start_pose(course: Course, path_index: int = 0) -> tuple[np.ndarray, float]:
    """Returns the start position (x, y, z of the ground) and heading of a path."""
    wp = course.paths[path_index].waypoints_m
    yaw = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0])
    z = course.spec.start_elevation_m
    return np.array([wp[0, 0], wp[0, 1], z]), yaw


def build_spec(
    course: Course,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
) -> mujoco.MjSpec:
    """Returns the MjSpec of the course with the vehicle at the start of the first path."""
    vehicle = vehicle or VehicleParams()
    physics = physics or PhysicsParams()
    spec = mujoco.MjSpec()
    spec.modelname = course.name.replace(" ", "_")
    spec.option.timestep = physics.timestep_s
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{physics.integrator.upper()}")
    spec.option.cone = getattr(mujoco.mjtCone, f"mjCONE_{physics.cone.upper()}")
    spec.option.iterations = physics.solver_iterations
    spec.option.impratio = physics.impratio
    spec.option.noslip_iterations = physics.noslip_iterations

    light = spec.worldbody.add_light(name="sun", pos=[0, 0, 30], dir=[0, 0, -1])
    light.castshadow = False
    bounds = np.asarray(course.corridor().bounds)
    cx, cy = 0.5 * (bounds[0] + bounds[2]), 0.5 * (bounds[1] + bounds[3])
    half = 0.5 * max(bounds[2] - bounds[0], bounds[3] - bounds[1]) + 10.0
    _add_floor(spec, course, physics, np.array([cx, cy]), half)
    _add_raised_ground(spec, course, physics)
    if course.spec.walls:
        _add_walls(spec, course, physics)
    else:
        spec.worldbody.add_body(name="walls")  # empty: the wall-contact sensor still resolves
    pos, yaw = start_pose(course)
    add_vehicle(spec, vehicle, pos_m=(float(pos[0]), float(pos[1]), float(pos[2])), yaw_rad=yaw)
    sensor = spec.add_sensor(name="wall_contact", type=mujoco.mjtSensor.mjSENS_CONTACT)
    sensor.objtype = mujoco.mjtObj.mjOBJ_XBODY
    sensor.objname = "chassis"
    sensor.reftype = mujoco.mjtObj.mjOBJ_BODY
    sensor.refname = "walls"
    sensor.intprm = [1, 0, 1]  # data="found", reduce none, num=1
    for name, kind in (("imu_gyro", mujoco.mjtSensor.mjSENS_GYRO),
                       ("imu_accel", mujoco.mjtSensor.mjSENS_ACCELEROMETER)):  # fmt: skip
        imu = spec.add_sensor(name=name, type=kind)  # the chassis IMU (body frame)
        imu.objtype = mujoco.mjtObj.mjOBJ_SITE
        imu.objname = "imu"
    return spec


def build_model(
    course: Course,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
) -> mujoco.MjModel:
    """Returns the compiled MuJoCo model of the course and vehicle."""
    return build_spec(course, vehicle, physics).compile()


def to_mjcf(
    course: Course,
    vehicle: VehicleParams | None = None,
    physics: PhysicsParams | None = None,
) -> str:
    """Returns a standalone MJCF document of the scene (loads with MjModel.from_xml_path)."""
    spec = build_spec(course, vehicle, physics)
    spec.compile()
    return spec.to_xml()


__all__ = ["PhysicsParams", "build_model", "build_spec", "start_pose", "to_mjcf", "wall_segments"]
