"""Commands over the simulator: trial, ramp-trial, stop-trial, scene."""

from __future__ import annotations

import math
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from terrain_speed.artifacts import temp_path, write_atomic
from terrain_speed.cli._app import InputError, app, print_json, user_errors
from terrain_speed.sim.loop import RunResult
from terrain_speed.sim.scene import to_mjcf
from terrain_speed.trials import (
    ArcTrial,
    FlatTrial,
    PatchTrial,
    RampTrial,
    StoppingTrial,
    run_stopping_trial,
    run_trial,
)
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.world.course import load_course
from terrain_speed.world.course_schema import MU_MAX, MU_MIN

_VEHICLE = VehicleParams()


def _check_range(problems: list[str], flag: str, value: float, lo: float, hi: float) -> None:
    if not (math.isfinite(value) and lo <= value <= hi):
        problems.append(f"{flag}: {value} is outside [{lo}, {hi}]")


def _print_run(result: RunResult, title: str) -> None:
    table = Table(title=title, show_header=False)
    for key, value in result.metrics().items():
        table.add_row(key, str(value))
    Console().print(table)


def _turn_trial(
    turn_rad: float,
    mu: float,
    speed: float,
    delta: float,
    leg_m: float,
    patch_mu: float | None,
    patch_m: float,
    radius_m: float,
) -> tuple[FlatTrial | PatchTrial | ArcTrial, str, dict[str, float], str]:
    """Returns the `trial` command's trial, its kind, its extra JSON fields and its title."""
    if patch_mu is not None:
        t = PatchTrial(turn_rad, patch_mu, mu, patch_m, speed, delta_m=delta, leg_m=leg_m)
        on = f", corner on a {2 * patch_m:g} m patch of mu={patch_mu:g}"
        return t, "patch", {"patch_mu": patch_mu, "patch_m": patch_m}, on
    if radius_m > 0.0:
        a = ArcTrial(turn_rad, mu, radius_m, speed, delta_m=delta, leg_m=leg_m)
        return a, "arc", {"radius_m": radius_m}, f", an arc of radius {radius_m:g} m"
    return FlatTrial(turn_rad, mu, speed, delta_m=delta, leg_m=leg_m), "flat", {}, ""


@app.command()
def trial(
    mu: float = typer.Option(..., help="Surface friction coefficient."),
    turn_deg: float = typer.Option(..., help="Turn angle psi in degrees (0 = straight)."),
    speed: float = typer.Option(..., help="Constant commanded speed, m/s."),
    delta: float = typer.Option(4.0, help="Allowed deviation from the path, m."),
    leg_m: float = typer.Option(15.0, help="Length of each straight leg, m."),
    patch_mu: float | None = typer.Option(
        None, help="Friction of a square patch centred on the corner (--mu is then the floor's)."
    ),
    patch_m: float = typer.Option(1.0, help="Half-size of that patch, m (with --patch-mu)."),
    radius_m: float = typer.Option(
        0.0, help="Take the turn as an arc of this radius, m (0: a sharp corner)."
    ),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Flat-turn trial (paper V-B-1): a leg, a turn of psi, a leg, at constant speed; with
    --patch-mu, its corner on a square patch of that friction (a patch trial); with
    --radius-m, the turn an arc of that radius (an arc trial)."""
    with user_errors():
        problems: list[str] = []
        _check_range(problems, "--mu", mu, MU_MIN, MU_MAX)
        _check_range(problems, "--turn-deg", turn_deg, 0.0, 179.0)
        _check_range(problems, "--speed", speed, 0.01, _VEHICLE.top_speed_mps)
        _check_range(problems, "--delta", delta, 0.01, 20.0)
        _check_range(problems, "--leg-m", leg_m, 1.0, 200.0)
        if patch_mu is not None:
            _check_range(problems, "--patch-mu", patch_mu, MU_MIN, MU_MAX)
            _check_range(problems, "--patch-m", patch_m, 0.05, 0.5 * leg_m)
        _check_range(problems, "--radius-m", radius_m, 0.0, 50.0)
        if patch_mu is not None and radius_m > 0.0:
            problems.append("--radius-m: a patch trial's corner is sharp (give one of the two)")
        if problems:
            raise InputError(problems)
        t, kind, extra, on = _turn_trial(
            math.radians(turn_deg), mu, speed, delta, leg_m, patch_mu, patch_m, radius_m
        )
        result = run_trial(t)
    if json_out:
        print_json(
            {
                "trial": kind,
                "mu": mu,
                **extra,
                "turn_deg": turn_deg,
                "speed_mps": speed,
                "delta_m": delta,
                **result.metrics(),
            }
        )
    else:
        _print_run(result, f"flat turn {turn_deg:g} deg, mu={mu:g}{on}, {speed:g} m/s")


@app.command("ramp-trial")
def ramp_trial(
    mu: float = typer.Option(..., help="Surface friction coefficient."),
    length_m: float = typer.Option(..., help="Ramp length along the slope, m."),
    angle_rad: float = typer.Option(..., help="Ramp angle, rad: + climbs, - descends."),
    speed: float = typer.Option(..., help="Constant commanded speed, m/s."),
    delta: float = typer.Option(1.0, help="Allowed deviation from the path, m."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Ramp trial (paper V-C-1): run-up, a ramp, run-out, at constant speed."""
    with user_errors():
        problems: list[str] = []
        _check_range(problems, "--mu", mu, MU_MIN, MU_MAX)
        _check_range(problems, "--length-m", length_m, 0.05, 50.0)
        _check_range(problems, "--angle-rad", angle_rad, -1.0, 1.0)
        if angle_rad == 0.0:
            problems.append("--angle-rad: a ramp needs a nonzero angle")
        _check_range(problems, "--speed", speed, 0.01, _VEHICLE.top_speed_mps)
        _check_range(problems, "--delta", delta, 0.01, 20.0)
        if problems:
            raise InputError(problems)
        result = run_trial(RampTrial(length_m, angle_rad, mu, speed, delta_m=delta))
    if json_out:
        print_json(
            {
                "trial": "ramp",
                "mu": mu,
                "length_m": length_m,
                "angle_rad": angle_rad,
                "speed_mps": speed,
                "delta_m": delta,
                **result.metrics(),
            }
        )
    else:
        _print_run(result, f"ramp {length_m:g} m at {angle_rad:+g} rad, mu={mu:g}, {speed:g} m/s")


@app.command("stop-trial")
def stop_trial(
    mu: float = typer.Option(..., help="Surface friction coefficient."),
    speed: float = typer.Option(2.0, help="Speed to brake from, m/s."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Stopping trial: brake from a speed on flat ground and measure the distance."""
    with user_errors():
        problems: list[str] = []
        _check_range(problems, "--mu", mu, MU_MIN, MU_MAX)
        _check_range(problems, "--speed", speed, 0.01, _VEHICLE.top_speed_mps)
        if problems:
            raise InputError(problems)
        r = run_stopping_trial(StoppingTrial(mu, speed))
    out = {
        "trial": "stopping",
        "mu": mu,
        "speed_mps": speed,
        "stopping_distance_m": round(r.stopping_distance_m, 4),
        "stopping_time_s": round(r.stopping_time_s, 3),
        "stopped": r.stopped,
        "sim_steps": r.sim_steps,
    }
    if json_out:
        print_json(out)
    else:
        print(f"stopped in {r.stopping_distance_m:.2f} m and {r.stopping_time_s:.2f} s")


@app.command()
def scene(
    course: Path = typer.Argument(..., help="Course YAML file."),
    mjcf: Path = typer.Option(..., "--mjcf", help="Where to write the standalone MJCF."),
) -> None:
    """Write a course as a standalone MJCF (opens in MuJoCo's own viewer)."""
    with user_errors():
        c = load_course(course)
        xml = to_mjcf(c)
        try:
            write_atomic(mjcf, xml)
        except OSError as err:
            temp_path(mjcf).unlink(missing_ok=True)
            raise InputError(f"--mjcf: cannot write {mjcf} ({err.strerror or err})") from None
    print(f"wrote {mjcf} ({c.name}: {len(c.paths)} path(s))")
