"""Baselines: Nav2's curvature regulation and the best-safe-constant-speed search."""

from __future__ import annotations

import math

import numpy as np
import pytest

from terrain_speed.control.baselines import (
    ConstantSpeed,
    CurvatureParams,
    CurvatureRegulated,
    curvature_at,
    regulated_speed_mps,
)
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.best_constant import best_safe_constant_speed
from terrain_speed.trials import FlatTrial
from terrain_speed.world.course import build_course, parse_course
from terrain_speed.world.geometry import ResampledPath


def test_regulated_speed_follows_nav2_rule():
    p = CurvatureParams()
    assert (p.min_radius_m, p.min_speed_mps, p.max_speed_mps) == (0.9, 0.25, 2.0)
    assert regulated_speed_mps(0.0, p) == 2.0  # straight: r = inf
    assert regulated_speed_mps(1.0 / 0.9, p) == pytest.approx(2.0)  # r = r_min
    assert regulated_speed_mps(-1.0 / 0.45, p) == pytest.approx(1.0)  # r = r_min / 2
    assert regulated_speed_mps(100.0, p) == 0.25  # floor: minimum regulated speed
    assert regulated_speed_mps(math.nan, p) == 0.25


def test_curvature_of_a_corner_and_of_a_straight():
    corner = ResampledPath.from_waypoints(np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]))
    i_straight = corner.nearest_index(1.0, 0.0)
    i_corner = corner.nearest_index(4.7, 0.0)
    assert curvature_at(corner, i_straight, 0.6) == 0.0
    assert curvature_at(corner, i_corner, 0.6) > 1.0 / 0.9  # tighter than r_min: regulated


def test_curvature_regulated_slows_only_near_the_corner_in_mujoco():
    course = FlatTrial(math.radians(90), mu=1.0, speed_mps=2.0, delta_m=1.0).course()
    result = Simulation(course).run(CurvatureRegulated())
    cmd, s = result.traces["cmd_speed_mps"], result.traces["progress_m"]
    assert result.success
    assert cmd[s < 13.0].min() == 2.0  # far from the corner: v_max
    assert cmd[(s > 14.0) & (s < 15.5)].min() < 2.0  # at the corner: regulated


def test_constant_speed_on_a_named_path():
    course = build_course(
        parse_course(
            {
                "name": "two",
                "friction": 1.0,
                "deviation_m": 1.0,
                "walls": False,
                "paths": [
                    {"name": "short", "waypoints": [[0, 0], [10, 0]]},
                    {"name": "long", "waypoints": [[0, 0], [0, 5], [10, 5], [10, 0]]},
                ],
            }
        )
    )
    r = Simulation(course).run(ConstantSpeed(1.5, path_name="long"))
    assert r.success and r.path_taken == "long"
    with pytest.raises(ValueError, match="no path named"):
        Simulation(course).run(ConstantSpeed(1.0, path_name="nope"))


def test_best_safe_constant_speed_is_the_fastest_success():
    # 90 deg on mu = 0.09 within 1 m: 2.0 m/s overshoots (measured), slower speeds make it.
    course = FlatTrial(math.radians(90), mu=0.09, speed_mps=1.0, delta_m=1.0, leg_m=8.0).course()
    found = best_safe_constant_speed(course)
    assert found.speed_mps is not None and found.result is not None
    assert found.result.success and found.path_name == "trial"
    speeds = [v for _, v, _ in found.tried]
    assert speeds == sorted(speeds, reverse=True) and speeds[0] == 2.0
    assert all(not ok for _, _, ok in found.tried[:-1]) and found.tried[-1][2]
    assert found.speed_mps < 2.0
