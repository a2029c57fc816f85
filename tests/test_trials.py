"""Trial set-ups: courses as the paper describes them, and reuse of built simulations."""

from __future__ import annotations

import math

import numpy as np

from terrain_speed.control.baselines import ConstantSpeed
from terrain_speed.sim.loop import LoopParams, Simulation
from terrain_speed.trials import ArcTrial, FlatTrial, PatchTrial, RampTrial, run_trial


def test_flat_trial_course_is_leg_turn_leg():
    course = FlatTrial(math.radians(90), 0.5, 1.0).course()
    wp = course.paths[0].waypoints_m
    assert np.allclose(wp, [[0.0, 0.0], [15.0, 0.0], [15.0, 15.0]])
    assert not course.spec.walls and course.deviation_m == 4.0


def test_patch_trial_course_puts_the_corner_on_a_square_patch():
    course = PatchTrial(math.radians(90), 0.02, 0.5, 1.0, 1.0).course()
    assert np.allclose(course.paths[0].waypoints_m, FlatTrial(math.radians(90), 0.5, 1.0).course()
                       .paths[0].waypoints_m)  # fmt: skip
    x = np.array([15.0, 14.1, 15.9, 15.0, 13.9, 16.1, 15.0])
    y = np.array([0.0, -0.9, 0.9, 0.9, 0.0, 0.0, 1.1])
    assert course.friction_at(x, y).tolist() == [0.02] * 4 + [0.5] * 3


def test_a_corner_on_a_small_patch_is_left_within_about_the_patchs_size():
    # On a patch of mu 0.02 the vehicle slides on and regains the floor's grip once off it;
    # on mu 0.02 everywhere, at the same 1.2 m/s, it never gets back to the path (MuJoCo).
    turn = math.radians(90)
    loop = LoopParams(record_traces=False)
    small = run_trial(PatchTrial(turn, 0.02, 0.5, 1.0, 1.2), loop=loop)
    larger = run_trial(PatchTrial(turn, 0.02, 0.5, 3.0, 1.2), loop=loop)
    everywhere = run_trial(FlatTrial(turn, 0.02, 1.2), loop=loop)
    assert small.reached_goal and small.max_deviation_m < 1.5
    assert larger.max_deviation_m > small.max_deviation_m + 1.0
    assert everywhere.max_deviation_m > 4.0


def test_arc_trial_course_is_leg_arc_leg_and_radius_0_is_the_flat_trial():
    turn = math.radians(90)
    wp = ArcTrial(turn, 0.5, 4.0, 1.0).course().paths[0].waypoints_m
    arc = wp[1:-1]
    assert np.allclose(arc[0], [15.0, 0.0]) and np.allclose(arc[-1], [19.0, 4.0])
    assert np.allclose(np.linalg.norm(arc - [15.0, 4.0], axis=1), 4.0)  # on the circle
    assert np.linalg.norm(np.diff(arc, axis=0), axis=1).max() <= 0.2 + 1e-9
    assert np.allclose(wp[-1], [19.0, 19.0])
    sharp = ArcTrial(turn, 0.5, 0.0, 1.0).course().paths[0].waypoints_m
    assert np.allclose(sharp, FlatTrial(turn, 0.5, 1.0).course().paths[0].waypoints_m)


def test_a_turn_taken_as_a_wide_arc_deviates_less_than_the_sharp_corner():
    # 90 degrees on mu 0.2 at 1.6 m/s (MuJoCo): the sharp corner is cut by about 0.57 m,
    # an arc of 4 m radius followed within 0.1 m.
    loop = LoopParams(record_traces=False)
    sharp = run_trial(ArcTrial(math.radians(90), 0.2, 0.0, 1.6), loop=loop)
    wide = run_trial(ArcTrial(math.radians(90), 0.2, 4.0, 1.6), loop=loop)
    assert sharp.reached_goal and wide.reached_goal
    assert wide.max_deviation_m < 0.15 < 0.4 < sharp.max_deviation_m


def test_descending_ramp_trial_starts_raised_and_ends_on_the_ground():
    trial = RampTrial(1.0, -0.6, 0.5, 1.0)
    elev = trial.course().paths[0].elevation
    assert elev.at(0.0) == math.sin(0.6)
    assert abs(float(elev.at(100.0))) < 1e-12


def test_a_reused_simulation_gives_what_a_fresh_one_gives():
    loop = LoopParams(record_traces=False)
    slow, fast = FlatTrial(math.radians(60), 0.09, 0.4), FlatTrial(math.radians(60), 0.09, 1.6)
    # Through the cache: the same built model runs the slow, the fast, then the slow again.
    first = run_trial(slow, loop=loop).metrics()
    run_trial(fast, loop=loop)
    again = run_trial(slow, loop=loop).metrics()
    fresh = Simulation(slow.course(), loop=loop).run(ConstantSpeed(0.4), initial_speed_mps=0.4)
    keys = [k for k in first if k != "wall_time_s"]
    assert [first[k] for k in keys] == [again[k] for k in keys]
    assert [first[k] for k in keys] == [fresh.metrics()[k] for k in keys]
