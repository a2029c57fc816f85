"""Vehicle kinematics, scene building and the standalone MJCF export."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
import shapely

from terrain_speed.sim.scene import build_model, to_mjcf, wall_segments
from terrain_speed.vehicle.jackal import VehicleParams, wheel_speeds_radps
from terrain_speed.world.course import CourseError, build_course, load_course, parse_course

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "courses" / "example.yaml"
REGRESSION = ROOT / "tests" / "data" / "regression_courses"


def test_differential_drive_kinematics_section_3a():
    p = VehicleParams()
    wl, wr = wheel_speeds_radps(1.0, 0.0, p)
    assert wl == wr == pytest.approx(1.0 / p.wheel_radius_m)
    wl, wr = wheel_speeds_radps(0.0, 1.0, p)
    # v_R - v_L = omega * W: the right side runs forward in a left (positive) turn.
    assert (wr - wl) * p.wheel_radius_m == pytest.approx(p.effective_track_m)
    # Limits: top speed and yaw-rate limit clip the command.
    wl, wr = wheel_speeds_radps(5.0, 0.0, p)
    assert wl * p.wheel_radius_m == pytest.approx(p.top_speed_mps)
    wl, wr = wheel_speeds_radps(0.0, 100.0, p)
    assert (wr - wl) * p.wheel_radius_m == pytest.approx(
        p.effective_track_m * p.yaw_rate_limit_radps
    )


# The simulated Jackal weighs what the jackal_description URDF gives: chassis_link 16.523 kg
# and four wheel_links of 0.477 kg, 18.431 kg; Clearpath's spec sheet states 17 kg.
URDF_MASS_KG = 18.431
SPEC_SHEET_MASS_KG = 17.0


def test_vehicle_mass_matches_the_jackal():
    model = build_model(load_course(EXAMPLE))
    vehicle_kg = model.body_subtreemass[model.body("chassis").id]  # the chassis and wheels
    assert vehicle_kg == pytest.approx(URDF_MASS_KG, abs=1e-9)  # the tyres' contact geoms add none
    assert abs(vehicle_kg - SPEC_SHEET_MASS_KG) <= 0.1 * SPEC_SHEET_MASS_KG


def _changed(value: object) -> object:
    if isinstance(value, tuple):
        return (value[0] + 0.001, *value[1:])
    if isinstance(value, str):
        return value + "_other"
    return value + 0.001  # type: ignore[operator]


def test_params_hash_is_the_recorded_one_and_changes_with_every_field():
    # The hash the shipped models were trained for (their metadata's vehicle_hash): the same
    # in every process, and a different vehicle for any change of a parameter.
    base = VehicleParams()
    assert base.hash() == "a9f40b91d3076b07"
    for f in dataclasses.fields(VehicleParams):
        other = dataclasses.replace(base, **{f.name: _changed(getattr(base, f.name))})
        assert other.hash() != base.hash(), f.name


def test_mjcf_export_loads_in_plain_mujoco(tmp_path):
    xml = to_mjcf(load_course(EXAMPLE))
    out = tmp_path / "scene.xml"
    out.write_text(xml)
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 100)
    assert model.body("chassis") is not None
    assert np.isfinite(data.qpos).all()


def test_zone_friction_reaches_the_contact():
    """The tyre touching a zone takes the zone's mu (ground geoms have contact priority)."""
    course = load_course(EXAMPLE)
    model = build_model(course)
    zone_geoms = [i for i in range(model.ngeom) if model.geom(i).name.startswith("zone")]
    floor_slabs = [i for i in range(model.ngeom) if model.geom(i).name.startswith("floor_")]
    assert zone_geoms and floor_slabs
    assert all(model.geom_friction[i][0] == pytest.approx(0.05) for i in zone_geoms)
    assert all(model.geom_friction[i][0] == pytest.approx(0.5) for i in floor_slabs)
    assert model.geom_friction[model.geom("floor").id][0] == pytest.approx(0.5)
    assert all(
        model.geom_priority[i] > model.geom_priority[model.geom("front_left_tyre").id]
        for i in zone_geoms
    )


def test_zones_are_flush_with_the_floor_around_them():
    """No lip at a zone's border: zone and floor slabs share their top (z = 0), and the
    floor plane lies below them."""
    model = build_model(load_course(EXAMPLE))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tops = []
    for i in range(model.ngeom):
        if model.geom(i).name.startswith(("zone", "floor_")):
            m = model.geom_dataid[i]
            a, n = model.mesh_vertadr[m], model.mesh_vertnum[m]
            # Mesh vertices are stored in the mesh's own frame: place them in the world.
            world = (
                data.geom_xpos[i] + model.mesh_vert[a : a + n] @ data.geom_xmat[i].reshape(3, 3).T
            )
            tops.append(float(world[:, 2].max()))
    assert tops and max(tops) == pytest.approx(0.0, abs=1e-6)
    assert min(tops) == pytest.approx(0.0, abs=1e-6)
    assert model.geom_pos[model.geom("floor").id][2] < -1e-3


def test_walls_surround_the_corridor_union():
    course = load_course(EXAMPLE)
    segs = wall_segments(course)
    corridor = course.corridor()
    # Every wall point lies on the corridor's boundary, about delta from the nearest path.
    for a, b in segs[::5]:
        mid = 0.5 * (a + b)
        d = min(p.line().distance(shapely.Point(mid)) for p in course.paths)
        assert d == pytest.approx(course.deviation_m, abs=0.05)
    assert corridor.area > 0
    # Two paths around a block: the union has a hole, so there are inner walls too.
    assert len(list(corridor.interiors)) == 1


def _ray_ground_height(model, data, x, y, top=10.0):
    """Returns the height of the first static geom below (x, y), found by a ray from above."""
    geomid = np.zeros(1, dtype=np.int32)
    vehicle = model.body("chassis").id
    dist = mujoco.mj_ray(
        model, data, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]), None, 1, vehicle, geomid
    )
    return top - dist


@pytest.mark.parametrize("course_file", ["example.yaml", "case_study.yaml"])
def test_built_ground_matches_every_path_profile(course_file):
    """Ray-cast the MuJoCo scene along each path: the ground is where the profile says."""
    course = load_course(ROOT / "courses" / course_file)
    model = build_model(course)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for path in course.paths:
        seg = np.linalg.norm(np.diff(path.waypoints_m, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(seg)])
        for s in np.arange(0.3, ends[-1] - 0.3, 0.25):
            i = min(int(np.searchsorted(ends, s, side="right") - 1), len(seg) - 1)
            p = (
                path.waypoints_m[i]
                + (s - ends[i]) * (path.waypoints_m[i + 1] - path.waypoints_m[i]) / seg[i]
            )
            z = _ray_ground_height(model, data, p[0], p[1])
            # Zones are 2 mm slabs on the floor.
            assert z == pytest.approx(float(path.elevation.at(s)), abs=0.003), (path.name, s)


def test_a_ramp_overlapping_another_stretch_is_rejected():
    """A plateau strip as wide as the corridor would raise the ground under a ramp that
    starts just after a sharp turn (or under another path): the course is refused."""
    data = {
        "name": "hairpin_ramp",
        "friction": 0.5,
        "deviation_m": 1.5,
        "paths": [
            {
                "name": "p",
                "waypoints": [[0, 0], [10, 0], [0, 1.0]],
                "ramps": [
                    {"at_m": 4.0, "length_m": 2.0, "angle_rad": 0.3},
                    {"at_m": 10.6, "length_m": 2.0, "angle_rad": -0.3},
                ],
            }
        ],
    }
    with pytest.raises(CourseError, match="does not match this path's height profile"):
        build_course(parse_course(data))


def test_walls_narrower_than_the_vehicle_are_refused():
    from terrain_speed.sim.loop import Simulation

    data = {
        "name": "narrow",
        "friction": 0.5,
        "deviation_m": 0.15,
        "walls": True,
        "paths": [{"name": "p", "waypoints": [[0, 0], [10, 0]]}],
    }
    course = build_course(parse_course(data))
    with pytest.raises(CourseError, match="half-width"):
        Simulation(course)


def _wall_footprints(model):
    """Returns the x-y rectangle of every wall box (the walls body sits at the origin)."""
    out = []
    for i in range(model.ngeom):
        if not model.geom(i).name.startswith("wall_"):
            continue
        (cx, cy, _), (hx, hy, _) = model.geom_pos[i], model.geom_size[i]
        w, _, _, z = model.geom_quat[i]
        yaw = 2.0 * math.atan2(z, w)
        u = np.array([math.cos(yaw), math.sin(yaw)])
        v = np.array([-u[1], u[0]])
        c = np.array([cx, cy])
        corners = [c + sx * hx * u + sy * hy * v for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        out.append(shapely.Polygon(corners))
    return out


@pytest.mark.parametrize(
    "course_file",
    [EXAMPLE, REGRESSION.with_name("regression_courses_failing") / "seed1_course_0075.yaml"],
    ids=["example", "hairpin"],
)
def test_no_wall_box_reaches_into_the_corridor(course_file):
    """Every wall box keeps delta from every path, less the 2 cm the outline is simplified by
    and a centimetre: between the legs of a hairpin the wall's corner points into the
    free space, and 5 cm boxes, run on past it to close gaps at the other kind of corner and
    reaching through the thin tip, came 6 cm closer."""
    course = load_course(course_file)
    model = build_model(course)
    boxes = _wall_footprints(model)
    assert boxes
    lines = [p.line() for p in course.paths]
    nearest = min(line.distance(box) for box in boxes for line in lines)
    assert nearest >= course.deviation_m - 0.03  # 2 cm simplified + 1 cm
    # ... and no gap: the whole outline of the free space is wall.
    walls = shapely.union_all(boxes).buffer(1e-3)
    outline = course.corridor().simplify(0.02).boundary
    assert outline.difference(walls).length < 1e-6
