"""The adaptive planner's settings, one frozen dataclass per concept, validated in full.

Every setting is a field with its allowed range (`setting`), and the reason for its value in
the line below it. `params_with` applies `NAME=VALUE` overrides (the CLI's `--param`): NAME is
a dotted field (`alignment.ticks`, `pursuit.gain`) or one of the flat names of the earlier,
ungrouped settings (`alignment_ticks`), which campaign labels carry.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from terrain_speed.artifacts import setting, validate_settings
from terrain_speed.control.controller import CONTROL_DT_S
from terrain_speed.control.speed_interface import RAMP_RUN_OUT_M
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.vehicle.pursuit import PursuitParams

_VEHICLE = VehicleParams()
# Half the wheelbase plus a wheel radius: how far the tyres reach along the path either side
# of the vehicle's centre.
VEHICLE_HALF_LENGTH_M = 0.5 * _VEHICLE.wheelbase_m + _VEHICLE.wheel_radius_m
# The wheel separation of the (v, omega) -> wheel-speed mapping (section III-A).
VEHICLE_TRACK_M = _VEHICLE.effective_track_m


class _Group:
    """A settings group: validated on construction."""

    def __post_init__(self) -> None:
        validate_settings(self, qualified=not isinstance(self, PlannerParams))


@dataclasses.dataclass(frozen=True)
class ReactionSettings(_Group):
    """How the planner reacts to what lies ahead."""

    rule: str = setting("envelope", choices=("envelope", "table"))
    """"table" is the paper's (Table I look-ahead, the largest turn within it); "envelope"
    brakes to each point's turn speed at the measured deceleration (chosen by measurement)."""


@dataclasses.dataclass(frozen=True)
class SensingSettings(_Group):
    """What the vehicle's terrain sensors see."""

    range_m: float = setting(20.0, lo=0.0)
    """Ramps and refused turns are seen this far ahead (or L, if longer): a terrain camera's
    range, a full Table I look-ahead (<= 15 m) before the reaction distance."""
    wall_clearance_m: float = setting(0.31, lo=0.0)
    """With walls at delta the body must stay inside: the flat model is asked for delta less
    the farthest reach of the body from its centre, a tyre's outer corner."""


@dataclasses.dataclass(frozen=True)
class BrakingSettings(_Group):
    """The braking model every rule that looks ahead shares."""

    safety_factor: float = setting(0.7, lo=0.0, hi=1.0, lo_open=True)
    """Share of the stopping trials' deceleration assumed: they brake from a step to zero,
    the planner along a falling command, with the speed lagging it."""
    margin_m: float = setting(0.5, lo=0.0)
    """Added to the pursuit horizon before every turn and ramp, for the speed's lag behind a
    falling command (without it a 135 deg hairpin on mu 0.009 hit the wall)."""
    halt_share: float = setting(0.5, lo=0.0, hi=1.0, lo_open=True)
    """A halt with room before its blocker lowers the command by this share of mu g per
    second (more if the room asks): a step to 0 locks the wheels, with no side grip left."""


@dataclasses.dataclass(frozen=True)
class TurnSpeedSettings(_Group):
    """The flat network's turn-speed curves."""

    theta_step_rad: float = setting(math.radians(2.5), lo=1e-3, hi=math.pi)
    """Grid of the cached curve: 73 angles from 0 to 180 deg."""
    curve_repeats: int = setting(8, lo=1)
    """Each grid point is the mean of this many K-sample predictions: one query's mean - 2
    sigma scatters by ~0.1 m/s, and the curve is made non-increasing."""
    feasible_probability: float = setting(0.5, lo=0.0, hi=1.0)
    """Below: no tested speed keeps the turn within delta (flat_feasible; the turn is
    unvouched)."""


@dataclasses.dataclass(frozen=True)
class EnvelopeSettings(_Group):
    """The braking envelope's options (reaction rule "envelope")."""

    friction: str = setting("per_point", choices=("lowest", "per_point"))
    """"per_point": each stretch braked on at its own footprint's mu, each turn judged on
    the lowest mu up to it and within its look-ahead; "lowest": one mu for the horizon."""
    turn_reference: str = setting("yaw_and_path", choices=("yaw", "yaw_and_path"))
    """"yaw" is eq. 3; "yaw_and_path" also takes the turn against the path's heading at the
    vehicle: a yaw swinging after a corner can point into the next turn for a moment."""
    stop_at_goal: bool = True
    """Brake so the vehicle could stop by the goal: on ice one that misses the goal radius and
    slides on turns back across its own corridor."""
    goal_room: str = setting("goal", choices=("goal", "corridor"))
    """"goal": stop at the goal itself, as a navigation stack does; "corridor": within the
    corridor past it (an ablation: on wrong maps the goal stop is slack that runs lean on)."""
    arc_speed: bool = True
    """Where the path bends one way no tighter than 0.5 m, take a point's turn at the speed
    the arc trials kept within delta (their table, `arc_speeds.json`), not a sharp corner's."""


@dataclasses.dataclass(frozen=True)
class CornerSettings(_Group):
    """How a corner is judged on a lower mu within delta of it."""

    rule: str = setting("patch_distance", choices=("disc", "patch_distance"))
    """"disc": on that mu over the whole corridor; "patch_distance": at the faster of that and
    the floor's speed in a corridor that stops short of the patch."""


@dataclasses.dataclass(frozen=True)
class AlignmentSettings(_Group):
    """The alignment check of eq. (4)."""

    eps_rad: float = setting(0.1, lo=0.0, hi=math.pi)
    """epsilon of eq. (4), ~6 deg (the paper leaves it unstated)."""
    ticks: int = setting(10, lo=0)
    """n_a of eq. (4): 0.2 s at the 50 Hz control rate."""
    eps_rule: str = setting("friction", choices=("fixed", "friction"))
    """"fixed" is the paper's single epsilon; "friction" also counts as aligned an error pure
    pursuit corrects at the speed asked without slipping and within the corridor."""
    hold_max_s: float = setting(1.0, lo=0.0)
    """Held at (near) rest this long inside a corner no heading fits, the vehicle creeps."""
    creep_mps: float = setting(0.2, lo=0.0)
    """The creep: the flat data's slowest speed."""


@dataclasses.dataclass(frozen=True)
class RampSettings(_Group):
    """Ramp judgement and the ramp speed bounds."""

    traversable_probability: float = setting(0.5, lo=0.0, hi=1.0)
    """Below: not traversable (section V-C-2)."""
    exit_margin_m: float = setting(0.23, lo=0.0)
    """The ramp bound holds until the whole vehicle is off the ramp: half the wheelbase plus
    a wheel radius past its end."""
    descent_runout_m: float = setting(RAMP_RUN_OUT_M, lo=0.0)
    """The ramp trials ran out this far straight on the ramp's own mu: a slide off a descent
    onto no more grip than that, over that distance, is vouched for."""
    climb_energy_factor: float = setting(1.7, lo=0.0)
    """A climb friction cannot hold takes >= sqrt(f 2 g L (sin a - mu cos a)): the labels'
    slowest successful climbs needed up to 1.63 times that energy."""
    entry_window_m: float = setting(2.0, lo=0.0)
    """Within this of a ramp's start the vehicle must be lined up with it: the ramp trials
    approach straight on."""
    entry_eps_rad: float = setting(0.1, lo=0.0, hi=math.pi)
    """A heading further than this off the ramp's direction crawls onto and over it."""
    entry_crawl_mps: float = setting(0.3, lo=0.0)
    """The crawl (or the ramp's lower bound, if higher)."""
    climb_short_ticks: int = setting(5, lo=1)
    """Unable to reach a climb's lower bound by its start this many ticks in a row, the
    vehicle is not let onto it (replan, else halt)."""
    descent_fast_band: bool = setting(True)
    """A descent the network refuses is crossed at or above the speed from which the ramp
    trials around it crossed at every faster speed (`descent_bands.json`), where they do."""


@dataclasses.dataclass(frozen=True)
class TractionSettings(_Group):
    """The traction limit on speeding up (as traction control does)."""

    accel_share: float = setting(1.0, lo=0.0, lo_open=True)
    """The command rises by at most this share of mu g per second: spinning tyres have no
    side grip left (inf: no limit)."""
    misaligned_share: float = setting(0.5, lo=0.0, hi=1.0)
    """While eq. 4 withholds a speed-up the limit rises at this share of its rate (0 holds
    the command, which stalled every case-study cell under odometry noise)."""


@dataclasses.dataclass(frozen=True)
class StalePoseSettings(_Group):
    """Slowing on an old pose (odometry dropout)."""

    after_s: float = setting(0.03, lo=0.0)
    """One 50 Hz tick of age plus slack: still fresh."""
    stop_age_s: float = setting(0.5, lo=0.0, lo_open=True)
    """The cap top * (1 - age / this) stops the vehicle at this age: the distance driven
    blind stays under top * age / 2 = 0.5 m, the braking margin."""


@dataclasses.dataclass(frozen=True)
class UnpinSettings(_Group):
    """Freeing a vehicle pinned on split mu (one side braking on grip, the other spinning)."""

    after_s: float = setting(1.0, lo=0.0)
    """Standing still under a command >= the creep speed this long is pinned."""
    for_s: float = setting(1.0, lo=0.0)
    """For this long the yaw rate is capped ..."""
    inner_share: float = setting(0.5, lo=0.0, hi=1.0)
    """... so that the inner wheels turn at this share of the commanded speed."""
    speed_share: float = setting(0.5, lo=0.0, hi=1.0)
    """Grinding on split mu (under this share of the command, turning at under half the
    commanded yaw rate) counts as standing still."""


@dataclasses.dataclass(frozen=True)
class RunawaySettings(_Group):
    """Stopping a vehicle pushed faster than commanded on split mu."""

    excess_mps: float = setting(0.3, lo=0.0, lo_open=True)
    """Faster than the last command by this and still speeding up (or backing this fast)."""
    stop_s: float = setting(1.0, lo=0.0)
    """Then stop (speed and yaw rate 0) this long, and go on."""


@dataclasses.dataclass(frozen=True)
class FallbackSettings(_Group):
    """A non-finite observation or model output."""

    halt_s: float = setting(1.0, lo=0.0)
    """Stop for the tick; a fault lasting this long halts the vehicle for good."""


@dataclasses.dataclass(frozen=True)
class RoutingSettings(_Group):
    """Which path to start on and to switch to (the paper's modified A*)."""

    cost: str = setting("time", choices=("distance", "time"))
    """"time" ranks by the time the planner's own bounds predict; "distance" is the paper's
    cost (the shortest first), which takes slow ramps a detour on grip would avoid."""
    step_m: float = setting(0.5, lo=0.0, lo_open=True)
    """The predicted time's spacing along the path."""
    replan_radius_fraction: float = setting(0.5, lo=0.0)
    """Switch only to a path within this share of delta of the vehicle."""


@dataclasses.dataclass(frozen=True)
class EstimatorSettings(_Group):
    """Feeling the ground: the traction estimator and how its belief is planned on."""

    enabled: bool = setting(True)
    """Plan on the fused belief (false: the map as told, unknown surfaces at `unknown_mu`)."""
    unknown_mu: float = setting(0.009, lo=0.001, hi=1.5)
    """Where the map says unknown and nothing is felt yet: the most slippery ground the
    trials ran on (the case study's lowest mu)."""
    filter_s: float = setting(0.3, lo=0.02)
    """Time constant of the low-pass on the specific force (a third of it for the slip):
    under 0.2 s MuJoCo's contact chatter lifts the used friction above mu on grip."""
    slip_mps: float = setting(0.1, lo=0.0, lo_open=True)
    """Sliding: the wheels' surface speed off the body's by more than this (on grip the
    filtered slip stays under 0.03 m/s for 90 % of ticks; contacts creep under load) ..."""
    slip_ratio: float = setting(0.2, lo=0.0)
    """... plus this share of the wheels' speed: past a tyre's force peak (slip ratio
    0.1-0.2), where its force is the friction limit."""
    grip_margin: float = setting(1.2, lo=1.0)
    """Gripping tyres prove mu >= used friction / this (filtered, it stays under 1.05 mu
    on grip) ..."""
    grip_noise_mps2: float = setting(0.15, lo=0.0)
    """... after this much of the filtered force is taken off as noise (the contact
    chatter left after the filter: the whole force on ice is 0.09 m/s2)."""
    tilt_rate_radps: float = setting(0.1, lo=0.0, lo_open=True)
    """While the body pitches or rolls faster than this (filtered), its frame is not the
    contact plane's and the force read includes normal force (a ramp's edge: 0.3-0.8
    rad/s; on level ground 99 % of readings stay under 0.09): no grip is proven on it."""
    sample_std_share: float = setting(0.1, lo=0.0)
    """The estimate's standard error is at least this share of it (the contact model's own
    spread at the limit: filtered, the force reads 0.85-1.0 mu while sliding)."""
    confidence_z: float = setting(1.64, lo=0.0)
    """The planning bound lies this many standard errors below the estimate (5 %)."""
    map_tolerance: float = setting(1.3, lo=1.0)
    """The map is contradicted only when the evidence puts mu below map / this with
    confidence (map errors within it are the measurement's own)."""
    min_samples: float = setting(2.0, lo=0.0)
    """Sliding evidence judges the map from this many filter windows on (0.6 s of sliding):
    a transient slip (a wheel lifting at a ramp's edge) is no measurement."""
    forget_m: float = setting(8.0, lo=0.0, lo_open=True)
    """Evidence fades over this much travel, so that newer slides count more (a few vehicle
    lengths)."""
    yaw_response: float = setting(0.5, lo=0.0)
    """While the body turns at under this share of the commanded yaw rate (filtered), no
    speed-up above the creep (0: off): the grip is spent, a speed-up would take the turn's
    (on grip the response is 0.84-1.24 of the command)."""
    yaw_response_min_radps: float = setting(0.3, lo=0.0)
    """... for commands over this yaw rate (a small one's response is lost in the lag)."""
    resense_ratio: float = setting(1.1, lo=1.0)
    """The terrain is sensed again when a surface's planning mu moves by this factor."""
    probe_share: float = setting(2.0, lo=1.0)
    """On a surface felt below its map speed-ups rise at this multiple of the traction
    limit: a probe that either proves more grip or slides (and so measures mu) ..."""
    unknown_probe_share: float = setting(8.0, lo=1.0)
    """... and at this one where the map gives no mu: planned from the most slippery
    trained mu, the bound must climb some 100x to reach common ground, a filter window per
    step (2x: 1.65x the exact map's time on the seed-5101 unknown set; 8x: 1.18x)."""


@dataclasses.dataclass(frozen=True)
class PlannerParams(_Group):
    """Settings of the adaptive planner, grouped by concept."""

    top_speed_mps: float = setting(_VEHICLE.top_speed_mps, lo=0.0, lo_open=True)
    """The vehicle's maximum speed: never command more."""
    reaction: ReactionSettings = dataclasses.field(default_factory=ReactionSettings)
    sensing: SensingSettings = dataclasses.field(default_factory=SensingSettings)
    braking: BrakingSettings = dataclasses.field(default_factory=BrakingSettings)
    turn_speed: TurnSpeedSettings = dataclasses.field(default_factory=TurnSpeedSettings)
    envelope: EnvelopeSettings = dataclasses.field(default_factory=EnvelopeSettings)
    corners: CornerSettings = dataclasses.field(default_factory=CornerSettings)
    alignment: AlignmentSettings = dataclasses.field(default_factory=AlignmentSettings)
    ramps: RampSettings = dataclasses.field(default_factory=RampSettings)
    traction: TractionSettings = dataclasses.field(default_factory=TractionSettings)
    stale_pose: StalePoseSettings = dataclasses.field(default_factory=StalePoseSettings)
    unpin: UnpinSettings = dataclasses.field(default_factory=UnpinSettings)
    runaway: RunawaySettings = dataclasses.field(default_factory=RunawaySettings)
    fallback: FallbackSettings = dataclasses.field(default_factory=FallbackSettings)
    routing: RoutingSettings = dataclasses.field(default_factory=RoutingSettings)
    estimator: EstimatorSettings = dataclasses.field(default_factory=EstimatorSettings)
    pursuit: PursuitParams = dataclasses.field(default_factory=PursuitParams)

    @property
    def control_dt_s(self) -> float:
        """Returns the loop's tick, for counting time in ticks."""
        return CONTROL_DT_S

    @property
    def envelope_reach_m(self) -> float:
        """Returns how far before a turn or ramp the envelope wants its speed reached."""
        return self.pursuit.horizon_m + self.braking.margin_m

    @property
    def ramp_reach_m(self) -> float:
        """Returns how far before a ramp's start a speed limit on it is to be reached: the
        front tyres meet the ramp half a vehicle length ahead of the centre, and the speed
        lags a falling command (pure pursuit's early turn is no part of a ramp)."""
        return VEHICLE_HALF_LENGTH_M + self.braking.margin_m


# The flat names of the ungrouped settings, for --param and campaign labels.
LEGACY_NAMES: dict[str, str] = {
    "alignment_eps_rad": "alignment.eps_rad",
    "alignment_ticks": "alignment.ticks",
    "alignment_eps_rule": "alignment.eps_rule",
    "alignment_hold_max_s": "alignment.hold_max_s",
    "alignment_creep_mps": "alignment.creep_mps",
    "sensing_range_m": "sensing.range_m",
    "wall_clearance_m": "sensing.wall_clearance_m",
    "traversable_probability": "ramps.traversable_probability",
    "feasible_probability": "turn_speed.feasible_probability",
    "ramp_exit_margin_m": "ramps.exit_margin_m",
    "descent_runout_m": "ramps.descent_runout_m",
    "climb_energy_factor": "ramps.climb_energy_factor",
    "ramp_entry_window_m": "ramps.entry_window_m",
    "ramp_entry_eps_rad": "ramps.entry_eps_rad",
    "ramp_entry_crawl_mps": "ramps.entry_crawl_mps",
    "climb_short_ticks": "ramps.climb_short_ticks",
    "replan_radius_fraction": "routing.replan_radius_fraction",
    "route_cost": "routing.cost",
    "route_step_m": "routing.step_m",
    "fallback_halt_s": "fallback.halt_s",
    "reaction_rule": "reaction.rule",
    "brake_safety_factor": "braking.safety_factor",
    "envelope_margin_m": "braking.margin_m",
    "envelope_friction": "envelope.friction",
    "turn_reference": "envelope.turn_reference",
    "stop_at_goal": "envelope.stop_at_goal",
    "arc_speed": "envelope.arc_speed",
    "corner_rule": "corners.rule",
    "envelope_theta_step_rad": "turn_speed.theta_step_rad",
    "envelope_curve_repeats": "turn_speed.curve_repeats",
    "pose_stale_after_s": "stale_pose.after_s",
    "pose_stop_age_s": "stale_pose.stop_age_s",
    "unpin_after_s": "unpin.after_s",
    "unpin_for_s": "unpin.for_s",
    "unpin_inner_share": "unpin.inner_share",
    "unpin_speed_share": "unpin.speed_share",
    "traction_accel_share": "traction.accel_share",
    "misaligned_ramp_share": "traction.misaligned_share",
    "runaway_excess_mps": "runaway.excess_mps",
    "runaway_stop_s": "runaway.stop_s",
}
# Flat names that are no longer settings, with the one value each still stands for.
FIXED_NAMES: dict[str, tuple[Any, str]] = {
    "control_dt_s": (CONTROL_DT_S, "the loop's tick, not a planner setting"),
    "alignment_reference": ("pursuit", "eq. 4's reference is the bearing to the pursuit goal"),
}


def _parse_value(text: str, like: Any) -> Any:
    """Returns `text` as the type of `like` (bool: true/false, int, float or str)."""
    if isinstance(like, bool):
        if text.lower() not in ("true", "false"):
            raise ValueError(f"{text!r} is not true or false")
        return text.lower() == "true"
    if isinstance(like, int):
        return int(text)
    if isinstance(like, float):
        value = float(text)
        if math.isnan(value):
            raise ValueError(f"{text!r} is not a number")
        return value
    return text


def _resolve(params: PlannerParams, name: str) -> tuple[tuple[str, ...], Any] | None:
    """Returns (the field path of NAME, its current value), or None if NAME is no setting."""
    path = tuple(LEGACY_NAMES.get(name, name).split("."))
    owner: Any = params
    for part in path:
        if not dataclasses.is_dataclass(owner) or part not in {
            f.name for f in dataclasses.fields(owner)
        }:
            return None
        owner = getattr(owner, part)
    if dataclasses.is_dataclass(owner):
        return None  # a group, not a setting
    return path, owner


def _replaced(obj: Any, path: tuple[str, ...], value: Any) -> Any:
    if len(path) == 1:
        return dataclasses.replace(obj, **{path[0]: value})
    return dataclasses.replace(obj, **{path[0]: _replaced(getattr(obj, path[0]), path[1:], value)})


def params_with(
    overrides: list[str] | tuple[str, ...], base: PlannerParams | None = None
) -> PlannerParams:
    """Returns `base` (default settings) with 'NAME=VALUE' overrides applied, for ablations.

    NAME is a dotted setting (`alignment.ticks`, `pursuit.gain`) or a flat name of
    `LEGACY_NAMES`; VALUE is read as the setting's type. Raises ValueError naming every
    override that cannot be applied.
    """
    params = base if base is not None else PlannerParams()
    problems = []
    for spec in overrides:
        name, sep, text = spec.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not text:
            problems.append(f"{spec!r}: expected NAME=VALUE")
            continue
        if name in FIXED_NAMES:
            value, why = FIXED_NAMES[name]
            try:
                same = _parse_value(text, value) == value
            except ValueError:
                same = False
            if not same:
                problems.append(f"{spec!r}: {name} is {value!r} ({why})")
            continue
        found = _resolve(params, name)
        if found is None:
            problems.append(f"{spec!r}: {name!r} is not a planner setting")
            continue
        path, current = found
        try:
            params = _replaced(params, path, _parse_value(text, current))
        except ValueError as err:
            problems.append(f"{spec!r}: {err}")
    if problems:
        raise ValueError("; ".join(problems))
    return params
