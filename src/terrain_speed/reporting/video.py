"""A run as a video (`terrain-speed run --video`, the demo's): the recorded trace replayed in
MuJoCo's offscreen renderer behind a chase camera, the ground in its friction's colour (blue
on ice to brown on asphalt), a trail of the track driven, and an overlay of time, speed,
command, the bound that set it and mu; H.264 mp4 via imageio-ffmpeg.

The video replays the trace on a model and data of its own (the pose as recorded, the wheel
angles integrated from the encoders), so a run is the same with a video or without one.

The GL context is picked here rather than by `mujoco.Renderer`, whose backend is fixed when
mujoco is first imported (before the CLI knows a video is wanted): MUJOCO_GL as set, else EGL
on Linux (headless), else GLFW.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from terrain_speed.artifacts import ProblemError
from terrain_speed.control.speed_interface import SpeedModels
from terrain_speed.sim.loop import RunResult
from terrain_speed.sim.scene import GROUND_PRIORITY, build_spec
from terrain_speed.studies.case_study import VARIANTS, Cell, run_cell
from terrain_speed.studies.time_lost import CONSTANT
from terrain_speed.vehicle.jackal import WHEEL_NAMES, VehicleParams
from terrain_speed.world.course import Course

GL_BACKENDS = ("egl", "osmesa", "glfw", "cgl")
TRAIL_SPACING_M = 0.25  # one trail marker per this much of the track driven
MAX_TRAIL_MARKERS = 2000
# The trace's encoder columns in WHEEL_NAMES order (front left, right, rear left, right).
WHEEL_SPEED_KEYS = ("wheel_fl_radps", "wheel_fr_radps", "wheel_rl_radps", "wheel_rr_radps")


class VideoError(ProblemError):
    """A video that cannot be made here (no OpenGL context for offscreen rendering)."""


@dataclasses.dataclass(frozen=True)
class VideoParams:
    """The video's size, rate and chase camera."""

    width_px: int = 640
    height_px: int = 360
    fps: float = 25.0  # every other tick of the 50 Hz trace
    chase_distance_m: float = 4.0  # camera to vehicle
    chase_elevation_deg: float = -22.0  # looking down
    yaw_lag_s: float = 0.6  # the camera swings after the heading with this time constant
    quality: int = 6  # imageio-ffmpeg's 0-10 (libx264 crf from it)
    # Multisampling: 4x costs 3x the frame time in software GL (Mesa llvmpipe, 2 cores).
    antialias_samples: int = 0


@dataclasses.dataclass(frozen=True)
class VideoStats:
    """What `write_video` wrote: frames, seconds of run shown, and the time it took."""

    path: Path
    frames: int
    duration_s: float
    write_s: float
    size_bytes: int


# --- what each frame shows -----------------------------------------------------------------
def frame_rows(time_s: np.ndarray, fps: float) -> np.ndarray:
    """Returns the trace row shown in each frame: the latest tick at or before its time."""
    if len(time_s) == 0:
        return np.zeros(0, dtype=int)
    t0, t1 = float(time_s[0]), float(time_s[-1])
    frames = np.arange(t0, t1 + 0.5 / fps, 1.0 / fps)
    return np.clip(np.searchsorted(time_s, frames + 1e-9, side="right") - 1, 0, len(time_s) - 1)


def bounds_at(result: RunResult, time_s: np.ndarray) -> list[str]:
    """Returns the bound that set the command at each time ('constant' without decisions,
    '-' where the decisions kept no bound, e.g. a case-study cell read from its cache)."""
    decisions = result.info.get("decisions")
    if not decisions:
        return [CONSTANT] * len(time_s)
    if "bound" not in decisions or len(decisions["bound"]) == 0:
        return ["-"] * len(time_s)
    at = np.searchsorted(np.asarray(decisions["time_s"]), time_s + 1e-9, side="right") - 1
    bound = decisions["bound"]
    return [str(bound[i]) if i >= 0 else "-" for i in at.tolist()]


def overlay_text(traces: dict[str, np.ndarray], row: int, bound: str, mu: float) -> tuple[str, str]:
    """Returns the overlay's labels and values at a trace row (mjr_overlay's two columns)."""
    labels = "time\nspeed\ncommand\nbound\nmu"
    values = (
        f"{traces['time_s'][row]:6.2f} s\n{traces['speed_mps'][row]:5.2f} m/s\n"
        f"{traces['cmd_speed_mps'][row]:5.2f} m/s\n{bound}\n{mu:g}"
    )
    return labels, values


def wheel_angles_rad(traces: dict[str, np.ndarray]) -> np.ndarray:
    """Returns each wheel's angle (rows x WHEEL_NAMES), integrated from the encoder speeds."""
    t = np.asarray(traces["time_s"])
    dt = np.diff(t, prepend=t[:1])
    rates = [traces.get(k, np.zeros_like(t)) for k in WHEEL_SPEED_KEYS]
    return np.cumsum(np.stack(rates, axis=1) * dt[:, None], axis=0)


def chase_yaw_rad(yaw_rad: np.ndarray, time_s: np.ndarray, lag_s: float) -> np.ndarray:
    """Returns the camera's heading: the unwrapped vehicle yaw, low-passed (lag `lag_s`)."""
    yaw = np.unwrap(np.asarray(yaw_rad, dtype=float))
    out = yaw.copy()
    for i in range(1, len(yaw)):
        a = 1.0 - math.exp(-(time_s[i] - time_s[i - 1]) / lag_s) if lag_s > 0 else 1.0
        out[i] = out[i - 1] + a * (yaw[i] - out[i - 1])
    return out


# --- the scene ------------------------------------------------------------------------------
def render_model(
    course: Course, vehicle: VehicleParams | None, params: VideoParams
) -> mujoco.MjModel:
    """Returns the course's model for rendering: the run's scene plus a sky, a checkered
    floor, the ground in `friction_rgba` and an offscreen buffer of the video's size."""
    spec = build_spec(course, vehicle)
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.55, 0.7, 0.9],
        rgb2=[0.95, 0.97, 1.0],
        width=256,
        height=1536,
    )
    spec.add_texture(
        name="checker",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[1.0, 1.0, 1.0],
        rgb2=[0.82, 0.82, 0.82],
        width=64,
        height=64,
    )
    mat = spec.add_material(name="floor_checker", texrepeat=[1.0, 1.0], texuniform=True)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "checker"
    spec.geom("floor").material = "floor_checker"  # the plane; rgba (mu colour) tints it
    spec.visual.global_.offwidth = max(params.width_px, 640)
    spec.visual.global_.offheight = max(params.height_px, 480)
    spec.visual.map.zfar = 200.0
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = params.antialias_samples
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    model = spec.compile()
    ground = model.geom_priority == GROUND_PRIORITY  # rgba only: the physics is not run here
    model.geom_rgba[ground] = [friction_rgba(mu) for mu in model.geom_friction[ground, 0]]
    return model


# (log10 mu, rgb): ice blue, pale blue-grey at the paper's ice (0.09), grey-brown, brown.
_MU_STOPS = ((-2.3, (0.45, 0.72, 1.0)), (-1.0, (0.70, 0.80, 0.90)),
             (-0.3, (0.56, 0.50, 0.44)), (0.0, (0.50, 0.38, 0.28)))  # fmt: skip


def friction_rgba(mu: float) -> list[float]:
    """Returns the video's colour of ground of friction mu: blue on ice, brown on asphalt
    (the scene's own colours, stretched so the case study's mu tell apart)."""
    x = math.log10(max(float(mu), 1e-6))
    xs = [s[0] for s in _MU_STOPS]
    return [float(np.interp(x, xs, [s[1][k] for s in _MU_STOPS])) for k in range(3)] + [1.0]


class _TraceScene:
    """The recorded run on the render model: poses the vehicle at a trace row."""

    def __init__(self, model: mujoco.MjModel, result: RunResult, vehicle: VehicleParams):
        self.model, self.data = model, mujoco.MjData(model)
        tr = result.traces
        root = model.joint("root")
        self._root = int(root.qposadr[0])
        self._wheels = [int(model.joint(f"{w}_axle").qposadr[0]) for w in WHEEL_NAMES]
        self.pose = np.stack([tr[k] for k in ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")], 1)
        self.wheel_rad = wheel_angles_rad(tr)
        self.ground_z = np.asarray(tr["z_m"]) - vehicle.axle_height_m
        self.trail = _trail_rows(tr)

    def pose_at(self, row: int) -> None:
        """Sets the vehicle to trace row `row` and updates the kinematics."""
        self.data.qpos[self._root : self._root + 7] = self.pose[row]
        for adr, angle in zip(self._wheels, self.wheel_rad[row], strict=True):
            self.data.qpos[adr] = angle
        mujoco.mj_kinematics(self.model, self.data)

    def add_trail(self, scene: mujoco.MjvScene, row: int) -> None:
        """Adds the track driven up to `row` as small discs on the ground (user geoms)."""
        for k in self.trail[self.trail <= row][-MAX_TRAIL_MARKERS:]:
            if scene.ngeom >= scene.maxgeom:
                return
            x, y = self.pose[k, 0], self.pose[k, 1]
            mujoco.mjv_initGeom(
                scene.geoms[scene.ngeom],
                mujoco.mjtGeom.mjGEOM_CYLINDER,
                np.array([0.04, 0.004, 0.0]),
                np.array([x, y, self.ground_z[k] + 0.005]),
                np.eye(3).ravel(),
                np.array([0.95, 0.45, 0.1, 1.0], dtype=np.float32),
            )
            scene.ngeom += 1


def _trail_rows(traces: dict[str, np.ndarray]) -> np.ndarray:
    """Returns the trace rows of the trail markers: one per TRAIL_SPACING_M driven."""
    xy = np.stack([traces["x_m"], traces["y_m"]], axis=1)
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    driven = np.concatenate([[0.0], np.cumsum(step)])
    marks = np.floor(driven / TRAIL_SPACING_M)
    return np.flatnonzero(np.diff(marks, prepend=-1.0) > 0)


# --- offscreen rendering --------------------------------------------------------------------
def gl_backend() -> str:
    """Returns the OpenGL backend to render with (MUJOCO_GL, set to EGL on Linux if unset)."""
    os.environ.setdefault("MUJOCO_GL", "egl" if sys.platform.startswith("linux") else "glfw")
    name = os.environ["MUJOCO_GL"].lower().strip()
    return name if name in GL_BACKENDS else "glfw"


def _gl_context(width_px: int, height_px: int) -> Any:
    """Returns a current OpenGL context of the backend `gl_backend` names."""
    module = importlib.import_module(f"mujoco.{gl_backend()}")
    context = module.GLContext(width_px, height_px)
    context.make_current()
    return context


def _gl_errors() -> tuple[type[BaseException], ...]:
    """Returns the exceptions an unavailable OpenGL backend raises (PyOpenGL's, if present)."""
    errors: list[type[BaseException]] = [ImportError, OSError, RuntimeError, mujoco.FatalError]
    try:
        from OpenGL import error as gl_error  # type: ignore[import-untyped]

        errors.append(gl_error.Error)
    except ImportError:
        pass
    return tuple(errors)


class Offscreen:
    """An offscreen OpenGL frame buffer that renders a model's scene to RGB arrays."""

    def __init__(self, model: mujoco.MjModel, width_px: int, height_px: int):
        try:
            self._gl = _gl_context(width_px, height_px)
            self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        except _gl_errors() as err:
            line = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise VideoError(
                f"--video: no OpenGL context for offscreen rendering "
                f"(MUJOCO_GL={os.environ.get('MUJOCO_GL', '')}): {line}"
            ) from None
        self.model = model
        self.scene = mujoco.MjvScene(model, maxgeom=model.ngeom + MAX_TRAIL_MARKERS + 100)
        self.option = mujoco.MjvOption()
        self.perturb = mujoco.MjvPerturb()
        self.rect = mujoco.MjrRect(0, 0, width_px, height_px)
        self._rgb = np.zeros((height_px, width_px, 3), dtype=np.uint8)

    def update(self, data: mujoco.MjData, camera: mujoco.MjvCamera) -> mujoco.MjvScene:
        """Returns the scene of `data` seen by `camera` (user geoms may be added to it)."""
        mujoco.mjv_updateScene(
            self.model, data, self.option, self.perturb, camera,
            mujoco.mjtCatBit.mjCAT_ALL, self.scene,
        )  # fmt: skip
        return self.scene

    def render(self, overlay: tuple[str, str], caption: str) -> np.ndarray:
        """Returns the scene as an (H, W, 3) uint8 frame with the overlay drawn on it."""
        mujoco.mjr_render(self.rect, self.scene, self._mjr)
        font = mujoco.mjtFont.mjFONT_NORMAL
        mujoco.mjr_overlay(font, mujoco.mjtGridPos.mjGRID_TOPLEFT, self.rect, *overlay, self._mjr)
        mujoco.mjr_overlay(font, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, self.rect, caption, "",
                           self._mjr)  # fmt: skip
        mujoco.mjr_readPixels(self._rgb, None, self.rect, self._mjr)
        return np.flipud(self._rgb).copy()

    def close(self) -> None:
        """Frees the GL resources."""
        self._mjr.free()
        self._gl.free()


def check_rendering() -> None:
    """Raises VideoError unless an offscreen OpenGL context can be made here (fail fast)."""
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    Offscreen(model, 16, 16).close()


# --- writing ---------------------------------------------------------------------------------
def write_video(
    path: Path,
    course: Course,
    result: RunResult,
    caption: str,
    params: VideoParams | None = None,
    vehicle: VehicleParams | None = None,
) -> VideoStats:
    """Writes the run's video (H.264 mp4) from its trace; raises VideoError without GL."""
    import imageio.v2 as imageio

    params = params or VideoParams()
    vehicle = vehicle or VehicleParams()
    tr = result.traces
    if not tr or len(tr["time_s"]) == 0:
        raise VideoError(f"{path}: (video): the run recorded no trace to render")
    t0 = time.perf_counter()
    scene = _TraceScene(render_model(course, vehicle, params), result, vehicle)
    screen = Offscreen(scene.model, params.width_px, params.height_px)
    rows = frame_rows(np.asarray(tr["time_s"]), params.fps)
    bounds = bounds_at(result, np.asarray(tr["time_s"])[rows])
    mus = course.friction_at(np.asarray(tr["x_m"])[rows], np.asarray(tr["y_m"])[rows])
    yaw = chase_yaw_rad(tr["yaw_rad"], np.asarray(tr["time_s"]), params.yaw_lag_s)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance = params.chase_distance_m
    camera.elevation = params.chase_elevation_deg
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    writer = imageio.get_writer(
        tmp, format="FFMPEG", fps=params.fps, codec="libx264", quality=params.quality,
        macro_block_size=8, ffmpeg_log_level="error", output_params=["-preset", "veryfast"],
    )  # fmt: skip
    try:
        for row, bound, mu in zip(rows.tolist(), bounds, mus.tolist(), strict=True):
            scene.pose_at(row)
            camera.lookat[:] = scene.pose[row, :3]
            camera.azimuth = math.degrees(yaw[row])
            scene.add_trail(screen.update(scene.data, camera), row)
            writer.append_data(screen.render(overlay_text(tr, row, bound, mu), caption))
        writer.close()
        os.replace(tmp, path)
    finally:
        writer.close()
        screen.close()
        tmp.unlink(missing_ok=True)
    duration = float(tr["time_s"][rows[-1]] - tr["time_s"][rows[0]])
    size = path.stat().st_size
    return VideoStats(path, len(rows), duration, time.perf_counter() - t0, size)


# --- the demo's video -----------------------------------------------------------------------
def instructive_cell(cells: Sequence[Cell]) -> Cell | None:
    """Returns the case-study cell the demo films: of the adaptive planner's successful runs,
    the one with the most replans, then the lowest mu, walls before open; with no success,
    its run on the lowest mu; None without an adaptive run."""
    runs = [c for c in cells if c.row["planner"] == "adaptive" and c.result is not None]
    ok = [c for c in runs if c.row["success"]]
    if ok:
        return min(ok, key=lambda c: (-c.row["replans"], c.row["mu"], c.row["variant"] != "walls"))
    return min(runs, key=lambda c: c.row["mu"], default=None)


def write_cell_video(
    out_dir: Path,
    cells: Sequence[Cell],
    courses: Mapping[tuple[float, str], Course],
    base: Course,
    models: SpeedModels | None,
) -> tuple[str, VideoStats] | None:
    """Writes the video of `instructive_cell` into `out_dir`; returns its caption and stats.

    The cell's run is rendered as the case study holds it; a cell read from the case study's
    cache keeps no bounds, so that one cell is run again (the same run: the loop is
    deterministic) for the overlay's bound."""
    cell = instructive_cell(cells)
    if cell is None or cell.result is None:
        return None
    row, result = cell.row, cell.result
    if not result.traces or "bound" not in (result.info.get("decisions") or {}):
        rerun = run_cell(base, VARIANTS[row["variant"]], row["mu"], row["planner"], models)
        result = rerun.result or result
    course = courses[(row["mu"], row["variant"])]
    name = f"video_mu{row['mu']:g}_{row['variant']}_{row['planner']}.mp4"
    stats = write_video(Path(out_dir) / name, course, result,
                        f"{row['planner']}, mu={row['mu']:g}, {row['variant']}")  # fmt: skip
    why = "the successful adaptive run with the most replans"
    if not row["success"]:
        why = "no adaptive run succeeded: the one on the lowest mu"
    caption = (
        f"{row['planner']} on mu = {row['mu']:g} ({row['variant']}): "
        f"{'success' if row['success'] else 'FAIL'}, {result.time_s:.1f} s, "
        f"{row['replans']} replans ({why})"
    )
    return caption, stats


__all__ = [
    "Offscreen",
    "VideoError",
    "VideoParams",
    "VideoStats",
    "check_rendering",
    "frame_rows",
    "instructive_cell",
    "write_cell_video",
    "write_video",
]
