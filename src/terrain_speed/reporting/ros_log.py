"""A run as an MCAP log of ROS 2 messages, to open in Foxglove or replay with ros2 bag.

Built after the run from what it recorded (`RunResult.traces` and the planner's decision
trace): the simulation is not touched. Every message is stamped with simulation time
(header.stamp and the MCAP log time, 0 at the start). Frames follow REP 105: `odom` is the
course's x-y frame (z up), `base_link` the chassis; the topics are in docs/logs.md.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import io
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from mcap_ros2.writer import Writer

from terrain_speed.artifacts import ProblemError, write_atomic
from terrain_speed.planning.trace import (
    BOUND_FALLBACK,
    BOUND_HALT,
    BOUND_RUNAWAY,
    BOUND_STALE,
    COLUMNS,
)
from terrain_speed.reporting.ros_messages import (
    LEVEL_ERROR,
    LEVEL_OK,
    LEVEL_WARN,
    Msg,
    diagonal,
    header,
    key_values,
    msgdef,
    nanoseconds,
    path_msg,
    pose,
    quaternion,
    twist,
    vector3,
)
from terrain_speed.reporting.ros_terrain import path_points, terrain_markers
from terrain_speed.sim.loop import RunResult
from terrain_speed.sim.sensors import SensorParams
from terrain_speed.vehicle.jackal import WHEEL_NAMES
from terrain_speed.world.course import Course

ODOM_FRAME, BASE_FRAME = "odom", "base_link"
# The Jackal's wheel joints as its ROS 2 description names them, in WHEEL_NAMES order.
JOINT_NAMES = tuple(f"{w}_wheel_joint" for w in WHEEL_NAMES)
TOPICS = {
    "/tf": "tf2_msgs/TFMessage",
    "/odom": "nav_msgs/Odometry",
    "/cmd_vel": "geometry_msgs/Twist",
    "/joint_states": "sensor_msgs/JointState",
    "/imu": "sensor_msgs/Imu",
    "/plan": "nav_msgs/Path",
    "/plan/active": "nav_msgs/Path",
    "/terrain": "visualization_msgs/MarkerArray",
    "/planner/decision": "diagnostic_msgs/DiagnosticArray",
}
_IMU_KEYS = ("gyro_x_radps", "gyro_y_radps", "gyro_z_radps", "accel_x_mps2", "accel_y_mps2",
             "accel_z_mps2")  # fmt: skip
_WHEEL_KEYS = tuple(f"wheel_{w}_radps" for w in ("fl", "fr", "rl", "rr"))
# The decision's level: a stop for a fault or a guard warns, stopping for good is an error.
_LEVELS = {BOUND_STALE: LEVEL_WARN, BOUND_FALLBACK: LEVEL_WARN, BOUND_RUNAWAY: LEVEL_WARN,
           BOUND_HALT: LEVEL_ERROR}  # fmt: skip


class LogError(ProblemError):
    """A run that cannot be logged (nothing recorded), or a log path that cannot be used."""


@dataclasses.dataclass(frozen=True)
class LogSummary:
    """What a log holds and what writing it cost."""

    path: Path
    messages: dict[str, int]  # per topic
    size_bytes: int
    write_s: float


def foxglove_layout_path() -> Path:
    """Returns the packaged Foxglove layout that opens these logs (docs/logs.md)."""
    return Path(
        str(importlib.resources.files("terrain_speed") / "reporting" / "foxglove_layout.json")
    )


def log_path_problems(path: Path, flag: str) -> list[str]:
    """Returns one line per reason `path` cannot take a log (suffix, folder)."""
    problems = []
    if path.suffix.lower() != ".mcap":
        problems.append(f"{path}: {flag}: must end in .mcap")
    if not path.parent.is_dir():
        problems.append(f"{path}: {flag}: folder {path.parent} does not exist")
    elif path.is_dir():
        problems.append(f"{path}: {flag}: is a directory")
    return problems


def yaw_rate_radps(traces: dict[str, np.ndarray]) -> np.ndarray:
    """Returns the yaw rate along the trace (central differences of the unwrapped yaw)."""
    t, yaw = traces["time_s"], np.unwrap(traces["yaw_rad"])
    return np.gradient(yaw, t) if len(t) > 1 else np.zeros_like(t)


def _imu_covariances(p: SensorParams) -> tuple[list[float], list[float]]:
    """Returns the gyro's and accelerometer's covariance: white noise plus the run's bias."""
    gyro = p.gyro_noise_radps**2 + p.gyro_bias_radps**2
    accel = p.accel_noise_mps2**2 + p.accel_bias_mps2**2
    return diagonal([gyro] * 3), diagonal([accel] * 3)


class _Log:
    """The writer with one schema per type, and a count of messages per topic."""

    def __init__(self, stream: io.BytesIO):
        self.writer = Writer(stream)
        # Schema names in full ('pkg/msg/Type'), as rosbag2 records them.
        self.schemas = {
            t: self.writer.register_msgdef(t.replace("/", "/msg/"), msgdef(t))
            for t in sorted(set(TOPICS.values()))
        }
        self.counts: dict[str, int] = {}

    def write(self, topic: str, t_s: float, msg: Msg) -> None:
        n = self.counts.get(topic, 0)
        self.writer.write_message(topic, self.schemas[TOPICS[topic]], msg,
                                  log_time=nanoseconds(t_s), sequence=n)  # fmt: skip
        self.counts[topic] = n + 1


def _tick_messages(
    traces: dict[str, np.ndarray], sensors: SensorParams
) -> Iterator[tuple[int, str, Msg]]:
    """Yields (tick, topic, message) of every tick's state, command and readings."""
    tr = {k: v.tolist() for k, v in traces.items()}
    yaw_rate = yaw_rate_radps(traces).tolist()
    has_imu = all(k in tr for k in _IMU_KEYS)
    gyro_cov, accel_cov = _imu_covariances(sensors)
    dt = np.diff(traces["time_s"], prepend=traces["time_s"][0])
    wheel_angle = np.cumsum(np.column_stack([traces[k] for k in _WHEEL_KEYS]) * dt[:, None], 0)
    zero36 = [0.0] * 36
    for i, t in enumerate(tr["time_s"]):
        position = (tr["x_m"][i], tr["y_m"][i], tr["z_m"][i])
        q = quaternion(tr["qw"][i], tr["qx"][i], tr["qy"][i], tr["qz"][i])
        h = header(t, ODOM_FRAME)
        transform = {"translation": vector3(*position), "rotation": q}
        tf = {"header": h, "child_frame_id": BASE_FRAME, "transform": transform}
        yield i, "/tf", {"transforms": [tf]}
        body = twist((tr["speed_mps"][i], 0.0, 0.0), (0.0, 0.0, yaw_rate[i]))
        yield i, "/odom", {"header": h, "child_frame_id": BASE_FRAME,
                           "pose": {"pose": pose(position, q), "covariance": zero36},
                           "twist": {"twist": body, "covariance": zero36}}  # fmt: skip
        cmd = (tr["cmd_speed_mps"][i], 0.0, 0.0), (0.0, 0.0, tr["cmd_yaw_rate_radps"][i])
        yield i, "/cmd_vel", twist(*cmd)
        yield i, "/joint_states", {"header": header(t, BASE_FRAME), "name": list(JOINT_NAMES),
                                   "position": wheel_angle[i].tolist(),
                                   "velocity": [tr[k][i] for k in _WHEEL_KEYS],
                                   "effort": []}  # fmt: skip
        if has_imu:
            g, a = (tr[k][i] for k in _IMU_KEYS[:3]), (tr[k][i] for k in _IMU_KEYS[3:])
            yield i, "/imu", {"header": header(t, BASE_FRAME), "orientation": q,
                              "orientation_covariance": [0.0] * 9,
                              "angular_velocity": vector3(*g),
                              "angular_velocity_covariance": gyro_cov,
                              "linear_acceleration": vector3(*a),
                              "linear_acceleration_covariance": accel_cov}  # fmt: skip


def decision_message(decisions: dict[str, Any], i: int, path_names: list[str]) -> Msg:
    """Returns the planner's decision at row `i` as a DiagnosticArray of one status."""
    row = {name: decisions[name][i] for name in COLUMNS}
    values = {k: v.item() if hasattr(v, "item") else v for k, v in row.items()}
    values["path_name"] = path_names[int(values["path"])]
    bound, why = str(values["bound"]), str(values["why"])
    status = {"level": _LEVELS.get(bound, LEVEL_OK), "name": "planner",
              "message": f"{bound}: {why}" if why else bound, "hardware_id": "terrain_speed",
              "values": key_values(values)}  # fmt: skip
    return {"header": header(float(values["time_s"]), BASE_FRAME), "status": [status]}


def _write_course(log: _Log, course: Course, active: list[int], times: list[float]) -> None:
    """Writes the terrain and every path at t = 0, and the active path whenever it changes."""
    log.write("/terrain", 0.0, {"markers": terrain_markers(course)})
    points = [path_points(p).tolist() for p in course.paths]
    for pts in points:
        log.write("/plan", 0.0, path_msg(0.0, ODOM_FRAME, pts))
    for i, k in enumerate(active):
        if i == 0 or k != active[i - 1]:
            log.write("/plan/active", times[i], path_msg(times[i], ODOM_FRAME, points[k]))


def _metadata(course: Course, result: RunResult, title: str) -> dict[str, str]:
    """Returns the run's outcome as MCAP metadata (strings)."""
    out = {"title": title, "course": course.name, "path_taken": result.path_taken}
    out.update({k: str(v) for k, v in result.metrics().items()})
    return out


def write_run_log(
    path: Path,
    course: Course,
    result: RunResult,
    sensors: SensorParams | None = None,
    title: str = "",
) -> LogSummary:
    """Writes the run `result` on `course` as an MCAP file at `path` (atomically); `sensors`:
    the noise the run's sensors had (their covariances), default the simulation's."""
    t0 = time.perf_counter()
    traces = result.traces
    if not traces or len(traces.get("time_s", ())) == 0:
        raise LogError(f"{path}: (log): the run recorded no ticks (record_traces off?)")
    decisions = result.info.get("decisions")
    stream = io.BytesIO()
    log = _Log(stream)
    times = traces["time_s"].tolist()
    _write_course(log, course, traces["path"].astype(int).tolist(), times)
    names = [p.name for p in course.paths]
    rows = [] if decisions is None else [
        (float(t), decision_message(decisions, j, names)) for j, t in enumerate(decisions["time_s"])
    ]  # fmt: skip
    for i, topic, msg in _tick_messages(traces, sensors or SensorParams()):
        log.write(topic, times[i], msg)
        if topic == "/cmd_vel" and i < len(rows):  # decision i is tick i's
            log.write("/planner/decision", *rows[i])
    for row in rows[len(times) :]:  # the tick the run ended on, after the command
        log.write("/planner/decision", *row)
    log.writer.add_metadata("terrain_speed.run", _metadata(course, result, title))
    if decisions is not None:
        events = {f"{k:04d}": e for k, e in enumerate(decisions["events"])}
        log.writer.add_metadata("terrain_speed.events", events)
    log.writer.finish()
    data = stream.getvalue()
    write_atomic(Path(path), data)
    return LogSummary(Path(path), dict(log.counts), len(data), time.perf_counter() - t0)


@dataclasses.dataclass(frozen=True)
class CourseLogs:
    """A campaign's logs: one MCAP file per course file, named after it, in `directory`."""

    directory: str
    title: str = ""

    def path_for(self, course_file: Path) -> Path:
        """Returns the log of a course file."""
        return Path(self.directory) / f"{Path(course_file).stem}.mcap"

    def missing(self, course_file: Path) -> bool:
        """Returns True if the course file has no log yet."""
        return not self.path_for(course_file).exists()

    def __call__(self, course_file: Path, course: Course, result: RunResult) -> None:
        """Writes the log of one campaign run, or raises LogError naming it."""
        path = self.path_for(course_file)
        try:
            write_run_log(path, course, result, title=self.title)
        except OSError as err:
            raise LogError(f"{path}: --log-dir: cannot write ({err.strerror})") from None
