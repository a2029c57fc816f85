"""ROS 2 message definitions (Humble) and builders of the messages a run's log holds.

`msgdef` returns a type's definition in the form MCAP's ROS 2 profile stores as a schema
(the type's fields, then each type it uses after a line of '=' and 'MSG: pkg/Type'), from
the field lists below: only the types a log needs. The builders return plain dicts, which
`mcap_ros2` encodes as CDR; angles in radians, times in seconds of simulation time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

Msg = dict[str, Any]

# Fields of each type, as the ROS 2 Humble .msg files declare them (comments and defaults
# left out).
FIELDS: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "std_msgs/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose",
    "geometry_msgs/PoseWithCovariance": "geometry_msgs/Pose pose\nfloat64[36] covariance",
    "geometry_msgs/Twist": "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular",
    "geometry_msgs/TwistWithCovariance": "geometry_msgs/Twist twist\nfloat64[36] covariance",
    "geometry_msgs/Transform": (
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"
    ),
    "geometry_msgs/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform"
    ),
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms",
    "nav_msgs/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\n"
        "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist"
    ),
    "nav_msgs/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
    "sensor_msgs/JointState": (
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
        "float64[] effort"
    ),
    "sensor_msgs/Imu": (
        "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
        "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
        "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
        "float64[9] linear_acceleration_covariance"
    ),
    "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data",
    "visualization_msgs/UVCoordinate": "float32 u\nfloat32 v",
    "visualization_msgs/MeshFile": "string filename\nuint8[] data",
    "visualization_msgs/Marker": (
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
        "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
        "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
        "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
        "builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n"
        "std_msgs/ColorRGBA[] colors\nstring texture_resource\n"
        "sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\n"
        "string text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\n"
        "bool mesh_use_embedded_materials"
    ),
    "visualization_msgs/MarkerArray": "visualization_msgs/Marker[] markers",
    "diagnostic_msgs/KeyValue": "string key\nstring value",
    "diagnostic_msgs/DiagnosticStatus": (
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\n"
        "byte level\nstring name\nstring message\nstring hardware_id\n"
        "diagnostic_msgs/KeyValue[] values"
    ),
    "diagnostic_msgs/DiagnosticArray": (
        "std_msgs/Header header\ndiagnostic_msgs/DiagnosticStatus[] status"
    ),
}
_SEPARATOR = "=" * 80
MARKER_CUBE, MARKER_LINE_STRIP, MARKER_TRIANGLE_LIST = 1, 4, 11
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = 0, 1, 2


def _used_types(name: str) -> list[str]:
    """Returns the message types `name`'s fields use, in order of first use (depth first)."""
    out: list[str] = []

    def visit(type_name: str) -> None:
        for line in FIELDS[type_name].splitlines():
            kind = line.split()[0].split("[")[0]
            if "=" in line or "/" not in kind or kind in out:
                continue
            out.append(kind)
            visit(kind)

    visit(name)
    return out


def msgdef(name: str) -> str:
    """Returns the schema text of type `name` ('pkg/Type'): its fields and every type used."""
    parts = [FIELDS[name]]
    for used in _used_types(name):
        parts.append(f"{_SEPARATOR}\nMSG: {used}\n{FIELDS[used]}")
    return "\n".join(parts) + "\n"


# --- builders ------------------------------------------------------------------------------
def nanoseconds(t_s: float) -> int:
    """Returns a time in seconds as whole nanoseconds (a log time)."""
    return round(t_s * 1e9)


def stamp(t_s: float) -> Msg:
    """Returns builtin_interfaces/Time for `t_s` seconds."""
    sec, nanosec = divmod(nanoseconds(t_s), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def header(t_s: float, frame_id: str) -> Msg:
    """Returns std_msgs/Header."""
    return {"stamp": stamp(t_s), "frame_id": frame_id}


def vector3(x: float, y: float, z: float) -> Msg:
    """Returns geometry_msgs/Vector3 (or Point: the same fields)."""
    return {"x": float(x), "y": float(y), "z": float(z)}


def quaternion(w: float, x: float, y: float, z: float) -> Msg:
    """Returns geometry_msgs/Quaternion from (w, x, y, z), MuJoCo's order."""
    return {"x": float(x), "y": float(y), "z": float(z), "w": float(w)}


def yaw_quaternion(yaw_rad: float) -> Msg:
    """Returns the rotation by `yaw_rad` about z."""
    return quaternion(math.cos(0.5 * yaw_rad), 0.0, 0.0, math.sin(0.5 * yaw_rad))


def pose(position: Sequence[float], orientation: Msg) -> Msg:
    """Returns geometry_msgs/Pose at (x, y, z)."""
    return {"position": vector3(*position), "orientation": orientation}


def twist(linear: Sequence[float], angular: Sequence[float]) -> Msg:
    """Returns geometry_msgs/Twist."""
    return {"linear": vector3(*linear), "angular": vector3(*angular)}


def color(rgba: Sequence[float]) -> Msg:
    """Returns std_msgs/ColorRGBA."""
    r, g, b, a = (float(c) for c in rgba)
    return {"r": r, "g": g, "b": b, "a": a}


def diagonal(values: Sequence[float]) -> list[float]:
    """Returns the row-major square matrix with `values` on its diagonal (a covariance)."""
    n = len(values)
    return [float(values[i]) if i == j else 0.0 for i in range(n) for j in range(n)]


def path_msg(t_s: float, frame_id: str, points: Sequence[Sequence[float]]) -> Msg:
    """Returns nav_msgs/Path through (x, y, z) points, each pose facing the next point."""
    poses = []
    for i, p in enumerate(points):
        a, b = (p, points[i + 1]) if i + 1 < len(points) else (points[max(i - 1, 0)], p)
        yaw = math.atan2(b[1] - a[1], b[0] - a[0])
        poses.append({"header": header(t_s, frame_id), "pose": pose(p, yaw_quaternion(yaw))})
    return {"header": header(t_s, frame_id), "poses": poses}


def marker(
    ns: str,
    marker_id: int,
    kind: int,
    rgba: Sequence[float],
    points: Sequence[Sequence[float]] = (),
    scale: Sequence[float] = (1.0, 1.0, 1.0),
    where: Msg | None = None,
    frame_id: str = "odom",
) -> Msg:
    """Returns a visualization_msgs/Marker that lasts for ever (lifetime 0), at t = 0."""
    return {
        "header": header(0.0, frame_id),
        "ns": ns,
        "id": marker_id,
        "type": kind,
        "action": 0,
        "pose": where or pose((0.0, 0.0, 0.0), quaternion(1.0, 0.0, 0.0, 0.0)),
        "scale": vector3(*scale),
        "color": color(rgba),
        "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False,
        "points": [vector3(*p) for p in points],
    }


def key_values(values: dict[str, Any]) -> list[Msg]:
    """Returns diagnostic_msgs/KeyValue entries, numbers written with full precision."""
    out = []
    for key, value in values.items():
        if isinstance(value, float):
            text = repr(value)
        elif isinstance(value, bool):
            text = "true" if value else "false"
        else:
            text = str(value)
        out.append({"key": key, "value": text})
    return out
