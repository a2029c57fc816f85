"""The Gymnasium environment: API, determinism, the observation's contract, controllers as
policies (their episodes are `terrain-speed run`'s) and random courses per episode."""

from __future__ import annotations

import json
import math
import re
import warnings
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env
from typer.testing import CliRunner

import terrain_speed.envs
from terrain_speed.artifacts import ProblemError
from terrain_speed.cli import app
from terrain_speed.control.baselines import ConstantSpeed, CurvatureRegulated
from terrain_speed.envs.course_env import CourseEnv
from terrain_speed.envs.observation import ObservationLayout
from terrain_speed.envs.policies import ControllerPolicy
from terrain_speed.learning.speed_models import LearnedSpeedModels
from terrain_speed.planning import AdaptivePlanner
from terrain_speed.sim.loop import Simulation
from terrain_speed.studies.course_gen import random_course_data
from terrain_speed.world.course import load_course

ENV_ID = terrain_speed.envs.COURSE_ENV_ID
# 10 m with a turn, a climb and a descent, and a low-mu zone at the corner: every planner
# reaches the goal in under 10 s of simulated time.
SHORT_COURSE = {
    "name": "gym_short",
    "friction": 0.6,
    "deviation_m": 0.6,
    "walls": False,
    "paths": [
        {
            "name": "main",
            "waypoints": [[0, 0], [7, 0], [7, 3]],
            "ramps": [
                {"at_m": 2.5, "length_m": 1.0, "angle_rad": 0.15},
                {"at_m": 4.0, "length_m": 1.0, "angle_rad": -0.15},
            ],
        }
    ],
    "zones": [{"friction": 0.1, "polygon": [[5.8, -1], [8, -1], [8, 1], [5.8, 1]]}],
}


@pytest.fixture(scope="module")
def course_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("gym") / "short.yaml"
    path.write_text(yaml.safe_dump(SHORT_COURSE, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def models() -> LearnedSpeedModels:
    return LearnedSpeedModels.load(None)


def _episode(env: gymnasium.Env, policy: Any, seed: int | None = 0) -> tuple[list[tuple], dict]:
    """Runs one episode; returns its (observation, reward, terminated, truncated, info)
    steps and the final info."""
    obs, info = env.reset(seed=seed)
    steps = []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return steps, info


def test_the_id_is_registered_on_import_and_checks_pass(course_file: Path) -> None:
    assert ENV_ID in gymnasium.registry
    env = gymnasium.make(ENV_ID, course=str(course_file))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
        check_env(env)  # the wrapper stack make() gives
    expected = ("symmetric and normalized", "infinity", "different from the unwrapped")
    unexpected = [str(w.message) for w in caught if not any(e in str(w.message) for e in expected)]
    assert unexpected == []


def test_same_seed_same_trajectory(course_file: Path) -> None:
    def rollout() -> list:
        env = CourseEnv(course_file)
        env.action_space.seed(5)
        obs, info = env.reset(seed=11)
        out = [(obs, 0.0, info["time_s"], info["max_deviation_m"])]
        for _ in range(150):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            out.append((obs, reward, info["time_s"], info["max_deviation_m"]))
            if terminated or truncated:
                break
        return out

    a, b = rollout(), rollout()
    assert len(a) == len(b) == 151
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(np.asarray(x[0]), np.asarray(y[0]))
        assert x[1:] == y[1:]
    assert a[-1][0][6] < a[0][0][6]  # it moved: the path left shrank


def test_reward_terms_add_up_and_progress_is_the_path_driven(course_file: Path) -> None:
    env = CourseEnv(course_file, goal_reward=7.0)
    steps, info = _episode(env, lambda obs, info: np.array([1.0]))
    assert info["ending"] == "reached_goal" and info["success"]
    total = sum(step[1] for step in steps)
    assert total == pytest.approx(info["progress_m"] + 7.0)
    terms = [k for k in info if k.startswith("reward_")]
    assert sorted(terms) == sorted(f"reward_{t}" for t in ("progress", "goal", "flip", "wall",
                                                            "deviation", "stall"))  # fmt: skip
    assert steps[-1][1] == pytest.approx(sum(info[k] for k in terms))
    assert info["progress_m"] == pytest.approx(10.0, abs=0.35)  # the goal radius is 0.3 m
    # The default pilot steers as the baselines do: at 1 m/s this is ConstantSpeed(1.0)'s run.
    reference = Simulation(load_course(course_file)).run(ConstantSpeed(1.0))
    for key, column in reference.traces.items():
        np.testing.assert_array_equal(env.result.traces[key], column, err_msg=key)
    assert info["summary"]["planner"] == "agent"


def test_deviation_penalty_once_and_stall_ends_the_episode(course_file: Path) -> None:
    env = CourseEnv(course_file)
    steps, info = _episode(env, lambda obs, info: np.array([0.0]))  # never moves
    assert info["ending"] == "stalled" and steps[-1][2] and not steps[-1][3]
    assert info["reward_stall"] == -20.0 and info["time_s"] == pytest.approx(10.0, abs=0.1)
    policy = ControllerPolicy(CurvatureRegulated())
    with pytest.raises(ValueError, match="must be the env's pilot"):
        _episode(CourseEnv(course_file), policy)
    steps, info = _episode(CourseEnv(course_file, pilot=policy), policy)
    assert info["max_deviation_m"] > 0.6 and not info["success"]  # cuts the corner past delta
    penalties = [step[4]["reward_deviation"] for step in steps]
    assert sorted(penalties)[:2] == [-50.0, 0.0]  # once, on the tick delta is first passed
    assert info["summary"]["deviation_violation"]


def _same(a: Any, b: Any) -> bool:
    """Returns whether two nested values (dicts, lists, arrays) are equal, nan == nan."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray | list | tuple) and not isinstance(a, str):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


@pytest.mark.parametrize(
    ("planner", "flags"),
    [("adaptive", []), ("constant", ["--speed", "1.0"]), ("curvature", [])],
)
def test_controllers_as_policies_drive_as_terrain_speed_run(
    course_file: Path, models: LearnedSpeedModels, planner: str, flags: list[str]
) -> None:
    def controller() -> Any:
        if planner == "adaptive":
            return AdaptivePlanner(models)
        return ConstantSpeed(1.0) if planner == "constant" else CurvatureRegulated()

    policy = ControllerPolicy(controller())
    env = gymnasium.make(ENV_ID, course=str(course_file), pilot=policy)
    steps, info = _episode(env, policy)
    cli = CliRunner().invoke(app, ["run", str(course_file), "--planner", planner, *flags,
                                   "--json"])  # fmt: skip
    assert cli.exit_code == 0, cli.output
    want = json.loads(cli.output)
    got = json.loads(json.dumps(info["summary"], default=lambda o: o.tolist()))
    for summary in (want, got):
        summary.pop("wall_time_s")
    assert got == want
    reference = Simulation(load_course(course_file)).run(controller())
    result = env.unwrapped.result
    assert result.traces.keys() == reference.traces.keys()
    for key, column in reference.traces.items():
        np.testing.assert_array_equal(result.traces[key], column, err_msg=key)
    assert _same(result.info, reference.info)  # the adaptive planner's decision trace
    assert len(steps) == len(reference.traces["time_s"])
    assert info["time_s"] == reference.time_s and info["ending"] == "reached_goal"


def _bound(text: str) -> float:
    """Returns a table cell's bound ('-inf', 'pi', '1.5')."""
    named = {"inf": math.inf, "-inf": -math.inf, "pi": math.pi, "-pi": -math.pi}
    return named[text] if text in named else float(text)


def _indices(text: str) -> list[int]:
    """Returns the indices a table cell names ('8-17', '28, 33' or '4')."""
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.strip().partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def test_the_documented_observation_table_is_the_space(course_file: Path) -> None:
    fields = ObservationLayout().fields()
    space = CourseEnv(course_file).observation_space
    assert space.shape == (len(fields),) == (38,)
    doc = CourseEnv.__doc__ or ""
    assert f"`Box({len(fields)},)`" in doc
    rows = re.findall(r"^ *\| ([\d, -]+) \| [^|]+ \| (\S+) \| (\S+) \| (\S+) \|$", doc, re.M)
    covered: list[int] = []
    for index, lo, hi, unit in rows:
        for i in _indices(index):
            covered.append(i)
            assert (space.low[i], space.high[i]) == (_bound(lo), _bound(hi)), fields[i][0]
            assert unit == fields[i][3], fields[i][0]
    assert sorted(covered) == list(range(len(fields)))


def test_docs_gym_md_has_the_docstrings_table() -> None:
    def table(text: str) -> list[str]:
        """Returns the first table's lines."""
        lines = [line.strip() for line in text.splitlines()]
        first = next(i for i, line in enumerate(lines) if line.startswith("|"))
        end = next(i for i in range(first, len(lines)) if not lines[i].startswith("|"))
        return lines[first:end]

    page = (Path(__file__).resolve().parent.parent / "docs" / "gym.md").read_text()
    assert table(page) == table(CourseEnv.__doc__ or "")
    assert table(page)[0].startswith("| index | observation |")


def test_friction_is_the_maps_not_the_grounds(tmp_path: Path) -> None:
    spec = dict(SHORT_COURSE, name="mapped")
    zone = {"friction": "unknown", "polygon": SHORT_COURSE["zones"][0]["polygon"]}
    spec["map"] = {"friction": 0.6, "zones": [zone]}
    path = tmp_path / "mapped.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    env = CourseEnv(path, preview_points=16)
    obs, _ = env.reset(seed=0)
    names = env.layout.names()
    mus = [obs[names.index(f"preview_mu_{i}")] for i in range(1, 17)]
    assert mus[:10] == [0.6] * 10  # up to 5 m: the floor
    assert mus[12] == -1.0  # 6.5 m, in the zone: the map says unknown (the ground has 0.1)
    assert 0.1 not in mus


def test_random_courses_differ_per_episode_and_are_course_gens() -> None:
    env = gymnasium.make(ENV_ID, profile="default")
    env.reset(seed=3)
    first = env.unwrapped.course
    obs, _ = env.reset()
    second = env.unwrapped.course
    assert (first.name, second.name) == ("random_s3_0000", "random_s3_0001")
    assert first.spec.model_dump() == _drawn(3, 0) and second.spec.model_dump() == _drawn(3, 1)
    obs, reward, *_ = env.step(np.array([1.0]))
    assert env.observation_space.contains(obs)
    env.reset(seed=3)
    assert env.unwrapped.course.spec == first.spec


def _drawn(seed: int, index: int) -> dict:
    from terrain_speed.world.course_schema import parse_course

    data = random_course_data(seed, index)
    return parse_course(data, source=data["name"]).model_dump()


def test_bad_arguments_name_the_field(course_file: Path) -> None:
    with pytest.raises(ProblemError, match="profile: 'bumpy' is not one of"):
        CourseEnv(profile="bumpy")
    env = CourseEnv(course_file)
    with pytest.raises(ProblemError, match="options"):
        env.reset(options={"speed": 1})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: speed nan is not finite"):
        env.step(np.array([math.nan]))
