"""MCAP logs of ROS 2 messages: read back by an independent reader (rosbags' own Humble
typestore decoding the raw CDR bytes of mcap's plain reader), checked against the run."""

from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from fakes import SHORTEST_FIRST, AnalyticModels
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from shapely.geometry import Point, Polygon
from typer.testing import CliRunner

from terrain_speed.cli import app
from terrain_speed.planning import AdaptivePlanner
from terrain_speed.reporting.ros_log import (
    JOINT_NAMES,
    TOPICS,
    CourseLogs,
    foxglove_layout_path,
    write_run_log,
)
from terrain_speed.reporting.ros_messages import FIELDS, msgdef
from terrain_speed.sim.loop import RunResult, Simulation
from terrain_speed.sim.scene import wall_boxes
from terrain_speed.sim.sensors import SensorParams
from terrain_speed.studies.campaign import CampaignSettings, PlannerChoice, run_campaign
from terrain_speed.world.course import Course, build_course, parse_course

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
PER_TICK = ("/tf", "/odom", "/cmd_vel", "/joint_states", "/imu")
# The shortest path's ramps are too steep for mu 0.09: the planner switches to the detour
# once it senses them (tick 157), with a friction zone beside the detour.
RAMPS = [
    {"at_m": 24.0, "length_m": 2.0, "angle_rad": 0.4},
    {"at_m": 28.0, "length_m": 2.0, "angle_rad": -0.4},
]
SPEC = {
    "name": "switch",
    "friction": 0.09,
    "deviation_m": 1.0,
    "walls": True,
    "paths": [
        {"name": "main", "waypoints": [[0, 0], [34, 0]], "ramps": RAMPS},
        {"name": "detour", "waypoints": [[0, 0], [10, 0], [10, -5], [34, -5], [34, 0]]},
    ],
    "zones": [{"friction": 0.5, "polygon": [[14, -6.5], [20, -6.5], [20, -4], [14, -4]]}],
}
SMALL = {
    "name": "small",
    "friction": 1.0,
    "deviation_m": 1.0,
    "walls": False,
    "paths": [{"name": "p", "waypoints": [[0, 0], [4, 0]]}],
}


def _read(path: Path) -> dict[str, list[tuple[int, Any]]]:
    """Returns (log time, message) per topic, each decoded from its raw CDR bytes by rosbags."""
    out: dict[str, list[tuple[int, Any]]] = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
            msg = TYPESTORE.deserialize_cdr(message.data, schema.name)
            out.setdefault(channel.topic, []).append((message.log_time, msg))
    return out


@pytest.fixture(scope="module")
def logged(tmp_path_factory) -> tuple[Course, RunResult, dict[str, list[tuple[int, Any]]], Path]:
    course = build_course(parse_course(SPEC))
    result = Simulation(course).run(AdaptivePlanner(AnalyticModels(), SHORTEST_FIRST))
    assert result.success and result.replans == 1, result.abort_reason
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    summary = write_run_log(path, course, result, title="test")
    messages = _read(path)
    assert summary.messages == {topic: len(m) for topic, m in messages.items()}
    assert summary.size_bytes == path.stat().st_size
    return course, result, messages, path


def _stamp_ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def test_the_schemas_are_the_ros2_humble_definitions():
    for name in FIELDS:
        reference, _ = TYPESTORE.generate_msgdef(name.replace("/", "/msg/"), ros_version=2)
        assert msgdef(name) == reference, name


def test_every_topic_has_a_message_per_tick_stamped_with_sim_time(logged):
    course, result, messages, path = logged
    t = result.traces["time_s"]
    decisions = result.info["decisions"]
    assert set(messages) == set(TOPICS)
    want_ns = [round(x * 1e9) for x in t]
    for topic in PER_TICK:
        assert [log_ns for log_ns, _ in messages[topic]] == want_ns, topic
    for topic in ("/tf", "/odom", "/joint_states", "/imu"):
        stamps = [m.transforms[0].header.stamp if topic == "/tf" else m.header.stamp
                  for _, m in messages[topic]]  # fmt: skip
        assert [_stamp_ns(s) for s in stamps] == want_ns, topic
    assert len(messages["/planner/decision"]) == len(decisions["time_s"])
    stamps = [_stamp_ns(m.header.stamp) for _, m in messages["/planner/decision"]]
    assert stamps == [round(x * 1e9) for x in decisions["time_s"]]
    assert [type(m).__name__ for _, m in messages["/tf"][:1]] == ["tf2_msgs__msg__TFMessage"]
    with AnyReader([path]) as reader:  # rosbags' own reader opens the bare file too
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts == {topic: len(m) for topic, m in messages.items()}


def test_odometry_and_tf_are_the_trace_in_rep_105_frames(logged):
    _, result, messages, _ = logged
    tr = result.traces
    odom = [m for _, m in messages["/odom"]]
    assert {(m.header.frame_id, m.child_frame_id) for m in odom} == {("odom", "base_link")}
    poses = [m.pose.pose for m in odom]
    position = np.array([[p.position.x, p.position.y, p.position.z] for p in poses])
    q = np.array([[p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z]
                  for p in poses])  # fmt: skip
    np.testing.assert_array_equal(position, np.column_stack([tr["x_m"], tr["y_m"], tr["z_m"]]))
    np.testing.assert_array_equal(q, np.column_stack([tr["qw"], tr["qx"], tr["qy"], tr["qz"]]))
    twist = [m.twist.twist for m in odom]
    np.testing.assert_array_equal([w.linear.x for w in twist], tr["speed_mps"])
    yaw_rate = np.gradient(np.unwrap(tr["yaw_rad"]), tr["time_s"])
    np.testing.assert_allclose([w.angular.z for w in twist], yaw_rate, atol=1e-12)
    assert np.abs(yaw_rate).max() > 0.3  # the detour's turns
    tf = [m.transforms for _, m in messages["/tf"]]
    assert all(len(x) == 1 and x[0].child_frame_id == "base_link" for x in tf)
    np.testing.assert_array_equal([x[0].transform.translation.y for x in tf], tr["y_m"])
    np.testing.assert_array_equal([x[0].transform.rotation.z for x in tf], tr["qz"])


def test_cmd_vel_joint_states_and_imu_are_what_the_run_recorded(logged):
    _, result, messages, _ = logged
    tr = result.traces
    cmd = [m for _, m in messages["/cmd_vel"]]
    np.testing.assert_array_equal([c.linear.x for c in cmd], tr["cmd_speed_mps"])
    np.testing.assert_array_equal([c.angular.z for c in cmd], tr["cmd_yaw_rate_radps"])
    joints = [m for _, m in messages["/joint_states"]]
    assert {tuple(j.name) for j in joints} == {JOINT_NAMES}
    assert JOINT_NAMES[0] == "front_left_wheel_joint"
    wheels = np.column_stack([tr[f"wheel_{w}_radps"] for w in ("fl", "fr", "rl", "rr")])
    np.testing.assert_array_equal([j.velocity for j in joints], wheels)
    dt = np.diff(tr["time_s"], prepend=0.0)
    np.testing.assert_allclose([j.position for j in joints], np.cumsum(wheels * dt[:, None], 0))
    imu = [m for _, m in messages["/imu"]]
    assert {m.header.frame_id for m in imu} == {"base_link"}
    np.testing.assert_array_equal([m.angular_velocity.z for m in imu], tr["gyro_z_radps"])
    np.testing.assert_array_equal([m.linear_acceleration.x for m in imu], tr["accel_x_mps2"])
    np.testing.assert_array_equal([m.orientation.w for m in imu], tr["qw"])
    p = SensorParams()
    gyro_var = p.gyro_noise_radps**2 + p.gyro_bias_radps**2
    np.testing.assert_allclose(imu[0].angular_velocity_covariance, np.diag([gyro_var] * 3).ravel())
    accel_var = p.accel_noise_mps2**2 + p.accel_bias_mps2**2
    np.testing.assert_allclose(imu[0].linear_acceleration_covariance[[0, 4, 8]], [accel_var] * 3)


def test_the_decision_topic_carries_every_column_of_the_decision_trace(logged):
    course, result, messages, _ = logged
    d = result.info["decisions"]
    rows = [m.status for _, m in messages["/planner/decision"]]
    assert all(len(s) == 1 and s[0].name == "planner" for s in rows)
    values = [{kv.key: kv.value for kv in s[0].values} for s in rows]
    np.testing.assert_array_equal([float(v["cmd_speed_mps"]) for v in values], d["cmd_speed_mps"])
    np.testing.assert_array_equal([float(v["mu"]) for v in values], d["mu"])
    np.testing.assert_array_equal([float(v["flat_std_mps"]) for v in values], d["flat_std_mps"])
    assert [v["bound"] for v in values] == d["bound"]
    assert [v["why"] for v in values] == d["why"]
    names = [course.paths[k].name for k in d["path"]]
    assert [v["path_name"] for v in values] == names
    assert names[0] == "main" and names[-1] == "detour"
    assert {"traction", "flat"} <= set(d["bound"])
    assert all(s[0].level == 0 for s in rows)  # no guard stopped the vehicle
    assert rows[0][0].message.startswith(d["bound"][0])


def test_plans_are_published_once_and_the_active_one_on_each_switch(logged):
    course, result, messages, _ = logged
    plans = messages["/plan"]
    assert [t for t, _ in plans] == [0] * len(course.paths)
    for (_, plan), path in zip(plans, course.paths, strict=True):
        assert plan.header.frame_id == "odom"
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in plan.poses])
        np.testing.assert_allclose(xy[[0, -1]], path.waypoints_m[[0, -1]])
        for w in path.waypoints_m:  # every waypoint is a pose of the plan
            assert np.min(np.linalg.norm(xy - w, axis=1)) < 1e-9
    climb = max(p.pose.position.z for p in plans[0][1].poses)
    assert climb == pytest.approx(2.0 * math.sin(0.4))
    active = result.traces["path"].astype(int)
    switches = [0, *np.flatnonzero(np.diff(active) != 0) + 1]
    assert len(switches) == 2 and switches[1] > 100
    got = messages["/plan/active"]
    assert [t for t, _ in got] == [round(result.traces["time_s"][i] * 1e9) for i in switches]
    last = got[-1][1].poses
    assert (last[2].pose.position.x, last[2].pose.position.y) == pytest.approx((0.5, 0.0))
    assert last[-1].pose.position.y == pytest.approx(0.0)
    assert min(p.pose.position.y for p in last) == pytest.approx(-5.0)


def _tri_area(points: list[Any]) -> float:
    xy = np.array([[p.x, p.y] for p in points]).reshape(-1, 3, 2)
    a, b, c = xy[:, 0], xy[:, 1], xy[:, 2]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return float(np.abs(cross).sum() / 2)


def test_the_terrain_draws_zones_by_mu_ramps_walls_and_corridors(logged):
    course, _, messages, _ = logged
    ((t, array),) = messages["/terrain"]
    assert t == 0
    by_ns: dict[str, list[Any]] = {}
    for m in array.markers:
        assert m.header.frame_id == "odom" and m.action == 0
        by_ns.setdefault(m.ns, []).append(m)
    assert {"friction", "ramps", "plateaus", "walls", "corridor", "paths", "labels"} <= set(by_ns)
    zone, floor = by_ns["friction"]
    assert zone.type == floor.type == 11 and len(zone.points) % 3 == 0
    assert _tri_area(zone.points) == pytest.approx(Polygon(SPEC["zones"][0]["polygon"]).area)
    assert (zone.color.r, zone.color.b) != (floor.color.r, floor.color.b)  # mu 0.5 vs 0.09
    labels = {m.text for m in by_ns["labels"]}
    assert {"zones.0: mu 0.5", "floor: mu 0.09", "main", "detour"} <= labels
    ramps = by_ns["ramps"]
    assert len(ramps) == 2
    top = max(p.z for p in ramps[0].points)
    assert top == pytest.approx(2.0 * math.sin(0.4) + 0.01)
    walls = by_ns["walls"]
    assert len(walls) == len(wall_boxes(course)) and all(w.type == 1 for w in walls)
    ring = by_ns["corridor"][0]
    gaps = [course.paths[0].line().distance(Point(p.x, p.y)) for p in ring.points]
    assert np.allclose(gaps, course.deviation_m, atol=0.02)  # delta from its path


def test_foxglove_layout_opens_the_topics_of_a_log():
    layout = json.loads(foxglove_layout_path().read_text())
    panels = set(layout["configById"])

    def leaves(node: Any) -> list[str]:
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert set(leaves(layout["layout"])) == panels
    assert {p.split("!")[0] for p in panels} >= {"3D", "Plot", "RawMessages"}
    three_d = layout["configById"]["3D!terrain"]
    assert three_d["followTf"] == "base_link"
    assert three_d["topics"]["/terrain"]["visible"] and three_d["topics"]["/plan/active"]["visible"]
    text = json.dumps(layout)
    for topic in re.findall(r'"(/[a-z_/]+)[."]', text):
        assert topic in TOPICS, topic
    plot = [p["value"] for p in layout["configById"]["Plot!speeds"]["paths"]]
    assert plot[:2] == ["/odom.twist.twist.linear.x", "/cmd_vel.linear.x"]
    assert 'key=="cmd_speed_mps"' in plot[2]
    pyproject = tomllib.loads((Path(__file__).parent.parent / "pyproject.toml").read_text())
    data = pyproject["tool"]["setuptools"]["package-data"]["terrain_speed"]
    assert any(foxglove_layout_path().match(f"*/{pattern}") for pattern in data)


def _small_course(tmp_path: Path) -> Path:
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL))
    return path


def test_run_writes_a_log_and_a_baseline_has_no_decision_topic(tmp_path):
    log = tmp_path / "x.mcap"
    args = ["run", str(_small_course(tmp_path)), "--planner", "constant", "--speed", "1.0"]
    result = CliRunner().invoke(app, [*args, "--json", "--log", str(log)])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    messages = _read(log)
    assert set(messages) == set(TOPICS) - {"/planner/decision"}
    n = len(messages["/odom"])
    assert n == round(out["time_s"] / 0.02) and n > 100
    assert {m.linear.x for _, m in messages["/cmd_vel"]} == {1.0}
    assert f"wrote {log}" in result.stderr


@pytest.mark.parametrize(
    ("name", "reason"),
    [("x.bag", "must end in .mcap"), ("missing/x.mcap", "does not exist"), ("d.mcap", "is a dir")],
)
def test_run_refuses_a_bad_log_path_in_one_line(tmp_path, name, reason):
    (tmp_path / "d.mcap").mkdir()
    log = tmp_path / name
    args = ["run", str(_small_course(tmp_path)), "--planner", "constant", "--speed", "1.0"]
    result = CliRunner().invoke(app, [*args, "--log", str(log)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {log}: --log: ")
    assert reason in lines[0] and "Traceback" not in result.output
    assert not log.is_file()


def test_a_campaign_logs_each_course_and_reruns_a_course_whose_log_is_missing(tmp_path):
    courses = tmp_path / "courses"
    courses.mkdir()
    for name in ("a", "b"):
        (courses / f"{name}.yaml").write_text(yaml.safe_dump({**SMALL, "name": name}))
    logs = CourseLogs(str(tmp_path / "logs"), title="constant-1")
    (tmp_path / "logs").mkdir()
    settings = CampaignSettings(best_constant=False, run_log=logs)
    choice = PlannerChoice("constant", speed_mps=1.0)
    first = run_campaign(courses, choice, settings)
    assert first.ran == 2
    assert sorted(p.name for p in (tmp_path / "logs").iterdir()) == ["a.mcap", "b.mcap"]
    assert len(_read(tmp_path / "logs" / "a.mcap")["/odom"]) > 100
    (tmp_path / "logs" / "b.mcap").unlink()
    again = run_campaign(courses, choice, settings)
    assert (again.ran, again.skipped) == (1, 1)
    assert (tmp_path / "logs" / "b.mcap").exists()
    plain = run_campaign(courses, choice, CampaignSettings(best_constant=False))
    assert plain.ran == 0


def test_campaign_log_dir_on_the_command_line(tmp_path):
    courses = tmp_path / "courses"
    courses.mkdir()
    (courses / "a.yaml").write_text(yaml.safe_dump(SMALL))
    args = ["campaign", str(courses), "--planner", "constant", "--speed", "1.0", "--workers",
            "1", "--no-best-constant", "--log-dir"]  # fmt: skip
    bad = CliRunner().invoke(app, [*args, str(tmp_path / "no" / "logs")])
    assert bad.exit_code == 2 and "--log-dir" in bad.stderr
    (tmp_path / "stuck" / "a.mcap").mkdir(parents=True)  # the log's name is taken: stop
    stuck = CliRunner().invoke(app, [*args, str(tmp_path / "stuck")])
    assert stuck.exit_code == 2 and "Traceback" not in stuck.output
    assert stuck.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'stuck' / 'a.mcap'}: --log-dir: cannot write (Is a directory)"
    ]
    ok = CliRunner().invoke(app, [*args, str(tmp_path / "logs")])
    assert ok.exit_code == 0, ok.output
    assert len(_read(tmp_path / "logs" / "a.mcap")["/tf"]) > 100
