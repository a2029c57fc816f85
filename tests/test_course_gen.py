"""Random courses: valid files, seeded, spread over the format, physically consistent scenes."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from shapely.geometry import Polygon

from terrain_speed.sim.scene import build_model
from terrain_speed.studies import course_gen
from terrain_speed.studies.course_elements import Reject, check_heights, path_elements
from terrain_speed.studies.course_gen import (
    course_yaml,
    generate_courses,
    random_course_data,
    verify_manifest,
)
from terrain_speed.world.course import build_course, load_course, parse_course


@pytest.fixture(scope="module")
def sample() -> list[dict]:
    return [random_course_data(11, i) for i in range(150)]


def test_generated_files_load_and_build_a_scene(tmp_path):
    files = generate_courses(12, seed=4, out_dir=tmp_path)
    assert [f.name for f in files] == [f"course_{i:04d}.yaml" for i in range(12)]
    for f in files:
        course = load_course(f)
        model = build_model(course)
        assert model.nbody > 1 and course.name.startswith("random_s4_")
    assert verify_manifest(tmp_path) == []
    files[3].write_text(files[3].read_text().replace("friction:", "friction: ", 1))
    assert any("course_0003.yaml" in p for p in verify_manifest(tmp_path))


def test_same_seed_same_files_and_a_course_does_not_depend_on_n(tmp_path):
    a = generate_courses(5, seed=9, out_dir=tmp_path / "a")
    b = generate_courses(3, seed=9, out_dir=tmp_path / "b")
    assert [f.read_text() for f in a[:3]] == [f.read_text() for f in b]
    c = generate_courses(3, seed=10, out_dir=tmp_path / "c")
    assert all(x.read_text() != y.read_text() for x, y in zip(b, c, strict=True))


def _turns_deg(waypoints: list) -> np.ndarray:
    d = np.diff(np.asarray(waypoints), axis=0)
    h = np.arctan2(d[:, 1], d[:, 0])
    return np.degrees(np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi))


def test_courses_spread_over_the_format_and_past_the_training_domain(sample):
    ramps = []  # (angle, length, mu on the ramp)
    turns, mus = [], []
    for data in sample:
        course = build_course(parse_course(data))
        mus += [data["friction"], *(z["friction"] for z in data["zones"])]
        for p in course.paths:
            turns += _turns_deg(p.waypoints_m.tolist()).tolist()
            for r in p.ramps:
                s_mid = r.at_m + 0.5 * r.run_m
                xy = p.line().interpolate(s_mid)
                ramps.append((r.angle_rad, r.length_m, float(course.friction_at(xy.x, xy.y))))
    walls = [d["walls"] for d in sample]
    n_paths = [len(d["paths"]) for d in sample]
    assert 0.3 < np.mean(walls) < 0.7
    assert {1, 2, 3} <= set(n_paths)
    assert sum(bool(d["zones"]) for d in sample) > 50
    assert any(d["start_elevation_m"] > 0 for d in sample)
    assert min(mus) < 0.009 and max(mus) > 0.9 and 0.03 < np.median(mus) < 0.3
    assert max(turns) > 165.0 and np.mean(np.asarray(turns) > 90.0) > 0.2
    a = np.array(ramps)
    up, down = a[a[:, 0] > 0], a[a[:, 0] < 0]
    assert len(up) > 50 and len(down) > 50
    assert a[:, 1].max() > 3.0 and np.abs(a[:, 0]).max() > 0.6  # past the paper's ramp grid
    # Climbs a 4-wheel-drive vehicle cannot make at crawling speed (mu < tan angle) and
    # climbs it plausibly can (grippy, gentle): the campaign needs both.
    assert np.sum(up[:, 2] < np.tan(up[:, 0])) > 10
    assert np.sum((up[:, 2] > 0.5) & (up[:, 0] < 0.45)) > 5


def test_the_wide_profile_reaches_further_into_the_format(tmp_path):
    """Its files are valid courses (they load and build) and, over 40 of them, hold ramps
    shorter and longer than the default draw's 0.5-4.5 m, steeper than 0.9 rad, and more
    surfaces below the trained mu 0.009."""
    wide = course_gen.PROFILES["wide"]
    files = generate_courses(40, seed=3, out_dir=tmp_path, params=wide)
    lengths, angles, mus = [], [], []
    for f in files:
        course = load_course(f)
        assert build_model(course).nbody > 1
        mus += [course.spec.friction, *(z.friction for z in course.spec.zones)]
        for p in course.spec.paths:
            lengths += [r.length_m for r in p.ramps]
            angles += [abs(r.angle_rad) for r in p.ramps]
    assert min(lengths) < 0.5 and max(lengths) > 4.5 and max(angles) > 0.9
    assert np.mean(np.asarray(mus) < 0.009) > 0.05
    assert verify_manifest(tmp_path) == []


def test_the_full_profile_spans_the_whole_format(tmp_path):
    """Its files are valid courses and, over 30 of them, reach the format's far ends: mu
    below 0.004 and above 1, corridors over 8 m, ramps over 20 m, paths over 150 m."""
    files = generate_courses(30, seed=5, out_dir=tmp_path, params=course_gen.PROFILES["full"])
    mus, deltas, lengths, path_m = [], [], [], []
    for f in files:
        course = load_course(f)
        assert build_model(course).nbody > 1
        mus += [course.spec.friction, *(z.friction for z in course.spec.zones)]
        deltas.append(course.deviation_m)
        lengths += [r.length_m for p in course.spec.paths for r in p.ramps]
        path_m += [p.line().length for p in course.paths]
    assert min(mus) < 0.004 and max(mus) > 1.0
    assert max(deltas) > 8.0 and max(lengths) > 20.0 and max(path_m) > 150.0


def test_the_smooth_profile_rounds_corners_and_keeps_ramps_clear(tmp_path):
    """Its files are valid courses whose corners are arcs (waypoints 0.2 m apart on them),
    and every ramp keeps delta + 0.5 m from every waypoint where the heading changes."""
    files = generate_courses(30, seed=6, out_dir=tmp_path, params=course_gen.PROFILES["smooth"])
    paths = arcs = ramps = 0
    for f in files:
        course = load_course(f)
        assert build_model(course).nbody > 1
        for p in course.paths:
            seg = np.linalg.norm(np.diff(p.waypoints_m, axis=0), axis=1)
            paths += 1
            arcs += bool((seg < 0.25).any())
            ends = np.concatenate([[0.0], np.cumsum(seg)])
            turning = ends[1:-1][_turns_deg(p.waypoints_m.tolist()) > 1e-3]
            for r in p.ramps:
                ramps += 1
                if turning.size:
                    gap = np.minimum(np.abs(turning - r.at_m), np.abs(turning - r.at_m - r.run_m))
                    assert gap.min() >= course.deviation_m + 0.5 - 1e-3, (f.name, p.name)
    assert arcs > 0.8 * paths and ramps > 20


def test_ramps_keep_clear_of_turns_and_have_one_friction(sample):
    for data in sample[:60]:
        course = build_course(parse_course(data))
        model = build_model(course)
        delta = course.deviation_m
        for k, p in enumerate(course.paths):
            ends = np.concatenate(
                [[0.0], np.cumsum(np.linalg.norm(np.diff(p.waypoints_m, axis=0), axis=1))]
            )
            interior = ends[1:-1]
            for j, r in enumerate(p.ramps):
                if interior.size:
                    gap = np.minimum(
                        np.abs(interior - r.at_m), np.abs(interior - (r.at_m + r.run_m))
                    )
                    assert gap.min() >= delta + 0.5 - 1e-6, (data["name"], k, j)
                # The scene's ramp geom has one friction; the sensed map must agree over it.
                geom_mu = model.geom_friction[model.geom(f"ramp_{k}_{j}").id][0]
                line = p.line()
                s = np.linspace(r.at_m + 0.02, r.at_m + r.run_m - 0.02, 7)
                pts = [line.interpolate(v) for v in s]
                heading = np.array(line.interpolate(r.at_m + r.run_m).coords[0]) - np.array(
                    line.interpolate(r.at_m).coords[0]
                )
                n = np.array([-heading[1], heading[0]]) / np.linalg.norm(heading)
                for q in pts:
                    for off in np.linspace(-0.98 * delta, 0.98 * delta, 5):
                        x, y = q.x + off * n[0], q.y + off * n[1]
                        assert float(course.friction_at(x, y)) == pytest.approx(geom_mu)


def test_the_ground_under_every_path_is_its_elevation_profile(sample):
    """Ray-casts the built scene: no other path's ramp or raised ground intrudes on a path."""
    for data in sample[:25]:
        course = build_course(parse_course(data))
        model = build_model(course)
        d = mujoco.MjData(model)
        mujoco.mj_forward(model, d)
        chassis = model.body("chassis").id
        vehicle = {
            g for g in range(model.ngeom) if model.body_rootid[model.geom_bodyid[g]] == chassis
        }
        geomid = np.zeros(1, dtype=np.int32)
        top = course.max_elevation_m() + 5.0
        for p in course.paths:
            line = p.line()
            for s in np.arange(1.0, p.length_m - 0.5, 0.25):
                q = line.interpolate(s)
                dist = mujoco.mj_ray(
                    model,
                    d,
                    np.array([q.x, q.y, top]),
                    np.array([0.0, 0.0, -1.0]),
                    None,
                    1,
                    -1,
                    geomid,
                )
                if geomid[0] in vehicle:
                    continue
                ground = top - dist  # zones are flush with the floor
                assert ground == pytest.approx(float(p.elevation.at(s)), abs=1e-3), (
                    data["name"],
                    p.name,
                    s,
                )


def test_height_check_rejects_a_ramp_inside_another_legs_corridor():
    # A 170-degree hairpin: the ramp on the way back lies in the first leg's corridor.
    pts = np.array([[0.0, 0.0], [12.0, 0.0], [0.2, 2.0]])
    ramps = [{"at_m": 18.0, "length_m": 1.0, "angle_rad": 0.4}]
    elements = path_elements(0, pts, ramps, 1.0, 0.0)
    with pytest.raises(Reject):
        check_heights(elements)
    far = np.array([[0.0, 0.0], [12.0, 0.0], [12.0, 12.0]])
    check_heights(path_elements(0, far, [{**ramps[0], "at_m": 16.0}], 1.0, 0.0))


def test_zones_are_simple_polygons_and_yaml_is_plain(sample):
    for data in sample[:40]:
        for z in data["zones"]:
            poly = Polygon(z["polygon"])
            assert poly.is_valid and poly.area > 0.0
        text = course_yaml(data, 11, 0)
        assert "!!" not in text  # no Python-specific tags: any YAML reader takes it
