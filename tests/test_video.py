"""The run's video (`run --video`, reporting/video.py): frames read back, the run unchanged
by rendering, the overlay's read-outs, the demo's choice of cell, and the no-GL error."""

from __future__ import annotations

import math

import imageio.v2 as imageio
import numpy as np
import pytest
import yaml
from fakes import AnalyticModels, course_of
from typer.testing import CliRunner

from terrain_speed.cli import app, plan_commands
from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.planning import AdaptivePlanner, PlannerParams
from terrain_speed.planning.trace import BOUND_FLAT
from terrain_speed.reporting import video
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.case_study import Cell

# About 6 m: a straight and a 45 deg left turn (4 s at 1.5 m/s).
PATH = {"name": "p", "waypoints": [[0.0, 0.0], [3.0, 0.0], [5.0, 2.0]]}


@pytest.fixture(scope="module")
def gl() -> None:
    """Skips the test where offscreen OpenGL (MUJOCO_GL, EGL by default) is unavailable."""
    try:
        video.check_rendering()
    except video.VideoError as err:
        pytest.skip(f"no offscreen OpenGL here: {err}")


@pytest.fixture(scope="module")
def short_run():
    course = course_of([PATH], mu=0.3, walls=True)
    return course, Simulation(course).run(ConstantSpeed(1.5))


def _frames(path) -> list[np.ndarray]:
    return [np.asarray(f) for f in imageio.mimread(path, memtest=False)]


def test_video_frames_show_the_moving_vehicle(gl, short_run, tmp_path):
    course, result = short_run
    assert result.success and 3.0 < result.time_s < 6.0
    out = tmp_path / "run.mp4"
    before = {k: v.copy() for k, v in result.traces.items()}
    stats = video.write_video(out, course, result, "constant 1.5 m/s")
    frames = _frames(out)
    t = result.traces["time_s"]
    assert stats.frames == len(frames) == math.floor((t[-1] - t[0]) * 25.0 + 1e-6) + 1
    assert stats.size_bytes == out.stat().st_size > 10_000
    assert all(f.shape == (360, 640, 3) for f in frames)
    assert min(float(f.std()) for f in frames) > 5.0  # every frame shows a scene
    steps = [
        np.abs(a.astype(int) - b.astype(int)).mean()
        for a, b in zip(frames[:-1], frames[1:], strict=True)
    ]
    assert np.median(steps) > 0.5  # the camera follows the vehicle: the picture changes
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 5.0
    for k, v in before.items():  # rendering reads the trace, never writes it
        np.testing.assert_array_equal(result.traces[k], v)
    assert not list(tmp_path.glob(".*tmp*")), "the temp file is left behind"


def test_ground_is_in_the_colour_of_its_friction(gl, tmp_path):
    """Ice (the paper's 0.09) renders blue, asphalt brown: the floor beside the track."""
    tint = {}
    for mu in (0.09, 1.0):
        course = course_of([PATH], mu=mu)
        result = Simulation(course).run(ConstantSpeed(0.5), stop_at_failure=True)
        result.traces = {k: v[:30] for k, v in result.traces.items()}  # 0.6 s is enough
        out = tmp_path / f"mu{mu}.mp4"
        video.write_video(out, course, result, "")
        floor = _frames(out)[-1][300:350, 400:600].reshape(-1, 3).mean(axis=0)
        tint[mu] = floor[2] - floor[0]  # blue minus red
    assert tint[0.09] > 20.0 > -20.0 > tint[1.0], tint


def test_run_with_video_drives_the_same_run(gl, tmp_path, monkeypatch):
    course_file = tmp_path / "c.yaml"
    spec = {"name": "c", "friction": 0.5, "deviation_m": 1.0, "walls": False, "paths": [PATH]}
    course_file.write_text(yaml.safe_dump(spec))
    runs = []
    drive = plan_commands._drive
    monkeypatch.setattr(plan_commands, "_drive", lambda *a: runs.append(drive(*a)) or runs[-1])
    argv = ["run", str(course_file), "--planner", "constant", "--speed", "1.5", "--json"]
    plain = CliRunner().invoke(app, argv)
    out = tmp_path / "v.mp4"
    filmed = CliRunner().invoke(app, [*argv, "--video", str(out)])
    assert plain.exit_code == filmed.exit_code == 0, (plain.output, filmed.output)
    a, b = runs
    assert a.traces.keys() == b.traces.keys() and len(a.traces["time_s"]) > 100
    for k in a.traces:
        np.testing.assert_array_equal(a.traces[k], b.traces[k], err_msg=k)
    assert {k: v for k, v in a.metrics().items() if k != "wall_time_s"} == {
        k: v for k, v in b.metrics().items() if k != "wall_time_s"
    }
    assert len(_frames(out)) == len(video.frame_rows(b.traces["time_s"], 25.0))


def _no_gl(*_args):
    raise RuntimeError("Cannot initialize a headless EGL display.")


def test_no_gl_is_one_line_and_exit_code_2(tmp_path, monkeypatch):
    course_file = tmp_path / "c.yaml"
    spec = {"name": "c", "friction": 0.5, "deviation_m": 1.0, "walls": False, "paths": [PATH]}
    course_file.write_text(yaml.safe_dump(spec))
    monkeypatch.setattr(video, "_gl_context", _no_gl)
    ran = []
    monkeypatch.setattr(plan_commands, "_drive", lambda *a: ran.append(a))
    out = tmp_path / "v.mp4"
    argv = ["run", str(course_file), "--planner", "constant", "--speed", "1", "--video", str(out)]
    result = CliRunner().invoke(app, argv)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: --video: no OpenGL context") and "EGL" in lines[0]
    assert "Traceback" not in result.output + result.stderr
    assert not ran and not out.exists()  # refused before the run


def test_video_must_be_an_mp4(tmp_path):
    course_file = tmp_path / "c.yaml"
    spec = {"name": "c", "friction": 0.5, "deviation_m": 1.0, "walls": False, "paths": [PATH]}
    course_file.write_text(yaml.safe_dump(spec))
    argv = ["run", str(course_file), "--planner", "constant", "--speed", "1"]
    result = CliRunner().invoke(app, [*argv, "--video", str(tmp_path / "v.avi")])
    assert result.exit_code == 2
    assert "--video:" in result.stderr and "must end in .mp4" in result.stderr


def test_frames_sample_the_trace_at_the_video_rate():
    t = np.round(np.arange(0, 101) * 0.02, 6)  # 2 s at 50 Hz
    rows = video.frame_rows(t, 25.0)
    assert len(rows) == 51
    np.testing.assert_array_equal(rows, np.arange(0, 101, 2))
    assert len(video.frame_rows(np.zeros(0), 25.0)) == 0


def test_overlay_reads_the_bound_of_each_tick():
    course = course_of([PATH], mu=0.3)
    result = Simulation(course).run(AdaptivePlanner(AnalyticModels(), PlannerParams()))
    t = result.traces["time_s"]
    bounds = video.bounds_at(result, t)
    assert bounds == list(result.info["decisions"]["bound"][: len(t)])
    assert BOUND_FLAT in bounds
    labels, values = video.overlay_text(result.traces, 10, bounds[10], 0.3)
    assert labels.splitlines() == ["time", "speed", "command", "bound", "mu"]
    assert values.splitlines()[0].strip() == f"{t[10]:.2f} s"
    assert values.splitlines()[3:] == [bounds[10], "0.3"]
    constant = Simulation(course).run(ConstantSpeed(1.0))
    assert set(video.bounds_at(constant, constant.traces["time_s"])) == {"constant"}


def test_wheel_angles_integrate_the_encoders():
    t = np.arange(0, 51) * 0.02
    spin = {f"wheel_{w}_radps": np.full(51, 10.0) for w in ("fl", "fr", "rl", "rr")}
    angles = video.wheel_angles_rad({"time_s": t, **spin})
    np.testing.assert_allclose(angles[-1], 10.0)  # 1 s at 10 rad/s
    np.testing.assert_allclose(angles[0], 0.0)


def test_chase_camera_follows_the_heading_with_a_lag():
    t = np.arange(0, 200) * 0.02
    yaw = np.where(t < 1.0, 0.0, 3.0)  # wraps past pi: unwrapped, not swung back
    cam = video.chase_yaw_rad(np.angle(np.exp(1j * yaw)), t, lag_s=0.5)
    assert cam[49] == 0.0 and 0.0 < cam[60] < 3.0
    assert abs(cam[-1] - 3.0) < 0.05


def _cell(mu: float, variant: str, planner: str, success: bool, replans: int) -> Cell:
    row = {"mu": mu, "variant": variant, "planner": planner, "success": success}
    return Cell({**row, "replans": replans}, result=object())  # type: ignore[arg-type]


def test_demo_films_the_successful_adaptive_run_with_most_replans():
    cells = [
        _cell(1.0, "walls", "adaptive", True, 1),
        _cell(0.09, "open", "adaptive", True, 2),
        _cell(0.09, "walls", "adaptive", True, 2),
        _cell(0.05, "walls", "adaptive", False, 5),
        _cell(0.05, "walls", "curvature", True, 9),
    ]
    pick = video.instructive_cell(cells)
    assert pick is not None and (pick.row["mu"], pick.row["variant"]) == (0.09, "walls")
    fails = [_cell(0.5, "walls", "adaptive", False, 0), _cell(0.05, "open", "adaptive", False, 0)]
    assert video.instructive_cell(fails).row["mu"] == 0.05  # type: ignore[union-attr]
    assert video.instructive_cell([_cell(0.5, "walls", "constant_0.2", True, 0)]) is None


def test_friction_colours_run_from_blue_to_brown():
    rgb = {mu: video.friction_rgba(mu)[:3] for mu in (0.009, 0.05, 0.09, 0.5, 1.0)}
    blue_minus_red = [rgb[mu][2] - rgb[mu][0] for mu in sorted(rgb)]
    assert all(a > b for a, b in zip(blue_minus_red[:-1], blue_minus_red[1:], strict=True))
    assert blue_minus_red[0] > 0.3 and blue_minus_red[-1] < -0.15
    assert video.friction_rgba(1e-4) == video.friction_rgba(0.005)  # clamped at the ends
