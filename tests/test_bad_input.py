"""Bad input never crashes, never hides: every command, broken input, exit 2, no traceback.

Each case checks the CLI's error contract: one 'error: ...' line per problem on stderr naming
the file (or flag), the field and the reason; exit code 2; no 'Traceback' anywhere.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

import pytest
import typer.main
import yaml
from typer.testing import CliRunner

from terrain_speed.cli import app

BASE = {
    "name": "base",
    "friction": 0.5,
    "deviation_m": 1.0,
    "walls": True,
    "paths": [
        {
            "name": "direct",
            "waypoints": [[0, 0], [20, 0], [20, 15]],
            "ramps": [
                {"at_m": 6.0, "length_m": 3.0, "angle_rad": 0.4},
                {"at_m": 12.0, "length_m": 3.0, "angle_rad": -0.4},
            ],
        },
        {"name": "detour", "waypoints": [[0, 0], [0, 10], [20, 10], [20, 15]]},
    ],
    "zones": [{"friction": 0.05, "polygon": [[2, -3], [10, -3], [10, 3], [2, 3]]}],
}


def _commands() -> dict[str, object]:
    """Returns every registered command by its full name ('courses random', 'scene', ...)."""
    out: dict[str, object] = {}

    def walk(group: object, prefix: str) -> None:
        for name, cmd in group.commands.items():  # type: ignore[attr-defined]
            if hasattr(cmd, "commands"):
                walk(cmd, f"{prefix}{name} ")
            else:
                out[f"{prefix}{name}"] = cmd

    walk(typer.main.get_command(app), "")
    return out


COMMANDS = _commands()


def _invoke(args: list[str]):
    return CliRunner().invoke(app, args)


def _assert_bad_input(result, *expected: str) -> None:
    text = result.output + (result.stderr or "")
    assert result.exit_code == 2, (result.exit_code, text)
    assert "Traceback" not in text, text
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(
        result.exception
    )
    assert result.stderr.strip(), "nothing on stderr"
    for e in expected:
        assert e in result.stderr, (e, result.stderr)


def _mutated(fn: Callable[[dict], None]) -> dict:
    data = copy.deepcopy(BASE)
    fn(data)
    return data


# (case id, course-file text, substrings the error must contain besides the file name)
COURSE_CASES: list[tuple[str, str, tuple[str, ...]]] = [
    ("bad_yaml", "name: [unclosed\nfriction: 0.5\n", ("line", "not valid YAML")),
    ("not_a_mapping", "- 1\n- 2\n", ("expected a mapping",)),
    ("empty_file", "", ("expected a mapping",)),
    (
        "wrong_type_friction",
        yaml.safe_dump(_mutated(lambda d: d.update(friction="slippery"))),
        ("friction", "number"),
    ),
    (
        "wrong_type_waypoints",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0].update(waypoints="north"))),
        ("paths.0.waypoints",),
    ),
    ("mu_too_high", yaml.safe_dump(_mutated(lambda d: d.update(friction=2.0))), ("friction",)),
    ("mu_zero", yaml.safe_dump(_mutated(lambda d: d.update(friction=0.0))), ("friction",)),
    ("mu_nan", yaml.safe_dump(_mutated(lambda d: d.update(friction=float("nan")))), ("friction",)),
    (
        "zone_mu_negative",
        yaml.safe_dump(_mutated(lambda d: d["zones"][0].update(friction=-0.1))),
        ("zones.0.friction",),
    ),
    (
        "delta_zero",
        yaml.safe_dump(_mutated(lambda d: d.update(deviation_m=0))),
        ("deviation_m",),
    ),
    (
        "delta_huge",
        yaml.safe_dump(_mutated(lambda d: d.update(deviation_m=100))),
        ("deviation_m",),
    ),
    (
        "ramp_angle_too_steep",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0]["ramps"][0].update(angle_rad=1.5))),
        ("paths.0.ramps.0.angle_rad",),
    ),
    (
        "ramp_angle_zero",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0]["ramps"][0].update(angle_rad=0.0))),
        ("angle_rad", "nonzero"),
    ),
    (
        "ramp_length_negative",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0]["ramps"][0].update(length_m=-1))),
        ("paths.0.ramps.0.length_m",),
    ),
    (
        "path_of_one_point",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0].update(waypoints=[[0, 0]]))),
        ("paths.0.waypoints",),
    ),
    (
        "repeated_points",
        yaml.safe_dump(
            _mutated(lambda d: d["paths"][0].update(waypoints=[[0, 0], [20, 0], [20, 0], [20, 15]]))
        ),
        ("paths.0.waypoints", "repeat"),
    ),
    (
        "ramp_off_the_end",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0]["ramps"][0].update(at_m=33.0))),
        ("paths.0.ramps.0", "past the end"),
    ),
    (
        "ramp_across_a_turn",
        yaml.safe_dump(_mutated(lambda d: d["paths"][0]["ramps"][0].update(at_m=18.5))),
        ("paths.0.ramps.0", "turn"),
    ),
    (
        "zone_bowtie",
        yaml.safe_dump(
            _mutated(lambda d: d["zones"][0].update(polygon=[[0, 0], [4, 4], [4, 0], [0, 4]]))
        ),
        ("zones.0.polygon", "polygon"),
    ),
    (
        "zone_two_points",
        yaml.safe_dump(_mutated(lambda d: d["zones"][0].update(polygon=[[0, 0], [4, 4]]))),
        ("zones.0.polygon",),
    ),
    (
        "zone_collinear",
        yaml.safe_dump(
            _mutated(lambda d: d["zones"][0].update(polygon=[[0, 0], [1, 1], [2, 2], [3, 3]]))
        ),
        ("zones.0.polygon", "polygon"),
    ),
    (
        "unknown_field",
        yaml.safe_dump(_mutated(lambda d: d.update(colour="red"))),
        ("colour",),
    ),
    (
        "paths_do_not_share_the_goal",
        yaml.safe_dump(
            _mutated(lambda d: d["paths"][1].update(waypoints=[[0, 0], [0, 10], [20, 16]]))
        ),
        ("paths.1.waypoints", "common goal"),
    ),
]


def _course_commands(course: Path, tmp_path: Path) -> list[tuple[str, list[str]]]:
    """Returns (command, argv) for every registered command that reads a course file."""
    out = [("scene", ["scene", str(course), "--mjcf", str(tmp_path / "out.xml")])]
    out.append(
        ("campaign", ["campaign", str(course.parent), "--planner", "constant", "--speed", "1"])
    )
    if "run" in COMMANDS:
        out.append(("run", ["run", str(course), "--planner", "constant", "--speed", "1"]))
    return out


@pytest.mark.parametrize(
    ("case", "text", "expected"), COURSE_CASES, ids=[c[0] for c in COURSE_CASES]
)
def test_broken_course_files(tmp_path, case, text, expected):
    course = tmp_path / "courses" / f"{case}.yaml"
    course.parent.mkdir()
    course.write_text(text)
    for name, argv in _course_commands(course, tmp_path):
        result = _invoke(argv)
        try:
            _assert_bad_input(result, course.name, *expected)
        except AssertionError as err:
            raise AssertionError(f"{name}: {err}") from None
    assert not (tmp_path / "out.xml").exists()


# Values YAML would let a lax parser coerce: each must be reported, not read as a number/flag.
COERCIBLE = [
    pytest.param(
        "friction_true",
        yaml.safe_dump(_mutated(lambda d: d.update(friction=True))),
        ("friction",),
    ),
    pytest.param(
        "walls_yes_string",
        yaml.safe_dump(_mutated(lambda d: d.update(walls="yes"))),
        ("walls",),
    ),
    pytest.param(
        "delta_as_string",
        yaml.safe_dump(_mutated(lambda d: d.update(deviation_m="1.0"))),
        ("deviation_m",),
    ),
]


@pytest.mark.parametrize(("case", "text", "expected"), COERCIBLE)
def test_wrong_types_that_are_coerced(tmp_path, case, text, expected):
    course = tmp_path / f"{case}.yaml"
    course.write_text(text)
    result = _invoke(["scene", str(course), "--mjcf", str(tmp_path / "out.xml")])
    _assert_bad_input(result, course.name, *expected)


def test_scene_into_a_directory_is_refused(tmp_path):
    course = tmp_path / "ok.yaml"
    course.write_text(yaml.safe_dump(BASE))
    (tmp_path / "out").mkdir()
    _assert_bad_input(_invoke(["scene", str(course), "--mjcf", str(tmp_path / "out")]), "--mjcf")


def test_a_missing_course_file(tmp_path):
    missing = tmp_path / "courses" / "nope.yaml"
    for name, argv in _course_commands(missing, tmp_path):
        if name == "campaign":
            continue  # a missing directory: see the campaign cases
        _assert_bad_input(_invoke(argv), "nope.yaml", "no such file")


def test_the_example_course_passes_validation(tmp_path):
    # The base of every broken case above is itself valid: each case breaks one thing.
    course = tmp_path / "ok.yaml"
    course.write_text(yaml.safe_dump(BASE))
    result = _invoke(["scene", str(course), "--mjcf", str(tmp_path / "ok.xml")])
    assert result.exit_code == 0, result.output


_TRIAL = ["trial", "--mu", "0.5", "--turn-deg", "90", "--speed", "1"]
OPTION_CASES: list[tuple[list[str], tuple[str, ...]]] = [
    (["trial", "--mu", "0", "--turn-deg", "90", "--speed", "1"], ("--mu",)),
    (["trial", "--mu", "2", "--turn-deg", "90", "--speed", "1"], ("--mu",)),
    (["trial", "--mu", "nan", "--turn-deg", "90", "--speed", "1"], ("--mu",)),
    (["trial", "--mu", "0.5", "--turn-deg", "200", "--speed", "1"], ("--turn-deg",)),
    (["trial", "--mu", "0.5", "--turn-deg", "-10", "--speed", "1"], ("--turn-deg",)),
    (["trial", "--mu", "0.5", "--turn-deg", "90", "--speed", "3"], ("--speed",)),
    (["trial", "--mu", "0.5", "--turn-deg", "90", "--speed", "0"], ("--speed",)),
    (["trial", "--mu", "0.5", "--turn-deg", "90", "--speed", "fast"], ("--speed",)),
    (["trial", "--mu", "0.5", "--turn-deg", "90", "--speed", "1", "--delta", "-1"], ("--delta",)),
    ([*_TRIAL, "--patch-mu", "0"], ("--patch-mu",)),
    ([*_TRIAL, "--patch-mu", "nan"], ("--patch-mu",)),
    ([*_TRIAL, "--patch-mu", "0.02", "--patch-m", "9"], ("--patch-m",)),
    ([*_TRIAL, "--radius-m", "-1"], ("--radius-m",)),
    ([*_TRIAL, "--radius-m", "2", "--patch-mu", "0.02"], ("--radius-m",)),
    (
        ["ramp-trial", "--mu", "0.5", "--length-m", "1", "--angle-rad", "1.5", "--speed", "1"],
        ("--angle-rad",),
    ),
    (
        ["ramp-trial", "--mu", "0.5", "--length-m", "1", "--angle-rad", "0", "--speed", "1"],
        ("--angle-rad",),
    ),
    (
        ["ramp-trial", "--mu", "0.5", "--length-m", "0", "--angle-rad", "0.4", "--speed", "1"],
        ("--length-m",),
    ),
    (
        ["ramp-trial", "--mu", "inf", "--length-m", "1", "--angle-rad", "0.4", "--speed", "1"],
        ("--mu",),
    ),
    (["stop-trial", "--mu", "5"], ("--mu",)),
    (["stop-trial", "--mu", "0.5", "--speed", "-1"], ("--speed",)),
    (["courses", "random", "--n", "0", "--seed", "1", "--out", "{tmp}/c"], ("--n",)),
    (["courses", "random", "--n", "3", "--seed", "-1", "--out", "{tmp}/c"], ("--seed",)),
    (["courses", "random", "--n", "3", "--seed", "1", "--out", "{file}"], ("--out",)),
    (["courses", "random", "--n", "many", "--seed", "1", "--out", "{tmp}/c"], ("--n",)),
    (["courses", "random", "--n", "2", "--seed", "1", "--out", "{file}/sub"], ("--out",)),
    (
        ["courses", "random", "--n", "2", "--seed", "1", "--out", "{tmp}/c", "--profile", "x"],
        ("--profile",),
    ),
    (["courses", "case-study", "--out", "{file}"], ("--out",)),
    (["courses", "case-study", "--out", "{file}/sub"], ("--out",)),
    (["campaign", "{tmp}/nowhere", "--planner", "constant", "--speed", "1"], ("nowhere",)),
    (["campaign", "{file}", "--planner", "constant", "--speed", "1"], ("not a directory",)),
    (["campaign", "{empty}", "--planner", "constant", "--speed", "1"], ("no course files",)),
    (["campaign", "{good}", "--planner", "fastest"], ("--planner",)),
    (["campaign", "{good}", "--planner", "constant"], ("--speed",)),
    (["campaign", "{good}", "--planner", "constant", "--speed", "9"], ("--speed",)),
    (["campaign", "{good}", "--planner", "constant", "--speed", "nan"], ("--speed",)),
    (
        ["campaign", "{good}", "--planner", "constant", "--speed", "1", "--fault", "gremlins=1"],
        ("--fault", "gremlins"),
    ),
    (
        ["campaign", "{good}", "--planner", "constant", "--speed", "1", "--fault", "mu-bias=x"],
        ("--fault", "not a number"),
    ),
    (
        ["campaign", "{good}", "--planner", "constant", "--speed", "1", "--workers", "0"],
        ("--workers",),
    ),
    (
        ["campaign", "{good}", "--planner", "constant", "--speed", "1", "--executor", "spark"],
        ("--executor",),
    ),
    (
        ["campaign", "{good}", "--planner", "adaptive", "--models", "{tmp}/no_models"],
        ("no_models",),
    ),
    (
        ["campaign", "{good}", "--planner", "adaptive", "--param", "warp_speed=9"],
        ("--param", "warp_speed", "not a planner setting"),
    ),
    (
        ["campaign", "{good}", "--planner", "adaptive", "--param", "alignment_ticks=ten"],
        ("--param", "alignment_ticks"),
    ),
    (
        ["campaign", "{good}", "--planner", "adaptive", "--param", "reaction_rule=guess"],
        ("--param", "reaction_rule"),
    ),
    (
        ["campaign", "{good}", "--planner", "constant", "--speed", "1", "--param", "gain=1"],
        ("--param", "only with --planner adaptive"),
    ),
]


def _fill(argv: list[str], tmp_path: Path) -> list[str]:
    good = tmp_path / "good"
    good.mkdir(exist_ok=True)
    (good / "flat.yaml").write_text(
        yaml.safe_dump({**BASE, "paths": [BASE["paths"][1]], "zones": []})
    )
    empty = tmp_path / "empty"
    empty.mkdir(exist_ok=True)
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("not a directory")
    subs = {"{tmp}": str(tmp_path), "{good}": str(good), "{empty}": str(empty)}
    subs["{file}"] = str(a_file)
    out = []
    for a in argv:
        for k, v in subs.items():
            a = a.replace(k, v)
        out.append(a)
    return out


@pytest.mark.parametrize(
    ("argv", "expected"), OPTION_CASES, ids=[" ".join(c[0][:4]) for c in OPTION_CASES]
)
def test_out_of_range_and_malformed_options(tmp_path, argv, expected):
    result = _invoke(_fill(argv, tmp_path))
    _assert_bad_input(result, *expected)
    assert not (tmp_path / "good" / "campaign").exists()  # refused before running anything


# Commands of other modules: broken input each of them must refuse cleanly, when registered.
OTHER_CASES: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("run", ["run", "{good}/flat.yaml", "--param", "pursuit.gain"], ("--param", "NAME=VALUE")),
    ("run", ["run", "{good}/flat.yaml", "--param", "stop_at_goal=maybe"], ("--param",)),
    ("run", ["run", "{good}/flat.yaml", "--planner", "constant", "--speed", "7"], ("--speed",)),
    ("run", ["run", "{good}/flat.yaml", "--planner", "teleport"], ("--planner",)),
    (
        "run",
        ["run", "{good}/flat.yaml", "--planner", "constant", "--speed", "1", "--mu", "3"],
        ("--mu",),
    ),
    (
        "run",
        ["run", "{good}/flat.yaml", "--planner", "constant", "--speed", "1", "--delta", "0"],
        ("--delta",),
    ),
    (
        "run",
        [
            "run",
            "{good}/flat.yaml",
            "--planner",
            "constant",
            "--speed",
            "1",
            "--fault",
            "odom-noise=-1",
        ],
        ("--fault",),
    ),
    ("sweep", ["sweep", "bogus", "--out", "{tmp}/s", "--preset", "quick"], ("bogus",)),
    (
        "sweep",
        ["sweep", "flat", "--out", "{tmp}/s", "--grid", "{tmp}/nogrid.yaml"],
        ("nogrid.yaml",),
    ),
    ("sweep", ["sweep", "flat", "--out", "{tmp}/s", "--preset", "nope"], ("nope",)),
    ("labels", ["labels", "{tmp}/nodata"], ("nodata",)),
    ("plot-labels", ["plot-labels", "{tmp}/nodata", "--out", "{tmp}/figs"], ("nodata",)),
    ("train", ["train", "{tmp}/nolabels", "--out", "{tmp}/m"], ("nolabels",)),
    ("evaluate", ["evaluate", "{tmp}/nomodels", "{tmp}/nolabels"], ("nomodels",)),
    ("campaign-table", ["campaign-table", "{tmp}/nocampaign"], ("nocampaign",)),
]


@pytest.mark.parametrize(
    ("command", "argv", "expected"), OTHER_CASES, ids=[" ".join(c[1][:4]) for c in OTHER_CASES]
)
def test_other_commands_refuse_broken_input(tmp_path, command, argv, expected):
    if command not in COMMANDS:
        pytest.skip(f"no {command!r} command yet")
    _assert_bad_input(_invoke(_fill(argv, tmp_path)), *expected)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_refuses_an_unknown_flag(command):
    result = _invoke([*command.split(), "--no-such-flag-anywhere"])
    text = result.output + (result.stderr or "")
    assert result.exit_code == 2, text
    assert "Traceback" not in text
    assert "no-such-flag-anywhere" in result.stderr
