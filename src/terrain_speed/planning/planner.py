"""The proactive speed planner of sections V-B-2 and V-C-3: a `Controller` for the closed loop.

Every control tick it reads the terrain ahead the way on-board sensors would (the friction of
the path points ahead, the ramps within a sensing range), asks the speed models for a safe
speed, and steers with the same pure pursuit as every baseline (section V-A):

=====================  ===================================================================
step                   what it does
=====================  ===================================================================
look-ahead             L = models.lookahead_m(mu) for the lowest mu within L (Table I)
turn scan              reaction rule "table" (the paper's): theta = max |path heading -
                       vehicle heading| over the points up to L (eq. 3, Fig. 5), so a sharp
                       near turn is never hidden by a gentle far one; flat speed =
                       models.flat_max_speed(mu, theta, delta), uncertainty-adjusted (V-D).
                       Reaction rule "envelope" (beyond the paper, see `braking_envelope`):
                       every point j ahead within the braking horizon allows
                       sqrt(v_turn(theta_j)^2 + 2 W_j), W_j the braking work (a_brake per
                       stretch, by its mu) up to s_j - margin, v_turn at the lowest mu up
                       to j and within Table I's look-ahead after it; the flat speed is
                       the least of them (the current point included)
alignment check        a higher speed only after |phi_x - psi_tau| < epsilon for n_a ticks
                       (eq. 4; psi_tau: the bearing to the pursuit goal by default); a lower
                       one at once; a vehicle parked lined up at the start passes at once;
                       by default (beyond the paper) epsilon also covers an error pursuit
                       corrects at the speed asked within friction and the corridor
ramps                  within the sensing range: traversability (V-C-2); if traversable the
                       speed decision block bounds a climb by [uphill minimum, uphill
                       maximum] (the maximum goes beyond the paper: steep climbs flip when
                       fast) and a descent by the downhill maximum (V-C-3); an empty band
                       (min > max) is not traversable. "table": from L before the ramp to its
                       end; "envelope": an upper bound braked to by the ramp's start at
                       a_brake, a lower bound from where accelerating at a_brake from rest
                       would just reach it there
replanning             an untraversable ramp ahead: switch to the next path by priority
                       (shortest first) that passes within delta/2 of the vehicle, braking
                       on the old path to the creep speed first if the new one heads more
                       than epsilon off the vehicle's heading; none: stop short of the ramp
                       and set `halted` with the reason
fallback               a non-finite observation or model output: command a stop this tick,
                       record why, and halt for good if it lasts `fallback_halt_s`
beyond the paper       a climb's minimum has an energy floor, must be reachable from the
                       vehicle's speed and must fit the turns around it; a descent friction
                       cannot hold must be left slower than the top speed and than the turns
                       after it allow (else untraversable); a stale pose (`pose_age_s`) caps
                       the speed, down to a stop, except on a ramp; a hold by eq. 4 at rest
                       creeps; standing still under a command caps the yaw rate (unpin);
                       the command rises by at most mu g per second (traction limit);
                       pushed faster than commanded on split mu, it stops (runaway)
=====================  ===================================================================

`decision_trace()` returns, per tick, the inputs, the prediction and its sigma, the active
bound and why it was active. The planner sees the learned models only through `SpeedModels`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import numpy as np
import shapely

from terrain_speed.control.controller import Observation
from terrain_speed.control.speed_interface import SpeedModels, SpeedPrediction, SpeedPredictions
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.vehicle.pursuit import PursuitParams, intermediate_goal_index, yaw_rate_radps
from terrain_speed.world.course import Course
from terrain_speed.world.geometry import ResampledPath, wrap_angle

# Names of the bound that set a tick's commanded speed (the trace's `bound` column).
BOUND_FLAT = "flat"  # the flat network's speed, taken as predicted
BOUND_HOLD = "alignment_hold"  # a faster flat speed withheld by the alignment check (eq. 4)
BOUND_UPHILL = "uphill_min"  # raised to the uphill minimum of a ramp ahead
BOUND_UPHILL_MAX = "uphill_max"  # lowered to the uphill maximum of a climb ahead (beyond paper)
BOUND_DOWNHILL = "downhill_max"  # lowered to the downhill maximum of a ramp ahead
BOUND_HALT = "halt"  # stopping for good (no traversable path, or a lasting fault)
BOUND_FALLBACK = "fallback"  # stopping this tick: an input or a prediction was not finite
BOUND_TRACTION = "traction"  # a faster speed approached at the traction-limited rate
GRAVITY_MPS2 = 9.81
_MU_TOL = 1e-6  # frictions that agree to this share are one surface
BOUND_RAMP_ENTRY = "ramp_entry"  # crawling onto a ramp the vehicle is not lined up with
BOUND_STALE = "stale_pose"  # slowed (or stopped) because the pose is old (odometry dropout)
BOUND_SWITCH = "switch"  # braking to the creep speed before switching paths (beyond paper)
BOUND_RUNAWAY = "runaway"  # stopping: pushed faster than commanded on split mu (beyond paper)
# The vehicle's effective wheel separation (section III-A), for the inner wheels' speed.
VEHICLE_TRACK_M = VehicleParams().effective_track_m
# Half the wheelbase plus a wheel radius (0.131 + 0.098 m): how far the tyres reach along
# the path either side of the vehicle's centre.
VEHICLE_HALF_LENGTH_M = 0.5 * VehicleParams().wheelbase_m + VehicleParams().wheel_radius_m


@dataclasses.dataclass(frozen=True)
class PlannerParams:
    """Settings of the adaptive planner (the paper leaves epsilon and n_a unstated)."""

    top_speed_mps: float = 2.0  # the Jackal's maximum speed; never command more
    alignment_eps_rad: float = 0.1  # epsilon of eq. (4), ~6 degrees
    alignment_ticks: int = 10  # n_a of eq. (4): 0.2 s at the 50 Hz control rate
    # psi_tau of eq. (4): "pursuit" (default, beyond the paper) is the bearing from the vehicle
    # to the pursuit's intermediate goal, so eq. (4) asks whether the vehicle points where
    # pursuit steers it (yaw follows the controller: no slide, no over-correction); "path" is
    # the path's heading at every point up to that goal. With "path" a vehicle that ended a
    # turn 0.3-0.6 m beside the path, heading back onto it, stayed "misaligned" until it had
    # converged and was held at its corner speed for seconds (random courses: up to 69 s);
    # the heading difference to the path is in the turn angle of eq. (3) either way.
    alignment_reference: str = "pursuit"
    # epsilon of eq. (4) (beyond the paper): "fixed" is `alignment_eps_rad` everywhere (the
    # paper's form); "friction" (default) also counts as aligned a heading error e that pure
    # pursuit corrects at the speed v the other rules allow without slipping and within the
    # corridor. Eq. 2 answers e with the yaw rate gain * e, which asks a lateral
    # acceleration gain * v * e: within the friction the traction ramp leaves, sqrt(1 -
    # share^2) mu g (the ramp rises at `misaligned_ramp_share` meanwhile), a vehicle does not
    # slip, and eq. 4 guards against the over-correction of one that does. The error decays
    # at the rate gain, so the vehicle drifts about v * e / gain sideways meanwhile: within
    # the room left in the flat model's corridor. epsilon = max(`alignment_eps_rad`,
    # min(sqrt(1 - share^2) mu g / (gain v), gain room / v)), mu the lowest under the
    # footprint (centre line and tracks) from the vehicle to the pursuit goal. On ice it is
    # `alignment_eps_rad`. Without the drift term a start 98 deg off the path (walls, delta
    # 0.73 m) sped up while it swung and touched the wall (random course seed 1 no. 95).
    alignment_eps_rule: str = "friction"
    # Ramps are seen this far ahead (or L, whichever is larger): a terrain camera's or
    # lidar's range, and long enough that a ramp found untraversable is seen a full Table I
    # look-ahead (<= 15 m) before the reaction distance, leaving room to slow for the turn
    # onto the path switched to.
    sensing_range_m: float = 20.0
    traversable_probability: float = 0.5  # below: not traversable (section V-C-2)
    # Below: no tested speed keeps the turn within delta (flat_feasible; the turn is unvouched).
    feasible_probability: float = 0.5
    # The ramp bound holds until the whole vehicle is off the ramp: half the wheelbase plus a
    # wheel radius (0.131 + 0.098 m) past the ramp's end.
    ramp_exit_margin_m: float = 0.23
    # A descent friction cannot brake on (tan a > mu) is left faster than it was entered. The
    # ramp trials ran out 1.5 m (trials.RampTrial.run_out_m) straight on the ramp's own mu,
    # so their verdicts (traversability, downhill maximum) vouch for a slide off the ramp
    # onto no more grip than that over that distance, at any exit speed.
    descent_runout_m: float = 1.5
    # With walls at delta the body, not its centre, must stay inside: the flat speed is asked
    # for delta minus the farthest reach of the body from its centre in the x-y plane, a
    # tyre's outer corner: hypot(0.131 + 0.098, 0.1878 + 0.02) = 0.31 m.
    wall_clearance_m: float = 0.31
    replan_radius_fraction: float = 0.5  # switch only to a path within this * delta
    fallback_halt_s: float = 1.0  # a fault lasting this long halts the vehicle for good
    # How the planner reacts to what lies ahead: "table" is the paper's (Table I look-ahead,
    # the largest turn within it); "envelope" brakes to each point's turn speed at the
    # measured deceleration (see `braking_envelope`). The default was chosen by measurement
    # on the case study and random courses (docs/planner.md).
    reaction_rule: str = "envelope"
    # The envelope's deceleration is this share of the one measured in the stopping trials
    # (v^2 / 2 d_stop from top speed; lookahead.json): the trials brake from a step to zero,
    # the planner along a falling command with pursuit steering, and the vehicle's speed
    # lags the command, so it is not assumed to do as well.
    brake_safety_factor: float = 0.7
    # Which friction the envelope brakes and turns on. "lowest": the lowest mu within the
    # braking horizon, for every point and the whole way there (the first form). "per_point"
    # (default, beyond it): each stretch is braked on at the deceleration measured for the
    # lowest mu under the vehicle's footprint there (its length, and the centre line and both
    # tracks across it), and the turn at point j is judged on the lowest such mu from the
    # vehicle to j and on any met within its Table I look-ahead past j (`_turn_mus`); at a
    # corner also on the lowest within delta of it (`_corner_mus`: the vehicle may go
    # anywhere within delta taking it). On grip ahead of an ice zone the first form braked at
    # the ice's rate from far off and took turns on grip at the ice's speeds. Read on the
    # centre line alone, a stretch along a zone's edge with one track on mu 0.011 was braked
    # on at mu 0.07's rate: the vehicle met the corner after it at 0.65 m/s where 0.25 was
    # asked, and stalled 1.8 m out (random course seed 7 no. 58). Without the corner rule a
    # 153 deg hairpin on mu 0.31 with mu 0.008 just outside it was taken at 1.7 m/s, and the
    # vehicle slid out across the ice (wide random course seed 107 no. 167).
    envelope_friction: str = "per_point"
    # How a corner is judged on a low mu within delta of it (see `_corner_mus`): "disc" on
    # that mu over the whole corridor; "patch_distance" (default, beyond that) at the faster
    # of that and the floor's speed in a corridor that stops short of the patch.
    corner_rule: str = "patch_distance"
    # Every distance to a turn or ramp is shortened by the pursuit horizon (pure pursuit
    # starts turning that far before a corner, and the flat trials entered their turn at a
    # steady speed) plus this much for the speed's lag behind a falling command. With 0.5 m
    # in all (no pursuit horizon) a random 135-degree hairpin on mu = 0.009 hit the wall.
    envelope_margin_m: float = 0.5
    envelope_theta_step_rad: float = math.radians(2.5)  # grid of the cached turn-speed curve
    # Each grid point of that curve is the mean of this many K-sample adjusted predictions:
    # one K = 10 query's mean - 2 sigma scatters by ~0.1 m/s, and the curve is then made
    # non-increasing, which would carry every low draw to all sharper turns.
    envelope_curve_repeats: int = 8
    control_dt_s: float = 0.02  # the loop's tick (50 Hz), for counting fallback time
    # Stale odometry (an observation's `pose_age_s`, see faults.py): on a pose older than
    # `pose_stale_after_s` the vehicle is up to v * age further along than it believes (and
    # steers on an old heading), so the speed is capped at top * (1 - age / pose_stop_age_s):
    # a 0.25 s old pose halves it, and at 0.5 s old it stops until a fresh pose arrives, so
    # the distance driven blind stays under top * stop_age / 2 = 0.5 m, the envelope margin.
    # Beyond the paper: a climb steeper than friction can hold (tan a > mu) is carried by the
    # speed it enters with: 1/2 v^2 >= g L (sin a - mu cos a) (energy, traction mu N working
    # over the slope). The ramp labels' slowest successful climbs need up to 1.63 times that
    # energy (losses: slip, weight transfer; out/data/seed labels, mu 0.5, 0.5 rad, 2.5 m), so
    # the uphill minimum is never taken below sqrt(factor * 2 g L (sin a - mu cos a)). Between
    # the labels' coarse mu grid (0.09, 0.5, 1) the network's minimum fell under it: a 0.82 m
    # 0.53 rad climb on mu 0.44 rated 1.36 m/s stalled, where the energy asks 1.44 (x1.7: 1.88).
    climb_energy_factor: float = 1.7
    # Eq. (4) holds a faster speed until the heading fits the path up to the pursuit goal;
    # held (near) rest inside a corner that can never happen, so after this long held the
    # vehicle creeps at the flat network's slowest speed (or the flat speed, if lower).
    alignment_hold_max_s: float = 1.0
    alignment_creep_mps: float = 0.2
    pose_stale_after_s: float = 0.03  # one 50 Hz tick of age plus slack: still fresh
    pose_stop_age_s: float = 0.5
    # Beyond the paper: the ramp trials approach straight on, so their speed bands hold only
    # for a vehicle lined up with the ramp (a 1 m climb at +0.6 rad on mu = 1 entered 11 deg
    # off-heading at 1.5 m/s, 3 m after a turn, flipped at the crest: inside its band).
    # Within this distance of a ramp's start, a heading more than `ramp_entry_eps_rad` off
    # the ramp's direction caps the speed at the ramp's lower bound or the crawl speed,
    # whichever is higher, so that pure pursuit lines the vehicle up before it climbs.
    ramp_entry_window_m: float = 2.0
    ramp_entry_eps_rad: float = 0.1
    ramp_entry_crawl_mps: float = 0.3
    # Within that window, a vehicle that cannot reach a climb's lower bound by its start
    # (accelerating at a_brake, or at `traction_accel_share` mu g if less, from its measured
    # speed) for this many ticks in a row is not let onto it: replan, else halt. The check
    # at first sight assumes a turn's speed is kept out of the turn; a 91 degree corner on
    # mu 0.12 1.9 m before a climb that needed 1.41 m/s left the vehicle at 0.67 m/s, and it
    # stalled on the ramp and slid out of its corridor (random course seed 6 no. 82). The
    # check ends `envelope_margin_m` before the ramp, the envelope's allowance for the
    # speed's lag behind the command: run to the ramp's foot, it halted 5 of 1 100 random
    # courses that the vehicle finished entering 64-96 % of the bound.
    climb_short_ticks: int = 5
    # A vehicle standing still under a command >= the creep speed this long is pinned (one
    # side on grip braking a turn, the other spinning on ice): for `unpin_for_s` the yaw rate
    # is capped so that the inner wheels turn at `unpin_inner_share` of the commanded speed.
    unpin_after_s: float = 1.0
    unpin_for_s: float = 1.0
    unpin_inner_share: float = 0.5
    # ... and so is one grinding on split mu: moving at under this share of the command and
    # turning at under half the commanded yaw rate, with 2x the friction under one track
    # as under the other (seed 3 course 91: inner tyres on mu 0.13 held the vehicle while
    # the outer ones spun on 0.026; it ground outward at 0.07 m/s for 20 s and left its
    # corridor). Without the split-mu condition the same test misfired in hairpins on
    # uniform ice, where a creeping vehicle lags its command too (seed 1 course 55 stalled).
    unpin_speed_share: float = 0.5
    # Beyond the paper: brake so that the vehicle could stop at the goal (as a navigation
    # stack does), arriving within the goal radius at sqrt(2 a r) at most. On ice a vehicle
    # that slides past the goal turns back across its own corridor.
    stop_at_goal: bool = True
    # Beyond the paper: the command rises by at most this share of mu g per second (the
    # lowest mu under the tyres), as traction control does. A step from 0.2 to 1.35 m/s on
    # mu 0.03 spun the wheels, and spinning tyres have no side grip left: the vehicle turned
    # against pure pursuit's command and touched a wall (random course seed 1 no. 75). The
    # vehicle speeds up at about mu g anyway, so 1 costs little time; 0.5 (87 % of the
    # friction left for steering) cost 2-6 % of median time on random courses. Braking is
    # not limited (the envelope brakes at the measured rate). inf: no limit.
    traction_accel_share: float = 1.0
    # While eq. 4 withholds a speed-up (the heading is off), the traction ramp rises at this
    # share of its rate. Eq. 4 holds the target (below), and a ramp rising at full rate to it
    # let a vehicle that passed eq. 4 after a corner on mu 0.053-0.064, then swung off again,
    # speed up from 0.7 to 1.46 m/s while swinging; it overshot the straight and touched the
    # wall (wide random courses seed 103 no. 253, seed 105 no. 205; 0.5 fixes both). 0 holds
    # the command: under odometry noise eq. 4 seldom passes, and holding the command (the
    # first form) stalled all 10 case-study cells at odom-noise 0.3; 0.5 keeps them 10/10
    # (docs/reliability.md).
    misaligned_ramp_share: float = 0.5
    # The envelope's turn angles (eq. 3 per point) against the vehicle's yaw ("yaw", as the
    # paper's eq. 3) or, beyond the paper, the larger of that and the turn against the path's
    # own heading at the vehicle ("yaw_and_path", default): a yaw swinging after a corner on
    # ice can point into the next turn for a moment, and eq. 3 then sees a small turn and
    # allows speed. After an 85 deg corner on mu 0.05 a vehicle so sped up to 1.6 m/s, met
    # the next 23 deg corner at 1.14 m/s where it allowed 0.87, and touched the wall (random
    # course seed 1 no. 84). The table rule keeps the paper's eq. 3 (the reproduction).
    turn_reference: str = "yaw_and_path"
    # Beyond the paper: on split mu (one track on `SPLIT_MU_RATIO` times the other's mu) a
    # turn towards the slippery side can only come from the grippy track pushing forward, and
    # it pushes the whole vehicle: the faster pure pursuit asks to turn, the faster it goes,
    # without turning (the grippy tyres' side grip holds the heading); a grippy inner track
    # turning back drives the vehicle backwards. Moving faster than the last command by more
    # than `runaway_excess_mps` and still speeding up, or backwards faster than that and
    # still falling back, on split mu and off any ramp (where gravity may push), the vehicle
    # stops (speed and yaw rate 0) for `runaway_stop_s`, then goes on. Wide random courses
    # seed 105 nos. 48 (0.84 -> 1.70 m/s under 0.83, on mu 0.034 beside 0.59) and 147 (a -4
    # rad/s pivot on mu 0.014 put a spinning tyre onto mu 0.70: 0.2 -> 1.09 m/s; stopped
    # each time, it later backed at 0.44 m/s on mu 0.30 beside 0.014) touched their walls so
    # or came within 0.3 m of them. The command, not a measured speed, is the reference:
    # the servo tracks it within ~0.05 m/s a tick, and a vehicle braking for a turn is above
    # its falling command but slowing (not a runaway).
    runaway_excess_mps: float = 0.3
    runaway_stop_s: float = 1.0
    # Which path to start on, and to switch to first. "distance" (default) is the paper's
    # cost (its modified A*: the shortest path first; the planner issue's contract). "time"
    # (beyond the paper) ranks the paths by the time the planner's own bounds predict for
    # them (`_predicted_time_s`: the braking envelope's turn speeds, the ramps' bands,
    # speeding up at the traction limit, stopping at the goal); a path it would refuse (a
    # ramp judged untraversable from rest at the start, an unvouched turn) ranks after every
    # other, and ties keep the distance order. On seed 6 course 48 the shortest path takes
    # a 133 deg corner on mu 0.011 (50 s); one 4 m longer on mu 0.56 takes 28 s (28.1
    # predicted). On the case study at mu 1 the vehicle so takes the path without ramps
    # (47 s instead of 67) and never replans: the case study keeps the paper's cost.
    route_cost: str = "distance"
    route_step_m: float = 0.5  # the estimate's spacing along the path
    # Beyond the paper, opt-in: on a stretch that bends one way only, with a radius of at
    # least `ARC_RADIUS_MIN_M` everywhere from the vehicle to a point (an arc, not a sharp
    # corner), the point's turn may be taken at the friction limit of a steady turn,
    # sqrt(mu g R) (R capped at the trials' 8 m), if that is faster than the sharp corner's
    # speed. The arc trials (`sweep arc`) kept every arc of 1-8 m at up to that speed within
    # 0.47 m (342 trials, turns up to 135 deg, mu 0.02-1); so delta' must be 0.5 m or more.
    arc_speed: bool = False
    pursuit: PursuitParams = dataclasses.field(default_factory=PursuitParams)

    def __post_init__(self) -> None:
        for name, allowed in (
            ("reaction_rule", ("envelope", "table")),
            ("alignment_reference", ("pursuit", "path")),
            ("alignment_eps_rule", ("fixed", "friction")),
            ("turn_reference", ("yaw", "yaw_and_path")),
            ("envelope_friction", ("lowest", "per_point")),
            ("corner_rule", ("disc", "patch_distance")),
            ("route_cost", ("distance", "time")),
        ):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}: {getattr(self, name)!r} is not one of {allowed}")
        if not self.traction_accel_share > 0.0:
            raise ValueError(f"traction_accel_share: {self.traction_accel_share} must be > 0")
        if not (self.runaway_excess_mps > 0.0 and self.runaway_stop_s >= 0.0):
            raise ValueError(
                f"runaway_excess_mps: {self.runaway_excess_mps} must be > 0 and "
                f"runaway_stop_s: {self.runaway_stop_s} >= 0"
            )
        if not self.route_step_m > 0.0:
            raise ValueError(f"route_step_m: {self.route_step_m} must be > 0")
        if not 0.0 <= self.misaligned_ramp_share <= 1.0:
            raise ValueError(
                f"misaligned_ramp_share: {self.misaligned_ramp_share} is not in [0, 1]"
            )

    @property
    def envelope_reach_m(self) -> float:
        """Returns how far before a turn or ramp the envelope wants its speed reached."""
        return self.pursuit.horizon_m + self.envelope_margin_m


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


def params_with(
    overrides: list[str] | tuple[str, ...], base: PlannerParams | None = None
) -> PlannerParams:
    """Returns `base` (default settings) with 'NAME=VALUE' overrides applied, for ablations.

    NAME is a field of `PlannerParams` or `pursuit.FIELD` of its `PursuitParams`; VALUE is read
    as the field's type. Raises ValueError naming every override that cannot be applied.
    """
    params = base if base is not None else PlannerParams()
    top: dict[str, Any] = {}
    pursuit: dict[str, Any] = {}
    problems = []
    for spec in overrides:
        name, sep, text = spec.partition("=")
        name, text = name.strip(), text.strip()
        owner, field = (
            (params.pursuit, name[len("pursuit.") :])
            if name.startswith("pursuit.")
            else (params, name)
        )
        fields = {f.name for f in dataclasses.fields(owner)} - {"pursuit"}
        if not sep or not text:
            problems.append(f"{spec!r}: expected NAME=VALUE")
            continue
        if field not in fields:
            problems.append(f"{spec!r}: {name!r} is not a planner setting")
            continue
        try:
            value = _parse_value(text, getattr(owner, field))
        except ValueError as err:
            problems.append(f"{spec!r}: {err}")
            continue
        (pursuit if owner is params.pursuit else top)[field] = value
    if problems:
        raise ValueError("; ".join(problems))
    try:
        if pursuit:
            top["pursuit"] = dataclasses.replace(params.pursuit, **pursuit)
        return dataclasses.replace(params, **top)
    except ValueError as err:
        raise ValueError(f"{', '.join(overrides)}: {err}") from None


@dataclasses.dataclass(frozen=True)
class RampAhead:
    """A ramp of one path as the planner sees it: where it lies along the path and its mu."""

    index: int  # position in the path's ramp list
    s_start_m: float  # arc length where the ramp starts
    s_end_m: float  # arc length where it ends (start + run)
    length_m: float  # along the slope
    angle_rad: float  # + climbs, - descends
    mu: float  # lowest friction on the ramp
    heading_rad: float = math.nan  # direction of the path on the ramp (x-y plane)


@dataclasses.dataclass(frozen=True)
class RampJudgement:
    """The models' verdict on one ramp, made once when it first came into sensing range."""

    probability: float  # traversability (section V-C-2)
    traversable: bool
    bound: SpeedPrediction | None  # uphill minimum or downhill maximum; None if untraversable
    upper: SpeedPrediction | None = None  # a climb's uphill maximum (beyond the paper)
    reason: str = ""  # why a ramp the network passes is still not traversable

    def band_mps(self) -> tuple[float, float]:
        """Returns (lowest, highest) safe speed on the ramp (0 and inf where unbounded)."""
        lo, hi = 0.0, math.inf
        if self.bound is not None and self.upper is not None:  # a climb
            lo, hi = self.bound.value_mps, self.upper.value_mps
        elif self.bound is not None:  # a descent
            hi = self.bound.value_mps
        return lo, hi


# --- the math, as pure functions -----------------------------------------------------------
def turn_angle_rad(heading_rad: np.ndarray, yaw_rad: float) -> float:
    """Returns theta of eq. (3): the largest |path heading - vehicle heading| over the points
    given (the path from the vehicle up to the look-ahead, Fig. 5)."""
    if heading_rad.size == 0:
        return 0.0
    diff = np.remainder(heading_rad - yaw_rad + math.pi, 2.0 * math.pi) - math.pi
    return float(np.max(np.abs(diff)))


def alignment_gate(
    flat_mps: float, previous_mps: float, aligned_ticks: int, required_ticks: int
) -> tuple[float, bool]:
    """Returns (speed, held): a speed above the previous command is taken only after
    `required_ticks` aligned ticks (eq. 4); a lower one is always taken at once.

    "The current speed is held" (section V-B-2) is read as the last command, not the
    measured speed: on ice the vehicle slides faster than it is commanded, and holding the
    measured speed raised the command while misaligned (random course seed 2 no. 14, at
    mu 0.012, then stalled; docs/planner.md).
    """
    if flat_mps > previous_mps and aligned_ticks < required_ticks:
        return previous_mps, True
    return flat_mps, False


def speed_decision(
    speed_mps: float, bounds: list[tuple[str, float]]
) -> tuple[float, str | None, float]:
    """Returns (speed, bound kind or None, bound value): the speed decision block (V-C-3).

    `bounds` lists (kind, value) of the ramps whose reaction window holds the vehicle, the
    nearest ramp first. An uphill minimum raises the speed; an uphill or downhill maximum
    lowers it; where two bounds cannot both hold, the nearer one (earlier in the list) wins.
    """
    lo, hi = 0.0, math.inf
    lo_kind, hi_kind = BOUND_UPHILL, BOUND_DOWNHILL
    for kind, value in bounds:
        if kind == BOUND_UPHILL:
            if value > hi:
                continue  # conflicts with a nearer maximum: the nearer one wins
            if value > lo:
                lo, lo_kind = value, kind
        else:
            if value < lo:
                continue
            if value < hi:
                hi, hi_kind = value, kind
    if speed_mps < lo:
        return lo, lo_kind, lo
    if speed_mps > hi:
        return hi, hi_kind, hi
    return speed_mps, None, math.nan


def braking_envelope(
    turn_speed_mps: np.ndarray,
    ahead_m: np.ndarray,
    decel_mps2: float | np.ndarray,
    margin_m: float,
) -> tuple[float, int]:
    """Returns (allowed speed now, index of the binding point): the braking envelope.

    Beyond the paper: point j at distance `ahead_m[j]` (non-decreasing) with turn speed
    `turn_speed_mps[j]` (v_turn of its eq. 3 turn) allows sqrt(v_turn_j^2 + 2 W_j) now, the
    fastest speed from which braking reaches its turn speed by `margin_m` before it, where
    W_j is the braking work per unit mass over the first ahead_j - margin metres: a (ahead_j
    - margin) for one deceleration a, or, for one per point (`decel_mps2[k]` from point k to
    point k + 1), its integral along the points: a backward pass over the points, in closed
    form (v_k^2 = min(v_turn_k^2, v_{k+1}^2 + 2 a_k ds)).
    """
    room = np.maximum(ahead_m - margin_m, 0.0)
    if np.ndim(decel_mps2) == 0:
        work = float(decel_mps2) * room
    else:
        decel = np.asarray(decel_mps2, dtype=float)
        along = np.concatenate(([0.0], np.cumsum(decel[:-1] * np.diff(ahead_m))))
        work = np.interp(room, ahead_m, along)
    allowed_sq = turn_speed_mps * turn_speed_mps + 2.0 * work
    k = int(np.argmin(allowed_sq))
    return math.sqrt(float(allowed_sq[k])), k


def envelope_bound_mps(
    bound_mps: float, ahead_m: float, decel_mps2: float, margin_m: float
) -> float:
    """Returns the speed allowed now by a speed limit `ahead_m` away (braking at decel_mps2)."""
    return math.sqrt(bound_mps * bound_mps + 2.0 * decel_mps2 * max(ahead_m - margin_m, 0.0))


# From the vehicle's centre to its outermost tyre edge: half the effective track out, half
# the wheelbase plus a wheel radius along (how far a yawed vehicle's tyres reach sideways).
VEHICLE_WHEEL_REACH_M = math.hypot(0.5 * VEHICLE_TRACK_M, VEHICLE_HALF_LENGTH_M)
CORNER_RING_M = 0.2  # the corner rule's sampling: rings this far apart
MIN_CORRIDOR_M = 0.05  # the narrowest delta the flat data have
# The arc trials' box (`PlannerParams.arc_speed`): radii, turns, mu and the deviation they kept.
ARC_RADIUS_MIN_M, ARC_RADIUS_MAX_M = 1.0, 8.0
ARC_TURN_MAX_RAD = math.radians(135.0)
ARC_MU_MIN = 0.02
ARC_DELTA_MIN_M = 0.5
SPLIT_MU_RATIO = 2.0  # one track on this many times the other's friction: split mu


def track_friction(
    course: Course, x_m: np.ndarray, y_m: np.ndarray, heading_rad: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Returns the friction under the left and the right track (half the effective track
    either side of the points, across `heading_rad`)."""
    half = 0.5 * VEHICLE_TRACK_M
    nx, ny = -np.sin(heading_rad) * half, np.cos(heading_rad) * half
    return course.friction_at(x_m + nx, y_m + ny), course.friction_at(x_m - nx, y_m - ny)


def climb_energy_speed_mps(angle_rad: float, mu: float, length_m: float, factor: float) -> float:
    """Returns sqrt(factor * 2 g L (sin a - mu cos a)): the entry speed whose kinetic energy
    covers what traction cannot lift up the slope (0 where friction holds the vehicle)."""
    deficit = GRAVITY_MPS2 * (math.sin(angle_rad) - mu * math.cos(angle_rad))
    return math.sqrt(factor * 2.0 * deficit * length_m) if deficit > 0.0 else 0.0


class TurnCurve(NamedTuple):
    """The flat network's turn-speed curve at one (mu, delta), on a grid of turn angles."""

    grid_rad: np.ndarray
    speed_mps: np.ndarray  # adjusted (mean - k sigma), non-increasing in the angle
    mean_mps: np.ndarray
    std_mps: np.ndarray
    vouched: np.ndarray  # bool: some trial vouches for the speed (none sharper once not)
    feasible: np.ndarray  # flat_feasible's probability that some speed is safe (as asked)


@dataclasses.dataclass(frozen=True)
class UnvouchedStretch:
    """Where on a path the flat network's query has no trial behind it (see
    `AdaptivePlanner._sense_unvouched`): from s_start_m to s_end_m the vehicle would ask it."""

    s_start_m: float
    s_end_m: float
    label: str  # "turn at s=12.3 m"
    detail: str  # the turn, the window it was measured over, and mu
    note: str  # the prediction's note: which input lay outside the data, and how


def _window_min(values: np.ndarray, before: int, after: int) -> np.ndarray:
    """Returns, at every index i, the least of values[i - before : i + after + 1] (clipped)."""
    if len(values) == 0:
        return values
    padded = np.concatenate((np.full(before, values[0]), values, np.full(after, values[-1])))
    return np.lib.stride_tricks.sliding_window_view(padded, before + after + 1).min(axis=1)


def _bends(path: ResampledPath, window: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Returns, per point of a path, the radius of its bend over the next `window` points
    (inf where it runs straight) and the bend's side (+1 left, -1 right, 0 straight)."""
    h = np.unwrap(path.heading_rad)
    ahead = np.minimum(np.arange(len(h)) + window, len(h) - 1)
    turn = h[ahead] - h
    run = path.s_m[ahead] - path.s_m
    straight = np.abs(turn) < 1e-3  # under a milliradian per window: straight (rounding)
    radius = np.where(straight, np.inf, run / np.where(straight, 1.0, np.abs(turn)))
    return radius, np.where(straight, 0.0, np.sign(turn))


def _run_ends(values: np.ndarray) -> np.ndarray:
    """Returns, at every index, the last index of the run of equal values holding it."""
    n = len(values)
    change = np.flatnonzero(values[1:] != values[:-1])  # a run ends at each of these
    ends = np.append(change, n - 1)
    return ends[np.searchsorted(ends, np.arange(n))]


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


# --- the planner ---------------------------------------------------------------------------
class AdaptivePlanner:
    """Proactive speed planning with replanning (sections V-B-2, V-C-3) as a `Controller`."""

    def __init__(self, models: SpeedModels, params: PlannerParams | None = None):
        self.models = models
        self.params = params or PlannerParams()
        self.active_path = 0
        self.halted: str | None = None
        self._paths: list[ResampledPath] = []
        self._course: Course | None = None

    # --- Controller protocol ---------------------------------------------------------------
    def reset(self, course: Course, paths: list[ResampledPath]) -> None:
        """Senses every path's friction and ramps, and starts on the shortest path."""
        self._course = course
        self._paths = paths
        # Same run, same answers: restart the networks' noise (an optional SpeedModels method),
        # so a run does not depend on the queries of the runs before it in this process.
        reseed = getattr(self.models, "reseed", None)
        if callable(reseed):
            reseed()
        self._priority = course.by_priority()
        self.active_path = self._priority[0]
        self.halted = None
        self._delta_m = course.deviation_m
        clearance = self.params.wall_clearance_m if course.spec.walls else 0.0
        # The flat model is asked for the room the vehicle's centre has (see PlannerParams).
        self._delta_flat_m = max(0.05, self._delta_m - clearance)
        # mu of the surface at every resampled point: what the on-board sensors report.
        self._mu = [course.friction_at(p.points_m[:, 0], p.points_m[:, 1]) for p in paths]
        self._ramps = [self._sense_ramps(course, k, p) for k, p in enumerate(paths)]
        self._footprint_points = max(1, math.ceil(VEHICLE_HALF_LENGTH_M / paths[0].spacing_m))
        # ... and under either track (the split-mu sensing and the per-point envelope).
        self._tracks = [
            track_friction(course, p.points_m[:, 0], p.points_m[:, 1], p.heading_rad) for p in paths
        ]
        under = [
            np.minimum(mus, np.minimum(left, right))
            for mus, (left, right) in zip(self._mu, self._tracks, strict=True)
        ]
        self._under = under
        self._decel_pts = [self._point_decels(mus) for mus in under]
        self._decel_ok = [bool(np.all(np.isfinite(a) & (a > 0.0))) for a in self._decel_pts]
        self._mu_turn_pts = [
            self._turn_mus(self._corner_mus(course, mus, p), p.s_m)
            for mus, p in zip(under, paths, strict=True)
        ]
        # Where each run of equal values ends: a tick whose window lies in one run takes the
        # scalar form (one turn curve, one deceleration), as on a uniform course.
        self._decel_run_end = [_run_ends(a) for a in self._decel_pts]
        self._mu_turn_run_end = [_run_ends(a) for a in self._mu_turn_pts]
        self._bends = [_bends(path) for path in paths] if self.params.arc_speed else []
        self._judged: dict[tuple[int, int], RampJudgement] = {}
        # The envelope's turn-speed curve per mu (the delta is fixed for the course).
        self._curves: dict[float, TurnCurve] = {}
        self._rejected: set[int] = set()
        self._aligned_ticks = 0
        self._first_tick = True
        self._ranked_at_start = False
        self._held_ticks = 0
        self._runaway_ticks = 0
        self._last_speed_mps = 0.0
        self._still_ticks = 0
        self._unpin_ticks = 0
        self._last_yaw = math.nan
        self._last_w = 0.0
        self._previous_mps = 0.0
        self._target_mps = 0.0  # the speed the rules allow, before the traction limit
        # Per ramp (path, index): the command when the vehicle reached its start (no speed-up
        # on a ramp), and whether it came in off-heading (then it crawls over the whole ramp).
        self._ramp_entry_mps: dict[tuple[int, int], float] = {}
        self._ramp_crawl: set[tuple[int, int]] = set()
        self._climb_short: dict[tuple[int, int], int] = {}  # ticks short of a climb's minimum
        self._fault_ticks = 0
        self._index_shift = -1  # set on a path switch: the loop's index refers to the old path
        self._trace: list[tuple[Any, ...]] = []
        self._events: list[str] = []
        self._unvouched = [
            sorted(
                self._sense_unvouched(k) + self._sense_split_turns(k),
                key=lambda st: st.s_start_m,
            )
            for k in range(len(paths))
        ]
        self._route_time_s = [math.nan] * len(paths)
        if self.params.route_cost == "time" and len(paths) > 1:
            self._route_time_s = [self._predicted_time_s(k) for k in range(len(paths))]
            # Stable: equal times keep the distance order.
            self._priority = sorted(self._priority, key=lambda k: self._route_time_s[k])
            self.active_path = self._priority[0]
            self._events.append(
                "route by predicted time: "
                + ", ".join(
                    f"{self._name(k)} {self._route_time_s[k]:.1f} s" for k in self._priority
                )
            )
        if callable(reseed):
            reseed()  # the sensing's queries do not change the drive's answers either

    def __call__(self, obs: Observation) -> tuple[float, float]:
        """Returns (commanded speed, yaw rate) for this tick and records the decision."""
        p = self.params
        if self.halted is not None:
            return self._halt(obs, self.halted)
        fault = self._check_observation(obs)
        if fault:
            return self._fallback(obs, fault)
        if not self._ranked_at_start:  # once: a replan re-enters this call on its tick
            self._ranked_at_start = True
            if p.route_cost == "time" and len(self._paths) > 1:
                self._rank_at_start(obs)
        path_k = self.active_path
        path = self._paths[path_k]
        i = obs.path_index if self._index_shift < 0 else self._index_shift
        self._index_shift = -1
        s = float(path.s_m[i])
        # Look-ahead by the lowest mu within it (Table I); a lower mu ahead lengthens it.
        mu, lookahead = self._mu_and_lookahead(path_k, i)
        if not _finite(mu, lookahead) or lookahead < 0.0:
            return self._fallback(obs, f"look-ahead not finite (mu={mu}, L={lookahead})")
        envelope = p.reaction_rule == "envelope"
        decel = horizon = math.nan
        if envelope:
            mu, decel, horizon = self._mu_and_horizon(path_k, i, mu)
            if not (_finite(mu, decel, horizon) and decel > 0.0):
                return self._fallback(obs, f"braking deceleration not usable (a={decel})")
        sensing = max(p.sensing_range_m, lookahead)

        # Ramps within sensing range: judge each once; replan around an untraversable one.
        ramp_bounds: list[tuple[str, float]] = []
        why_ramp: dict[str, str] = {}
        for ramp in self._ramps[path_k]:
            if ramp.s_end_m + p.ramp_exit_margin_m < s or ramp.s_start_m - s > sensing:
                continue
            judgement = self._judge(path_k, ramp, s, obs.speed_mps)
            if not judgement.traversable:
                return self._replan_or_halt(
                    obs,
                    f"ramp {ramp.index}",
                    f"({ramp.length_m:g} m at {ramp.angle_rad:+.2f} rad, mu={ramp.mu:g})",
                    f"not traversable ({judgement.reason})",
                )
            lo, hi = judgement.band_mps()
            if not _finite(lo) or math.isnan(hi):
                return self._fallback(obs, f"ramp {ramp.index} bound not finite")
            ahead = max(0.0, ramp.s_start_m - s)
            where = (
                f"ramp {ramp.index} ({ramp.length_m:g} m at {ramp.angle_rad:+.2f} rad) "
                f"{ahead:.1f} m ahead"
            )
            entry_bound = None
            key = (path_k, ramp.index)
            short = self._short_of_climb(path_k, i, ramp, lo, obs.speed_mps)
            if short:
                return self._replan_or_halt(
                    obs,
                    f"ramp {ramp.index}",
                    f"({ramp.length_m:g} m at {ramp.angle_rad:+.2f} rad, mu={ramp.mu:g})",
                    f"not reachable ({short})",
                )
            crawl = max(lo, p.ramp_entry_crawl_mps)
            if 0.0 < ramp.s_start_m - s <= p.ramp_entry_window_m:
                off = abs(wrap_angle(obs.yaw_rad - ramp.heading_rad))
                if off > p.ramp_entry_eps_rad:
                    self._ramp_crawl.add(key)
                    entry_bound = (BOUND_RAMP_ENTRY, crawl)
                    why_ramp.setdefault(
                        BOUND_RAMP_ENTRY,
                        f"{where}: heading {math.degrees(off):.0f} deg off the ramp's: "
                        f"at most {crawl:.2f} m/s onto and over it",
                    )
                else:
                    self._ramp_crawl.discard(key)
            elif ramp.s_start_m <= s:
                # On the ramp: its band was measured at a steady speed, so no speed-up on it
                # (full torque on a steep climb pitches the nose up), and a vehicle that came
                # in off-heading crawls on until it is off.
                entry = self._ramp_entry_mps.setdefault(key, self._previous_mps)
                cap = crawl if key in self._ramp_crawl else max(lo, entry)
                entry_bound = (BOUND_RAMP_ENTRY, cap)
                why_ramp.setdefault(
                    BOUND_RAMP_ENTRY, f"on ramp {ramp.index}: held at {cap:.2f} m/s to its end"
                )
            if envelope:
                # Reach the lower bound by the ramp's start accelerating at a (from rest, so
                # the window does not depend on the measured speed), and brake to the upper.
                if lo > 0.0 and ahead <= lo * lo / (2.0 * decel) + p.envelope_reach_m:
                    ramp_bounds.append((BOUND_UPHILL, lo))
                    why_ramp.setdefault(BOUND_UPHILL, f"{where}: reach {lo:.2f} m/s by its start")
                if hi < p.top_speed_mps:
                    kind = BOUND_UPHILL_MAX if ramp.angle_rad > 0 else BOUND_DOWNHILL
                    allowed = envelope_bound_mps(hi, ahead, decel, p.envelope_reach_m)
                    if allowed < p.top_speed_mps:
                        ramp_bounds.append((kind, allowed))
                        why_ramp.setdefault(kind, f"{where}: brake to {hi:.2f} m/s by its start")
            elif ahead <= lookahead:
                if lo > 0.0:
                    ramp_bounds.append((BOUND_UPHILL, lo))
                if hi < math.inf:
                    ramp_bounds.append(
                        (BOUND_UPHILL_MAX if ramp.angle_rad > 0 else BOUND_DOWNHILL, hi)
                    )
                for kind in (BOUND_UPHILL, BOUND_UPHILL_MAX, BOUND_DOWNHILL):
                    why_ramp.setdefault(kind, f"{where}, within L={lookahead:g} m")
            if entry_bound is not None:
                ramp_bounds.append(entry_bound)

        # Turns on friction below the data's (no trial vouches for any speed): as a ramp.
        for stretch in self._unvouched[path_k]:
            if stretch.s_end_m < s:
                continue
            if stretch.s_start_m - s > sensing:
                break
            return self._replan_or_halt(
                obs, stretch.label, stretch.detail, f"not vouched for ({stretch.note})"
            )

        if envelope:
            envelope_now = self._turn_envelope(path_k, i, obs.yaw_rad, mu, decel, horizon)
            if isinstance(envelope_now, str):
                return self._fallback(obs, envelope_now)
            flat, kb, theta_pts, mu_pts = envelope_now
            theta = float(theta_pts[kb])
            mu_turn = mu_pts if isinstance(mu_pts, float) else float(mu_pts[kb])
            grid, curve, means, stds = self._curves[mu_turn][:4]
            pred = SpeedPrediction(
                float(np.interp(theta, grid, curve)),
                float(np.interp(theta, grid, means)),
                float(np.interp(theta, grid, stds)),
            )
            flat = min(max(flat, 0.0), p.top_speed_mps)
            if p.stop_at_goal:
                # ... but never below the creep speed: the run ends inside the goal radius,
                # and a vehicle that believes itself at the path's end while short of it (a
                # noisy pose) would otherwise stop there for good.
                to_goal = max(
                    envelope_bound_mps(0.0, path.length_m - s, decel, 0.0), p.alignment_creep_mps
                )
                if to_goal < flat:
                    flat = to_goal
            why_flat = (
                f"envelope: turn {math.degrees(theta):.0f} deg {path.s_m[i + kb] - s:.1f} m "
                f"ahead at mu={mu_turn:g} (a={decel:.2f} m/s^2 at mu={mu:g}, "
                f"horizon {horizon:.1f} m)"
            )
            lookahead = horizon
        else:
            # Turn scan (eq. 3) up to the look-ahead, then the flat network (V-B-2).
            j = min(len(path), i + 1 + int(lookahead / path.spacing_m))
            theta = turn_angle_rad(path.heading_rad[i:j], obs.yaw_rad)
            pred = self.models.flat_max_speed(mu, theta, self._delta_flat_m)
            if not _finite(pred.value_mps, pred.std_mps):
                return self._fallback(obs, f"flat prediction not finite ({pred.value_mps})")
            flat = min(max(pred.value_mps, 0.0), p.top_speed_mps)
            why_flat = f"turn {math.degrees(theta):.0f} deg within L={lookahead:g} m at mu={mu:g}"

        # Alignment check (eq. 4; psi_tau by `alignment_reference`). A vehicle parked at the
        # start is not mid-swing: aligned on its first tick, it counts as aligned n_a ticks.
        # Then the speed decision block (V-C-3).
        off = self._misalignment_rad(path, i, obs)
        # loose: aligned by the friction rule's wider epsilon only (the ramp then rises at
        # `misaligned_ramp_share`, the friction rule's premise).
        loose = (
            off >= p.alignment_eps_rad
            and p.alignment_eps_rule == "friction"
            and off < self._friction_eps_rad(path_k, i, flat, obs)
        )
        if off < p.alignment_eps_rad or loose:
            self._aligned_ticks = p.alignment_ticks if self._first_tick else self._aligned_ticks + 1
        else:
            self._aligned_ticks = 0
        self._first_tick = False
        v, held = alignment_gate(flat, self._target_mps, self._aligned_ticks, p.alignment_ticks)
        bound = BOUND_HOLD if held else BOUND_FLAT
        why = (
            f"heading off the path for {p.alignment_ticks - self._aligned_ticks} more tick(s)"
            if held
            else why_flat
        )
        self._held_ticks = self._held_ticks + 1 if held else 0
        creep = min(flat, p.alignment_creep_mps)
        if held and v < creep and self._held_ticks * p.control_dt_s >= p.alignment_hold_max_s:
            # Held at (near) rest inside a corner no heading fits the path up to the pursuit
            # goal, so eq. (4) cannot pass until the vehicle moves: creep so pursuit turns it.
            v = creep
            why += f"; held {self._held_ticks * p.control_dt_s:.1f} s: creeping at {v:.2f} m/s"
        bound_value = v
        v, ramp_kind, ramp_value = speed_decision(v, ramp_bounds)
        if ramp_kind is not None:
            bound, bound_value, why = ramp_kind, ramp_value, why_ramp.get(ramp_kind, "")
        age = float(getattr(obs, "pose_age_s", 0.0))
        if age > p.pose_stale_after_s and self._near_ramp(path_k, s, obs.speed_mps * age):
            why += f"; pose {age:.2f} s old but on a ramp: its band kept (no stop on a slope)"
        elif age > p.pose_stale_after_s:
            cap = p.top_speed_mps * max(0.0, 1.0 - age / p.pose_stop_age_s)
            if v > cap:
                v, bound, bound_value = cap, BOUND_STALE, cap
                why = (
                    f"pose {age:.2f} s old: capped at {cap:.2f} m/s"
                    if cap > 0.0
                    else f"pose {age:.2f} s old (>= {p.pose_stop_age_s:g} s): stop until fresh"
                )
        v = min(max(v, 0.0), p.top_speed_mps)
        # Eq. (4) holds this target, not the command on its way up to it: under odometry
        # noise eq. 4 passes for single ticks, and a hold of the ramping command would let it
        # rise by one tick's worth per pass (0.3 m/s for 300 s on mu 0.009, case study).
        self._target_mps = v
        mu_tyres = self._mu_under(path_k, i)
        limit = self._traction_limit_mps(
            mu_tyres, obs.speed_mps, p.misaligned_ramp_share if held or loose else 1.0
        )
        if v > limit:
            v, bound, bound_value = limit, BOUND_TRACTION, limit
            why += f"; speeding up at {p.traction_accel_share:g} mu g (mu={mu_tyres:g})"
        w, unpin = self._unpin(obs, v, self._steer(path, i, obs))
        runaway = self._runaway(obs, path_k, s)
        if runaway:
            v, w, bound, bound_value, why = 0.0, 0.0, BOUND_RUNAWAY, 0.0, runaway
        self._last_w = w
        if unpin:
            why += f"; {unpin}"
        self._previous_mps = v
        self._last_speed_mps = obs.speed_mps
        self._fault_ticks = 0
        self._record(obs, s, mu, lookahead, theta, pred, bound, bound_value, why, v)
        return v, w

    def _rank_at_start(self, obs: Observation) -> None:
        """Re-ranks the paths by predicted time on the first tick, where the vehicle's
        heading is known: on split mu a path more than eps off it ranks last, since a turn
        on the spot there pushes the vehicle sideways instead (the grippy track drives, the
        other slips): a pivot onto a path 173 deg away with one track on mu 0.024 and the
        other on 0.44 ended at the wall (random course seed 11 no. 34)."""
        if not self._split_mu(obs):
            return
        for k, cand in enumerate(self._paths):
            idx = cand.nearest_index(obs.x_m, obs.y_m, -1)
            if self._misalignment_rad(cand, idx, obs) > self.params.alignment_eps_rad:
                self._route_time_s[k] = math.inf
        ranked = sorted(self._priority, key=lambda k: self._route_time_s[k])
        if ranked != self._priority:
            self._priority = ranked
            self._events.append(
                f"t={obs.time_s:.2f} s: start on split mu: paths off the heading ranked last: "
                + ", ".join(f"{self._name(k)} {self._route_time_s[k]:.1f} s" for k in ranked)
            )
        if ranked[0] != self.active_path:
            self.active_path = ranked[0]
            self._index_shift = self._paths[ranked[0]].nearest_index(obs.x_m, obs.y_m, -1)

    def _predicted_time_s(self, k: int) -> float:
        """Returns the time path k would take under the planner's own bounds (the route
        cost "time"), or inf if the planner would refuse the path (an untraversable ramp or
        an unvouched turn anywhere on it).

        Every `route_step_m` along the path, the braking envelope for a vehicle heading
        along the path there (the tick's, with yaw = the path's heading), capped by the
        band of any ramp from `envelope_reach_m` before it to its end; then from rest,
        speeding up at the traction limit (`traction_accel_share` mu g under the tyres, at
        most the braking deceleration there) and braking at that deceleration to the creep
        speed at the goal; time at no less than the creep speed. An estimate for ranking
        paths: it leaves out eq. 4's holds and the ramp-entry rules."""
        p = self.params
        path = self._paths[k]
        if self._unvouched[k]:
            return math.inf
        n = len(path)
        stride = max(1, round(p.route_step_m / path.spacing_m))
        idx = np.unique(np.append(np.arange(0, n, stride), n - 1))
        v = np.full(len(idx), p.top_speed_mps)
        decel_pts = np.empty(len(idx))
        accel_pts = np.empty(len(idx))
        for q, i in enumerate(idx.tolist()):
            mu, _ = self._mu_and_lookahead(k, i)
            mu, decel, horizon = self._mu_and_horizon(k, i, mu)
            if not (_finite(mu, decel, horizon) and decel > 0.0):
                return math.inf
            envelope = self._turn_envelope(k, i, float(path.heading_rad[i]), mu, decel, horizon)
            if isinstance(envelope, str):
                return math.inf
            v[q] = min(v[q], envelope[0])
            here = float(self._decel_pts[k][i]) if p.envelope_friction == "per_point" else decel
            decel_pts[q] = here
            tyres = p.traction_accel_share * self._mu_under(k, i) * GRAVITY_MPS2
            accel_pts[q] = min(here, tyres)
        s_m = path.s_m[idx]
        for ramp in self._ramps[k]:
            verdict = self._verdict(k, ramp, 0.0, 0.0)  # as if judged from rest at the start
            if not verdict.traversable:
                return math.inf
            hi = verdict.band_mps()[1]
            on = (s_m >= ramp.s_start_m - p.envelope_reach_m) & (s_m <= ramp.s_end_m)
            v[on] = np.minimum(v[on], max(hi, 0.0))
        v = np.maximum(v, 0.0)
        v[0] = 0.0  # from rest
        v[-1] = min(v[-1], p.alignment_creep_mps)  # stopping at the goal
        ds = np.diff(s_m)
        for q in range(len(v) - 1):  # speeding up
            v[q + 1] = min(v[q + 1], math.sqrt(v[q] ** 2 + 2.0 * accel_pts[q] * ds[q]))
        for q in range(len(v) - 2, -1, -1):  # braking
            v[q] = min(v[q], math.sqrt(v[q + 1] ** 2 + 2.0 * decel_pts[q] * ds[q]))
        mean = np.maximum(0.5 * (v[:-1] + v[1:]), p.alignment_creep_mps)
        return float(np.sum(ds / mean))

    def _turn_envelope(
        self, k: int, i: int, yaw_rad: float, mu: float, decel: float, horizon_m: float
    ) -> tuple[float, int, np.ndarray, float | np.ndarray] | str:
        """Returns the braking envelope at point i of path k for a vehicle heading yaw_rad:
        (allowed speed, index of the binding point from i, the points' turn angles, their
        turn mu), or why it cannot be had (the caller falls back). `mu`, `decel` and
        `horizon_m` are `_mu_and_horizon`'s (the "lowest" form brakes at `decel` alone)."""
        p = self.params
        path = self._paths[k]
        # Braking envelope over the path up to the horizon (the current point included).
        j = min(len(path), i + 1 + int(horizon_m / path.spacing_m))
        theta_pts = np.abs(
            np.remainder(path.heading_rad[i:j] - yaw_rad + math.pi, 2.0 * math.pi) - math.pi
        )
        if p.turn_reference == "yaw_and_path":
            theta_pts = np.maximum(
                theta_pts, np.abs(wrap_angle(path.heading_rad[i:j] - path.heading_rad[i]))
            )
        mu_pts: float | np.ndarray = mu
        decel_pts: float | np.ndarray = decel
        if p.envelope_friction == "per_point":
            ahead_decel = self._decel_pts[k][i:j]
            if not (self._decel_ok[k] or np.all(np.isfinite(ahead_decel) & (ahead_decel > 0.0))):
                return "braking deceleration not usable ahead"
            one_decel = self._decel_run_end[k][i] >= j - 1
            decel_pts = float(ahead_decel[0]) if one_decel else ahead_decel
            if self._mu_turn_run_end[k][i] < j - 1:
                mu_pts = np.minimum.accumulate(self._mu_turn_pts[k][i:j])
            else:
                mu_pts = float(self._mu_turn_pts[k][i])
        if isinstance(mu_pts, float):
            cached = self._turn_curve(mu_pts)
            if cached is None:
                return "flat prediction not finite on the turn-speed grid"
            v_turn = np.interp(theta_pts, cached.grid_rad, cached.speed_mps)
        else:
            # A running minimum: each mu holds one contiguous block of points.
            v_turn = np.empty(j - i)
            edges = [0, *(np.flatnonzero(mu_pts[1:] != mu_pts[:-1]) + 1).tolist(), j - i]
            for a, b in zip(edges[:-1], edges[1:], strict=False):
                cached = self._turn_curve(float(mu_pts[a]))
                if cached is None:
                    return "flat prediction not finite on the turn-speed grid"
                v_turn[a:b] = np.interp(theta_pts[a:b], cached.grid_rad, cached.speed_mps)
        # The arc trials entered their arc lined up with the path: a heading off the path
        # is a turn of its own, not the path's bend (a start 28 deg off on mu 0.047 was let
        # up to 1.9 m/s as if on an 8 m arc and slid into the wall: smooth seed 402 no. 78).
        if (
            p.arc_speed
            and self._delta_flat_m >= ARC_DELTA_MIN_M
            and abs(wrap_angle(path.heading_rad[i] - yaw_rad)) <= p.alignment_eps_rad
        ):
            radius, side = self._bends[k]
            r_min = np.minimum.accumulate(radius[i:j])
            left = np.maximum.accumulate(side[i:j] > 0)
            right = np.maximum.accumulate(side[i:j] < 0)
            mu_arc = np.broadcast_to(np.asarray(mu_pts, dtype=float), theta_pts.shape)
            arc = (
                (r_min >= ARC_RADIUS_MIN_M)
                & ~(left & right)
                & (theta_pts <= ARC_TURN_MAX_RAD)
                & (mu_arc >= ARC_MU_MIN)
            )
            if arc.any():
                v_arc = np.sqrt(
                    np.minimum(mu_arc, 1.0) * GRAVITY_MPS2 * np.minimum(r_min, ARC_RADIUS_MAX_M)
                )
                v_turn = np.where(
                    arc, np.maximum(v_turn, np.minimum(v_arc, p.top_speed_mps)), v_turn
                )
        s_m = float(path.s_m[i])
        flat, kb = braking_envelope(v_turn, path.s_m[i:j] - s_m, decel_pts, p.envelope_reach_m)
        return flat, kb, theta_pts, mu_pts

    def _point_decels(self, mus: np.ndarray) -> np.ndarray:
        """Returns the envelope's deceleration at every point of a path: the safety factor
        times the measured one on the lowest mu under the vehicle's footprint there."""
        r = self._footprint_points
        under = _window_min(mus, r, r)
        rate = {
            m: self.params.brake_safety_factor * float(self.models.braking_decel_mps2(m))
            for m in np.unique(under).tolist()
        }
        return np.array([rate[m] for m in under.tolist()])

    def _corner_mus(self, course: Course, mus: np.ndarray, path: ResampledPath) -> np.ndarray:
        """Returns `mus` lowered, at the points of a corner (the path's heading changes by
        more than `alignment_eps_rad` within a pursuit horizon either side), to the lowest mu
        within the centre's allowance (plus half a track) of the point: a flat trial vouches
        for a turn on one mu wherever the vehicle may go while taking it. With `corner_rule`
        "patch_distance" a corner whose lower mu lies clear of a narrower corridor is judged
        on the mu `_patch_relief` gives instead."""
        p = self.params
        w = max(1, round(p.pursuit.horizon_m / path.spacing_m))
        h = np.unwrap(path.heading_rad)
        ahead = h[np.minimum(np.arange(len(h)) + w, len(h) - 1)]
        behind = h[np.maximum(np.arange(len(h)) - w, 0)]
        corner = np.flatnonzero(np.abs(ahead - behind) > p.alignment_eps_rad)
        if corner.size == 0:
            return mus
        reach = self._delta_flat_m + 0.5 * VEHICLE_TRACK_M
        out = mus.copy()
        # A disc of radius `reach` about each corner point, on rings 0.2 m apart.
        ox, oy = [0.0], [0.0]
        for r in np.linspace(0.0, reach, max(1, math.ceil(reach / CORNER_RING_M)) + 1)[1:]:
            a = np.linspace(
                0.0, 2.0 * math.pi, max(8, math.ceil(2.0 * math.pi * r / CORNER_RING_M)), False
            )
            ox.extend(r * np.cos(a))
            oy.extend(r * np.sin(a))
        x = path.points_m[corner, 0][:, None] + np.asarray(ox)[None, :]
        y = path.points_m[corner, 1][:, None] + np.asarray(oy)[None, :]
        disc = course.friction_at(x.ravel(), y.ravel()).reshape(x.shape)
        around = disc.min(axis=1)
        out[corner] = np.minimum(out[corner], around)
        if p.corner_rule == "patch_distance":
            turn = np.abs(ahead - behind)
            exit_pts = math.ceil(reach / path.spacing_m)
            for block in np.split(np.arange(corner.size), np.flatnonzero(np.diff(corner) > 1) + 1):
                pts = corner[block]
                # The path where the vehicle turns and leaves the turn: from the corner's
                # first point to delta past its last (the stretch before it is passed).
                line = shapely.LineString(path.points_m[pts[0] : pts[-1] + exit_pts + 1])
                relief = self._patch_relief(
                    float(mus[pts].min()),
                    disc[block],
                    x[block],
                    y[block],
                    line,
                    float(turn[pts].max()),
                )
                if relief is not None:
                    out[pts] = np.minimum(mus[pts], np.maximum(around[block], relief))
        return out

    def _patch_relief(
        self,
        floor_mu: float,
        disc: np.ndarray,
        x: np.ndarray,
        y: np.ndarray,
        line: shapely.LineString,
        turn_rad: float,
    ) -> float | None:
        """Returns the mu a corner may be judged on instead of the lowest within delta of it,
        or None (the corner rule stands).

        The flat trials vouch that at their speed for (mu, theta, d) the vehicle keeps
        within d of the path. A corner whose lower mu within delta lies at least d from the
        path where the vehicle turns and leaves the turn (its nearest sampled point, less
        the wheels' reach from the centre and the disc's ring spacing) may so be taken at
        the floor's speed for the corridor d: the vehicle never reaches the patch. It takes
        the faster of that and the patch's speed over the whole corridor. The answer is a
        mu between the two, the highest whose turn speed over the whole corridor is no
        faster than the floor's over d at the corner's angle and up to 0.3 rad sharper (a
        vehicle meeting it off-heading), so the envelope keeps one curve per mu."""
        low = disc < floor_mu * (1.0 - _MU_TOL)
        if not low.any():
            return None
        patch_mu = float(disc[low].min())
        gap = float(shapely.distance(shapely.points(x[low], y[low]), line).min())
        room = min(gap - VEHICLE_WHEEL_REACH_M - CORNER_RING_M, self._delta_flat_m)
        if room < MIN_CORRIDOR_M:
            return None
        thetas = [min(math.pi, turn_rad + 0.1 * n) for n in range(4)]
        stays = [self._flat_speed(floor_mu, t, room) for t in thetas]
        if any(v is None for v in stays):
            return None  # no trial vouches for the narrow corridor
        limit = [float(v) for v in stays if v is not None]

        def within(mu: float) -> bool:
            return all(
                (v := self._flat_speed(mu, t, self._delta_flat_m, vouched_only=False)) is not None
                and v <= cap
                for t, cap in zip(thetas, limit, strict=True)
            )

        if not limit[0] > (self._flat_speed(patch_mu, turn_rad, self._delta_flat_m, False) or 0.0):
            return None
        lo, hi = patch_mu, floor_mu
        for _ in range(10):  # bisection in log mu
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if within(mid) else (lo, mid)
        if not lo > patch_mu:
            return None
        scale = 10.0 ** (2 - math.floor(math.log10(lo)))  # three significant digits, down
        return max(patch_mu, math.floor(lo * scale) / scale)

    def _flat_speed(
        self, mu: float, turn_rad: float, delta_m: float, vouched_only: bool = True
    ) -> float | None:
        """Returns the flat network's adjusted speed at (mu, theta, delta), the mean of
        `envelope_curve_repeats` draws clipped to [0, top speed]; None if it is not finite,
        or (`vouched_only`) if no trial vouches for the turn or `flat_feasible` says no
        speed is safe."""
        p = self.params
        preds = self._flat_repeats(mu, np.array([turn_rad]), delta_m)
        value = float(preds.value_mps[0])
        if not math.isfinite(value):
            return None
        if vouched_only and not (
            preds.vouched[0] >= 0.5
            and self.models.flat_feasible(mu, turn_rad, delta_m) >= p.feasible_probability
        ):
            return None
        return min(max(value, 0.0), p.top_speed_mps)

    def _flat_repeats(self, mu: float, turns_rad: np.ndarray, delta_m: float) -> SpeedPredictions:
        """Returns the flat network's predictions at (mu, theta, delta) for every theta,
        each the mean over `envelope_curve_repeats` draws (`vouched`: the share vouched),
        asked in one batch where the models offer `flat_max_speed_many`."""
        reps = max(1, self.params.envelope_curve_repeats)
        turns = np.repeat(np.asarray(turns_rad, dtype=float), reps)
        many = getattr(self.models, "flat_max_speed_many", None)
        if callable(many):
            preds: SpeedPredictions = many(mu, turns, delta_m)
        else:
            preds = SpeedPredictions.stack(
                [self.models.flat_max_speed(mu, float(t), delta_m) for t in turns]
            )
        return SpeedPredictions(
            *(
                np.asarray(a, dtype=float).reshape(-1, reps).mean(axis=1)
                for a in (preds.value_mps, preds.mean_mps, preds.std_mps, preds.vouched)
            )
        )

    def _turn_mus(self, mus: np.ndarray, s_m: np.ndarray) -> np.ndarray:
        """Returns, per point of a path, the friction its turn is judged on: the lowest mu
        met from the point up to that mu's Table I look-ahead past it (a vehicle leaving a
        corner meets the friction ahead before it has settled; the look-ahead is the distance
        the paper gives a vehicle to react to a friction: its stopping distance from top
        speed). The planner then takes the running minimum from the vehicle on (the turn's
        eq. 3 angle is the heading change since the vehicle, made anywhere up to the point)."""
        out = mus.copy()
        for m in np.unique(mus).tolist():
            reach = float(self.models.lookahead_m(m))
            at = np.flatnonzero(mus == m)
            # The next point on this mu at or after each point, and whether it is within reach.
            nxt = np.searchsorted(at, np.arange(len(mus)))
            has = nxt < len(at)
            near = np.zeros(len(mus), dtype=bool)
            near[has] = s_m[at[nxt[has]]] - s_m[has] <= reach
            out[near] = np.minimum(out[near], m)
        return out

    def _mu_under(self, k: int, i: int) -> float:
        """Returns the lowest mu of path k within the vehicle's half length of point i."""
        r = self._footprint_points
        return float(self._mu[k][max(0, i - r) : i + r + 1].min())

    def _short_of_climb(
        self, k: int, i: int, ramp: RampAhead, lo_mps: float, speed_mps: float
    ) -> str:
        """Returns why the vehicle, now `envelope_margin_m` to `ramp_entry_window_m` before a
        climb, has been unable to reach its lower bound by the ramp's start for
        `climb_short_ticks` ticks, or "" (beyond the paper; `PlannerParams.climb_short_ticks`)."""
        p = self.params
        key = (k, ramp.index)
        ahead = ramp.s_start_m - float(self._paths[k].s_m[i])
        if not (
            lo_mps > 0.0
            and p.envelope_margin_m < ahead <= p.ramp_entry_window_m
            and _finite(speed_mps)
        ):
            self._climb_short.pop(key, None)
            return ""
        mu, decel, _ = self._mu_and_horizon(k, i, float(self._mu[k][i]))
        accel = min(decel, p.traction_accel_share * mu * GRAVITY_MPS2)
        reach = math.sqrt(max(speed_mps, 0.0) ** 2 + 2.0 * max(accel, 0.0) * ahead)
        if reach >= lo_mps or not math.isfinite(reach):
            self._climb_short.pop(key, None)
            return ""
        self._climb_short[key] = self._climb_short.get(key, 0) + 1
        if self._climb_short[key] < p.climb_short_ticks:
            return ""
        return (
            f"climb needs {lo_mps:.2f} m/s but at {max(speed_mps, 0.0):.2f} m/s "
            f"{ahead:.1f} m before it the vehicle reaches only {reach:.2f} m/s"
        )

    def _traction_limit_mps(self, mu_tyres: float, speed_mps: float, share: float = 1.0) -> float:
        """Returns the fastest command this tick may give: the current speed (the last
        command or the measured speed, whichever is higher) plus what `traction_accel_share`
        of the friction under the tyres adds in one tick, times `share` (the
        `misaligned_ramp_share` while eq. 4 withholds a speed-up). From the measured speed
        too, so that a command that dipped for a tick while the vehicle kept its speed
        (odometry noise) is not ramped up again from the dip."""
        p = self.params
        accel = 0.0 if share == 0.0 else share * p.traction_accel_share * mu_tyres * GRAVITY_MPS2
        return max(self._previous_mps, speed_mps) + accel * p.control_dt_s

    def _unpin(self, obs: Observation, v: float, w: float) -> tuple[float, str]:
        """Returns the yaw rate to command and why it was capped ("" if it was not).

        Beyond the paper: with one side's wheels on grip and the other on ice, a turn towards
        the grippy side stops its wheels (v - omega W / 2 ~ 0: they brake) while the icy side
        spins, and the vehicle stands still whatever speed is asked (two random courses of
        seed 2 stalled so within 1.1 m of their goal). After `unpin_after_s` standing still
        under a command of at least the creep speed, |omega| is capped for `unpin_for_s` so
        that the inner wheels turn at `unpin_inner_share` of v and push the vehicle on.
        Grinding on split mu (`unpin_speed_share`) counts as standing still.
        """
        p = self.params
        yaw_rate = (
            abs(wrap_angle(obs.yaw_rad - self._last_yaw)) / p.control_dt_s
            if math.isfinite(self._last_yaw)
            else math.inf
        )
        self._last_yaw = obs.yaw_rad
        grinding = (
            abs(obs.speed_mps) < p.unpin_speed_share * self._previous_mps
            and yaw_rate < 0.5 * abs(self._last_w)
            and self._split_mu(obs)
        )
        if self._previous_mps >= p.alignment_creep_mps and (abs(obs.speed_mps) < 0.05 or grinding):
            self._still_ticks += 1
        else:
            self._still_ticks = 0
        if self._still_ticks * p.control_dt_s >= p.unpin_after_s:
            self._still_ticks = 0
            self._unpin_ticks = round(p.unpin_for_s / p.control_dt_s)
            self._events.append(f"t={obs.time_s:.2f} s: standing still under {v:.2f} m/s: unpin")
        if self._unpin_ticks <= 0:
            return w, ""
        self._unpin_ticks -= 1
        cap = 2.0 * (1.0 - p.unpin_inner_share) * v / VEHICLE_TRACK_M
        if abs(w) <= cap:
            return w, ""
        return math.copysign(cap, w), f"standing still: yaw rate capped at {cap:.2f} rad/s"

    def _runaway(self, obs: Observation, k: int, s_m: float) -> str:
        """Returns why the vehicle stops this tick for a split-mu runaway, or ""."""
        p = self.params
        if self._runaway_ticks > 0:
            self._runaway_ticks -= 1
            return f"split-mu runaway: stopped for {p.runaway_stop_s:g} s"
        v, last = obs.speed_mps, self._last_speed_mps
        pushed = v > self._previous_mps + p.runaway_excess_mps and v > last
        reversed_ = v < -p.runaway_excess_mps and v < last  # commands are never negative
        if not ((pushed or reversed_) and self._split_mu(obs) and not self._near_ramp(k, s_m, 0.0)):
            return ""
        self._runaway_ticks = max(0, round(p.runaway_stop_s / p.control_dt_s) - 1)
        why = (
            f"split-mu runaway: {v:.2f} m/s and {'speeding up' if pushed else 'backing faster'}"
            f" under a {self._previous_mps:.2f} m/s command: stopping for {p.runaway_stop_s:g} s"
        )
        self._events.append(f"t={obs.time_s:.2f} s: {why}")
        return why

    def _split_mu(self, obs: Observation) -> bool:
        """Returns whether the friction under the two tracks differs by `SPLIT_MU_RATIO`."""
        if self._course is None:
            return False
        left, right = track_friction(
            self._course, np.array(obs.x_m), np.array(obs.y_m), np.array(obs.yaw_rad)
        )
        return bool(max(left, right) >= SPLIT_MU_RATIO * min(left, right))

    def _near_ramp(self, k: int, s_m: float, drift_m: float) -> bool:
        """Returns whether the vehicle may be on a ramp of path k, or within the reach before
        one, when it may be up to `drift_m` past where it believes it is (a stale pose)."""
        before = self.params.envelope_reach_m + max(drift_m, 0.0)
        return any(
            r.s_start_m - before <= s_m <= r.s_end_m + self.params.ramp_exit_margin_m
            for r in self._ramps[k]
        )

    # --- sensing and judging ---------------------------------------------------------------
    def _sense_ramps(self, course: Course, k: int, path: ResampledPath) -> list[RampAhead]:
        out = []
        mu = self._mu[k]
        for j, r in enumerate(course.paths[k].ramps):
            s0, s1 = r.at_m, r.at_m + r.run_m
            on = (path.s_m >= s0 - 1e-9) & (path.s_m <= s1 + 1e-9)
            mu_r = float(mu[on].min()) if on.any() else float(mu[0])
            heading = float(path.heading_rad[min(len(path) - 1, int(np.argmax(on)))])
            out.append(RampAhead(j, s0, s1, r.length_m, r.angle_rad, mu_r, heading))
        return out

    def _mu_and_lookahead(self, k: int, i: int) -> tuple[float, float]:
        """Returns (lowest mu within the look-ahead, the look-ahead): a fixed point over
        Table I's bins, since a lower mu ahead asks for a longer look-ahead."""
        mus = self._mu[k]
        spacing = self._paths[k].spacing_m
        mu = float(mus[i])
        lookahead = float(self.models.lookahead_m(mu))
        for _ in range(4):  # four bins: the look-ahead can only grow, at most three times
            if not math.isfinite(lookahead):
                break
            j = min(len(mus), i + 1 + int(lookahead / spacing))
            mu_ahead = float(mus[i:j].min())
            if mu_ahead >= mu:
                break
            mu = mu_ahead
            lookahead = float(self.models.lookahead_m(mu))
        return mu, lookahead

    def _mu_and_horizon(self, k: int, i: int, mu: float) -> tuple[float, float, float]:
        """Returns (lowest mu within the braking horizon, a_brake there, the horizon).

        The horizon is the distance to stop from top speed at a_brake plus the margin (or
        the sensing range, if longer); a lower mu within it lengthens it, as in Table I.
        """
        p = self.params
        mus = self._mu[k]
        spacing = self._paths[k].spacing_m
        decel = horizon = math.nan
        for _ in range(4):
            decel = p.brake_safety_factor * float(self.models.braking_decel_mps2(mu))
            if not (math.isfinite(decel) and decel > 0.0):
                break
            horizon = max(
                p.sensing_range_m, p.top_speed_mps**2 / (2.0 * decel) + p.envelope_reach_m
            )
            j = min(len(mus), i + 1 + int(horizon / spacing))
            mu_ahead = float(mus[i:j].min())
            if mu_ahead >= mu:
                break
            mu = mu_ahead
        return mu, decel, horizon

    def _sense_unvouched(self, k: int) -> list[UnvouchedStretch]:
        """Returns the stretches of path k that lead into a turn no trial vouches for at any
        speed (`TurnCurve.vouched`), in order along the path.

        Beyond the paper, two cases. Below the trained mu the flat speed is extrapolated (x
        sqrt(mu / mu_min)) and floored at the slowest trained speed; a turn whose extrapolated
        speed is below that floor is unvouched. And where `flat_feasible` says no tested speed
        kept such a turn within delta (narrow corridors: pure pursuit cuts a 90 degree corner
        by ~0.43 m at 0.2 m/s), the turn is unvouched: creeping through it at the floor left a
        0.38 m corridor by 0.46 m and flipped the vehicle off raised ground (wide random
        course seed 104 no. 197). Either is refused like an untraversable ramp, at sensing
        range. The turn at
        a point is the largest heading change within the distance a vehicle creeping at the
        slowest speed needs to answer for (the envelope's reach plus its braking distance at
        the lowest mu there), not within Table I's look-ahead: below the trained mu that is
        the longest bin's 102 m, and the heading changes over 102 m of a winding path are not
        one turn. Creeping at the floor, a vehicle that started on mu 0.0068 reached a 110
        degree corner whose outer side was on mu 0.66 and hit the wall (random course seed 4
        no. 92); braking to a stop at such turns instead (the envelope) slid into the wall on
        ice (seed 1 no. 84), so the refusal is decided early, with a replan.
        """
        p = self.params
        path = self._paths[k]
        mus = self._mu[k]
        n = len(path)
        stretches: list[UnvouchedStretch] = []
        # Only points a little before a mu where some turn can be unvouched need a look (the
        # cumulative turn curve says whether any can; on most courses none can).
        probe = self._probe_any_turn(mus)
        low = np.flatnonzero(~np.array([probe.get(float(m), True) for m in mus]))
        if low.size == 0:
            return stretches
        decel_low = p.brake_safety_factor * float(self.models.braking_decel_mps2(mus[low].min()))
        reach_max = p.envelope_reach_m + p.alignment_creep_mps**2 / (2.0 * max(decel_low, 1e-9))
        ahead = np.searchsorted(low, np.arange(n))  # the next low point at or after each point
        near = ahead < low.size
        near[near] &= low[ahead[near]] - np.arange(n)[near] <= reach_max / path.spacing_m + 1
        last = -2
        for j in np.flatnonzero(near).tolist():
            mu, window = float(mus[j]), math.nan
            for _ in range(4):  # the window grows as a lower mu within it is found
                decel = p.brake_safety_factor * float(self.models.braking_decel_mps2(mu))
                if not (math.isfinite(decel) and decel > 0.0):
                    break
                window = p.envelope_reach_m + p.alignment_creep_mps**2 / (2.0 * decel)
                e = min(n, j + 1 + int(window / path.spacing_m))
                mu_window = float(mus[j:e].min())
                if mu_window >= mu:
                    break
                mu = mu_window
            if not (_finite(mu, window) and mu > 0.0) or probe.get(mu, True):
                continue  # a point the runtime falls back on, or one no turn is unvouched at
            e = min(n, j + 1 + int(window / path.spacing_m))
            theta = float(np.max(np.abs(wrap_angle(path.heading_rad[j:e] - path.heading_rad[j]))))
            cached = self._turn_curve(mu)
            if cached is None:
                continue
            grid, vouched = cached.grid_rad, cached.vouched
            if vouched[min(len(grid) - 1, int(np.searchsorted(grid, theta)))]:
                continue
            s_j = float(path.s_m[j])
            if j == last + 1 and stretches:
                stretches[-1] = dataclasses.replace(stretches[-1], s_end_m=s_j)
            else:
                first = int(np.argmin(vouched))  # the gentlest unvouched turn on the grid
                if cached.feasible[first] < p.feasible_probability:
                    note = (
                        f"flat_feasible p={cached.feasible[first]:.2f}: no tested speed kept "
                        f"a {math.degrees(grid[first]):.0f} deg turn within "
                        f"{self._delta_flat_m:.2f} m on mu {mu:g}"
                    )
                else:
                    note = self.models.flat_max_speed(mu, theta, self._delta_flat_m).note
                stretches.append(
                    UnvouchedStretch(
                        s_j,
                        s_j,
                        f"turn at s={s_j:.1f} m",
                        f"({math.degrees(theta):.0f} deg within {window:.1f} m, mu={mu:g})",
                        note,
                    )
                )
            last = j
        for st in stretches:
            self._events.append(f"path {self._name(k)} {st.label} {st.detail}: {st.note}")
        return stretches

    def _probe_any_turn(self, mus: np.ndarray) -> dict[float, bool]:
        """Returns, per distinct finite positive mu, whether every turn is vouched for there
        (the last entry of the cumulative `TurnCurve.vouched`; a broken model: True, the
        runtime falls back)."""
        out: dict[float, bool] = {}
        for mu in np.unique(mus):
            if math.isfinite(mu) and mu > 0.0:
                curve = self._turn_curve(float(mu))
                out[float(mu)] = True if curve is None else bool(curve.vouched[-1])
        return out

    def _probe_sharpest_turn(self, mus: np.ndarray) -> dict[float, bool]:
        """Returns, per distinct finite positive mu, whether the flat model vouches for a
        180 degree turn there (False only below the trained mu, where it extrapolates)."""
        return {
            float(mu): self.models.flat_max_speed(float(mu), math.pi, self._delta_flat_m).vouched
            for mu in np.unique(mus)
            if math.isfinite(mu) and mu > 0.0
        }

    def _sense_split_turns(self, k: int) -> list[UnvouchedStretch]:
        """Returns the stretches of path k where the vehicle would turn with one track on
        friction below the trained range and the other on at least twice as much.

        Beyond the paper: every flat trial had one mu under both tracks, and below the
        trained mu the extrapolation (`_sense_unvouched`) assumes uniform ice. With one track
        on grip a skid-steer runs at its grippy side's wheel speed, v + omega W / 2, and hardly
        turns: a 119 degree corner whose centre line was on mu 0.93 but whose inner tyres
        were on a mu 0.0063 zone 0.14 m away threw the vehicle 5.8 m out of its corridor at
        1.1 m/s under a 0.22 m/s command (a wide random course), as a 110 degree corner at a
        mu 0.0068 zone's edge had carried it into a wall (seed 4 no. 92). Such a turn (more
        than `alignment_eps_rad` of heading change within the creep's window either side of
        the point) is refused like an unvouched one.
        """
        if self._course is None:
            return []
        p = self.params
        path = self._paths[k]
        n = len(path)
        h = path.heading_rad
        left, right = self._tracks[k]
        lo, hi = np.minimum(left, right), np.maximum(left, right)
        split = np.flatnonzero(hi >= SPLIT_MU_RATIO * lo)
        if split.size == 0:
            return []
        vouched = self._probe_sharpest_turn(lo[split])
        stretches: list[UnvouchedStretch] = []
        last = -2
        for j in split.tolist():
            mu = float(lo[j])
            if vouched.get(mu, True):
                continue
            decel = p.brake_safety_factor * float(self.models.braking_decel_mps2(mu))
            if not (math.isfinite(decel) and decel > 0.0):
                continue
            w = int(
                (p.envelope_reach_m + p.alignment_creep_mps**2 / (2.0 * decel)) / path.spacing_m
            )
            a, e = max(0, j - w), min(n, j + w + 1)
            theta = float(np.max(np.abs(wrap_angle(h[a:e] - h[a]))))
            if theta < p.alignment_eps_rad:
                continue
            s_j = float(path.s_m[j])
            if j == last + 1 and stretches:
                stretches[-1] = dataclasses.replace(stretches[-1], s_end_m=s_j)
            else:
                stretches.append(
                    UnvouchedStretch(
                        float(path.s_m[a]),
                        s_j,
                        f"split-mu turn at s={s_j:.1f} m",
                        f"({math.degrees(theta):.0f} deg, tracks on mu {mu:g} and "
                        f"{float(hi[j]):g})",
                        "no trial had split mu; below the trained mu on one track",
                    )
                )
            last = j
        for st in stretches:
            self._events.append(f"path {self._name(k)} {st.label} {st.detail}: {st.note}")
        return stretches

    def _turn_curve(self, mu: float) -> TurnCurve | None:
        """Returns the flat network's `TurnCurve` at (mu, delta), evaluated once per mu and
        cached; the speed is made non-increasing in
        theta (a sharper turn never allows more) and is clipped to [0, top speed]; a turn is
        vouched for if most of its repeats were and `flat_feasible` says some speed is safe
        there, and none sharper than an unvouched one is (the trials find 150-165 degree
        turns feasible at delta 0.25 m where 90 degrees is not: cutting a hairpin passes
        near its other leg; a path's heading change over a window is not such a hairpin)."""
        curve = self._curves.get(mu)
        if curve is None:
            step = self.params.envelope_theta_step_rad
            grid = np.linspace(0.0, math.pi, round(math.pi / step) + 1)
            preds = self._flat_repeats(mu, grid, self._delta_flat_m)
            value = preds.value_mps
            if not np.all(np.isfinite(value)):
                return None  # a broken model: the caller falls back (not cached: asked again)
            value = np.minimum.accumulate(np.clip(value, 0.0, self.params.top_speed_mps))
            many = getattr(self.models, "flat_feasible_many", None)
            if callable(many):
                feasible = np.asarray(many(mu, grid, self._delta_flat_m), dtype=float)
            else:
                feasible = np.array(
                    [self.models.flat_feasible(mu, float(t), self._delta_flat_m) for t in grid]
                )
            if not np.all(np.isfinite(feasible)):
                return None
            vouched = (preds.vouched >= 0.5) & (feasible >= self.params.feasible_probability)
            curve = TurnCurve(
                grid,
                value,
                preds.mean_mps,
                preds.std_mps,
                np.logical_and.accumulate(vouched),
                feasible,
            )
            self._curves[mu] = curve
        return curve

    def _judge(
        self, k: int, ramp: RampAhead, s_m: float = math.nan, speed_mps: float = math.nan
    ) -> RampJudgement:
        """Returns the models' verdict on a ramp, asked once per ramp (the terrain is static,
        and a verdict that flickered with the networks' noise would make the plan flicker)."""
        key = (k, ramp.index)
        judged = self._judged.get(key)
        if judged is not None:
            return judged
        judged = self._verdict(k, ramp, s_m, speed_mps)
        self._judged[key] = judged
        band = judged.band_mps()
        self._events.append(
            f"path {self._name(k)} ramp {ramp.index} ({ramp.length_m:g} m at "
            f"{ramp.angle_rad:+.2f} rad, mu={ramp.mu:g}): p={judged.probability:.2f}, "
            + (
                f"band {band[0]:.2f}-{band[1]:.2f} m/s"
                if judged.traversable
                else f"not traversable: {judged.reason}"
            )
        )
        return judged

    def _verdict(
        self, k: int, ramp: RampAhead, s_m: float = math.nan, speed_mps: float = math.nan
    ) -> RampJudgement:
        """Returns the models' verdict on a ramp of path k judged from s_m at speed_mps (the
        reach check needs both), asked afresh (`_judge` asks once and records it)."""
        prob = float(self.models.ramp_traversable(ramp.length_m, ramp.angle_rad, ramp.mu))
        # Not finite: treat as untraversable (never drive onto a ramp on a broken verdict).
        ok = math.isfinite(prob) and prob >= self.params.traversable_probability
        bound = upper = None
        reason = "" if ok else f"traversability p={prob:.2f}"
        if ok:
            if ramp.angle_rad > 0:
                bound = self.models.uphill_min_speed(ramp.mu, ramp.angle_rad, ramp.length_m)
                upper = self.models.uphill_max_speed(ramp.mu, ramp.angle_rad, ramp.length_m)
            else:
                bound = self.models.downhill_max_speed(ramp.mu, ramp.angle_rad, ramp.length_m)
            lo = bound.value_mps if ramp.angle_rad > 0 else 0.0
            hi = upper.value_mps if upper is not None else bound.value_mps
            if ramp.angle_rad > 0 and math.isfinite(lo):
                floor = climb_energy_speed_mps(
                    ramp.angle_rad, ramp.mu, ramp.length_m, self.params.climb_energy_factor
                )
                if floor > lo:
                    bound = dataclasses.replace(
                        bound,
                        value_mps=floor,
                        note=(bound.note + "; " if bound.note else "")
                        + f"raised to the energy floor {floor:.2f} m/s",
                    )
                    lo = floor
            if not (math.isfinite(lo) and math.isfinite(hi)):
                reason = f"bound not finite ({lo}, {hi})"
            elif lo > self.params.top_speed_mps:
                reason = f"needs {lo:.2f} m/s, more than the vehicle's top speed"
            elif lo > hi:
                # Beyond the paper: the climb's safe band is empty once both bounds carry
                # their uncertainty; no speed is known to be safe.
                reason = f"empty safe band: uphill min {lo:.2f} > uphill max {hi:.2f} m/s"
            if not reason and lo > 0.0:
                reason = self._reach_conflict(k, ramp, lo, s_m, speed_mps)
            if not reason and lo > 0.0:
                reason = self._climb_conflict(k, ramp, lo)
            if not reason and ramp.angle_rad < 0:
                reason = self._descent_conflict(k, ramp, hi)
            if reason:
                ok = False
        return RampJudgement(prob, ok, bound, upper, reason)

    def _reach_conflict(
        self, k: int, ramp: RampAhead, lo_mps: float, s_m: float, speed_mps: float
    ) -> str:
        """Returns why the vehicle, judging a climb from where it is, cannot reach its uphill
        minimum by the ramp, or "" (beyond the paper).

        Accelerating at a_brake (as the envelope's lower bound assumes) from its speed now,
        the vehicle must reach lo the envelope's reach before the ramp. A climb 2.2 m from the
        start that needed 1.94 m/s on mu 0.1 was otherwise taken at once after a replan, the
        vehicle still turning onto the path at full throttle, and it hit the wall.
        """
        if not _finite(s_m, speed_mps):
            return ""
        p = self.params
        path = self._paths[k]
        i = min(len(path) - 1, int(np.searchsorted(path.s_m, s_m)))
        mu, decel, _ = self._mu_and_horizon(k, i, float(self._mu[k][i]))
        if not (_finite(mu, decel) and decel > 0.0):
            return "acceleration to the climb not finite"
        room = max(ramp.s_start_m - s_m - p.envelope_reach_m, 0.0)
        accel = min(decel, p.traction_accel_share * mu * GRAVITY_MPS2)
        reach = math.sqrt(max(speed_mps, 0.0) ** 2 + 2.0 * accel * room)
        if reach < lo_mps:
            return (
                f"climb needs {lo_mps:.2f} m/s but from {max(speed_mps, 0.0):.2f} m/s the "
                f"{ramp.s_start_m - s_m:.1f} m left reach only {reach:.2f} m/s"
            )
        return ""

    def _descent_conflict(self, k: int, ramp: RampAhead, hi_mps: float) -> str:
        """Returns why a descent steeper than friction can hold cannot be left safely, or ""
        (beyond the paper).

        With tan a > mu the vehicle cannot brake on the slope: it leaves it at up to
        sqrt(v^2 + 2 g L (sin a - mu cos a)), entering at the downhill maximum v. The ramp
        trials vouch for that exit onto their run-out: `descent_runout_m` straight on the
        ramp's mu. Past it, the turns after the ramp must allow the exit speed (as for a
        climb's minimum, `_climb_conflict`), and above the top speed, which no flat trial
        drove, no other ramp may start before the vehicle has braked back to the top speed.
        A 1.5 m descent at -0.70 rad on mu 0.2 left at 3.8 m/s onto mu 0.78 and flipped; a
        3.9 m one at -0.23 rad on mu 0.05 left at 3.7 m/s 2.4 m before a 120 degree turn
        and hit the wall.
        """
        a = abs(ramp.angle_rad)
        excess = math.sin(a) - ramp.mu * math.cos(a)
        if excess <= 0.0 or not math.isfinite(hi_mps):
            return ""
        p = self.params
        exit_mps = math.sqrt(max(hi_mps, 0.0) ** 2 + 2.0 * GRAVITY_MPS2 * ramp.length_m * excess)
        if exit_mps > p.top_speed_mps:
            path = self._paths[k]
            i0, i1 = np.searchsorted(path.s_m, [ramp.s_end_m, ramp.s_end_m + p.descent_runout_m])
            mu_out = float(self._mu[k][i0 : max(i1, i0 + 1)].max())
            if mu_out > ramp.mu * (1.0 + _MU_TOL):
                return (
                    f"slides off the descent at {exit_mps:.2f} m/s (tan a > mu) onto mu "
                    f"{mu_out:g}, more grip than the ramp's {ramp.mu:g} that trials ran out on"
                )
            i = min(len(path) - 1, int(i0))
            mu, decel, _ = self._mu_and_horizon(k, i, float(self._mu[k][i]))
            if not (_finite(mu, decel) and decel > 0.0):
                return "braking after the descent not finite"
            settle_m = (exit_mps**2 - p.top_speed_mps**2) / (2.0 * decel) + p.envelope_reach_m
            for other in self._ramps[k]:
                if ramp.s_end_m < other.s_start_m < ramp.s_end_m + settle_m:
                    return (
                        f"slides off the descent at {exit_mps:.2f} m/s (tan a > mu), faster "
                        f"than the top speed {p.top_speed_mps:g} m/s, {settle_m:.1f} m of "
                        f"braking before ramp {other.index}"
                    )
        return self._climb_conflict(k, ramp, exit_mps, sides=("after",), what="descent exit")

    def _climb_conflict(
        self,
        k: int,
        ramp: RampAhead,
        lo_mps: float,
        sides: tuple[str, ...] = ("before", "after"),
        what: str = "climb",
    ) -> str:
        """Returns why a climb's uphill minimum clashes with the turns around it, or "".

        Beyond the paper: the climb is driven at >= lo from its start to its end, so a turn
        just before it (the vehicle cannot be at lo there and still make the turn) or just
        after it (it cannot brake from lo to the turn's speed in the room left) makes the path
        impassable, and it is replanned around like an untraversable ramp. Both use the
        braking envelope (acceleration taken equal to a_brake) with turns measured against
        the ramp's heading; without this a climb 3 m before a 120 degree turn on mu 0.01 left
        the vehicle 0.8 m/s where the turn allowed 0.5, and it hit the wall.
        """
        p = self.params
        path = self._paths[k]
        mus = self._mu[k]
        n = len(path)
        i0 = min(n - 1, int(np.searchsorted(path.s_m, ramp.s_start_m)))
        heading = float(path.heading_rad[i0])
        for side in sides:
            if side == "after":
                i = min(n - 1, int(np.searchsorted(path.s_m, ramp.s_end_m + p.ramp_exit_margin_m)))
            else:
                i = i0
            mu, decel, horizon = self._mu_and_horizon(k, i, float(mus[i]))
            cached = self._turn_curve(mu) if _finite(mu, decel) and decel > 0.0 else None
            if cached is None:
                return f"turn speeds around the {what} not finite"
            grid, curve = cached.grid_rad, cached.speed_mps
            # Above the top speed (a descent's exit) braking back to a turn takes longer.
            horizon = max(horizon, lo_mps**2 / (2.0 * decel) + p.envelope_reach_m)
            j = int(horizon / path.spacing_m)
            idx = (
                np.arange(i, min(n, i + 1 + j))
                if side == "after"
                else np.arange(max(0, i - j), i + 1)
            )
            theta = np.abs(
                np.remainder(path.heading_rad[idx] - heading + math.pi, 2.0 * math.pi) - math.pi
            )
            # Only turns count: on the straight itself the climb's minimum overrides the flat
            # speed (the speed decision block), as it does while driving.
            # (Straights allow the top speed, and a speed above it only after a descent,
            # which the caller checked: they never bind.)
            turning = theta >= p.alignment_eps_rad
            if not turning.any():
                continue
            theta = theta[turning]
            curve = np.where(grid < p.alignment_eps_rad, p.top_speed_mps, curve)
            room = np.abs(path.s_m[idx[turning]] - path.s_m[i])
            allowed, kb = braking_envelope(
                np.interp(theta, grid, curve), room, decel, p.envelope_reach_m
            )
            if allowed < lo_mps:
                return (
                    f"{what} needs {lo_mps:.2f} m/s but a {math.degrees(theta[kb]):.0f} deg "
                    f"turn {room[kb]:.1f} m {side} it allows {allowed:.2f} m/s there"
                )
        return ""

    def _blocked_ahead(
        self, k: int, s_m: float, sensing_m: float, speed_mps: float = math.nan
    ) -> str:
        """Returns what blocks path k within sensing range of s (the first untraversable ramp
        or unvouched turn), or "" if nothing does."""
        for ramp in self._ramps[k]:
            if ramp.s_end_m + self.params.ramp_exit_margin_m < s_m:
                continue
            if ramp.s_start_m - s_m > sensing_m:
                break
            if not self._judge(k, ramp, s_m, speed_mps).traversable:
                return f"ramp {ramp.index} not traversable"
        for stretch in self._unvouched[k]:
            if stretch.s_end_m >= s_m and stretch.s_start_m - s_m <= sensing_m:
                return f"{stretch.label} not vouched for"
        return ""

    # --- replanning ------------------------------------------------------------------------
    def _replan_or_halt(
        self, obs: Observation, label: str, detail: str, verdict: str
    ) -> tuple[float, float]:
        """Switches to the next path by priority that the vehicle is on (within delta/2) and
        on which nothing in sight blocks it (the paper's modified A*); else stops.

        `label` names the blocker on the active path ("ramp 0"), `detail` describes it and
        `verdict` says why it blocks ("not traversable (...)")."""
        old = self.active_path
        self._rejected.add(old)
        radius = self.params.replan_radius_fraction * self._delta_m
        tried = []
        for k in self._priority:
            if k in self._rejected:
                continue
            cand = self._paths[k]
            idx = cand.nearest_index(obs.x_m, obs.y_m, -1)
            dist = cand.distance_m(obs.x_m, obs.y_m, idx)
            if dist > radius:
                tried.append(f"{self._name(k)}: {dist:.2f} m away > delta/2 = {radius:.2f} m")
                continue
            mu, lookahead = self._mu_and_lookahead(k, idx)
            sensing = max(self.params.sensing_range_m, lookahead)
            blocked = self._blocked_ahead(k, float(cand.s_m[idx]), sensing, obs.speed_mps)
            if blocked:
                self._rejected.add(k)
                tried.append(f"{self._name(k)}: {blocked}")
                continue
            # A switch asks for its heading change at the vehicle, with no lead-in: one of
            # more than eps (eq. 4's misalignment on the new path) is made at no more than
            # the creep speed (pure pursuit pivots there); until then the vehicle brakes on
            # along the old path.
            off = self._misalignment_rad(cand, idx, obs)
            if (
                off > self.params.alignment_eps_rad
                and obs.speed_mps > self.params.alignment_creep_mps
            ):
                why = (
                    f"braking to {self.params.alignment_creep_mps:g} m/s to switch to "
                    f"{self._name(k)} ({math.degrees(off):.0f} deg off the vehicle's heading)"
                )
                return self._stop(obs, BOUND_SWITCH, why)
            self.active_path = k
            self._index_shift = idx
            self._events.append(
                f"t={obs.time_s:.2f} s: replanned {self._name(old)} -> {self._name(k)} "
                f"({label} of {self._name(old)} {detail} {verdict})"
            )
            return self(obs)
        reason = f"{label} of path {self._name(old)} {detail} {verdict} and no other path" + (
            f" ({'; '.join(tried)})" if tried else ""
        )
        return self._halt(obs, reason)

    # --- stopping --------------------------------------------------------------------------
    def _halt(self, obs: Observation, reason: str) -> tuple[float, float]:
        if self.halted is None:
            self.halted = reason
            self._events.append(f"t={obs.time_s:.2f} s: halted: {reason}")
        return self._stop(obs, BOUND_HALT, reason)

    def _fallback(self, obs: Observation, fault: str) -> tuple[float, float]:
        """Commands a stop for this tick (steering on if the pose can be trusted)."""
        self._fault_ticks += 1
        self._aligned_ticks = 0
        lasting = self._fault_ticks * self.params.control_dt_s >= self.params.fallback_halt_s
        if lasting and self.halted is None:
            self.halted = f"fault for {self.params.fallback_halt_s:g} s: {fault}"
            self._events.append(f"t={obs.time_s}: halted: {self.halted}")
        return self._stop(obs, BOUND_FALLBACK, fault)

    def _stop(self, obs: Observation, bound: str, why: str) -> tuple[float, float]:
        """Commands 0 m/s (steering on if the pose can be trusted) and records why."""
        self._previous_mps = self._target_mps = 0.0
        w = 0.0
        if self._pose_ok(obs):
            w = self._steer(self._paths[self.active_path], obs.path_index, obs)
        self._record(obs, math.nan, math.nan, math.nan, math.nan, None, bound, 0.0, why, 0.0)
        return 0.0, w

    def _misalignment_rad(self, path: ResampledPath, i: int, obs: Observation) -> float:
        """Returns |phi_x - psi_tau| of eq. (4) by `PlannerParams.alignment_reference`."""
        p = self.params
        if p.alignment_reference == "path":
            ja = min(len(path), i + 1 + p.pursuit.horizon_points)
            return turn_angle_rad(path.heading_rad[i:ja], obs.yaw_rad)
        g = intermediate_goal_index(path, i, obs.x_m, obs.y_m, p.pursuit)
        bearing = math.atan2(path.ys[g] - obs.y_m, path.xs[g] - obs.x_m)
        return abs(wrap_angle(bearing - obs.yaw_rad))

    def _friction_eps_rad(self, k: int, i: int, target_mps: float, obs: Observation) -> float:
        """Returns the largest heading error that pure pursuit corrects at `target_mps`
        without slipping and within the corridor (`PlannerParams.alignment_eps_rule`).

        Eq. 2 answers an error e with the yaw rate gain * e: at speed v that asks a lateral
        acceleration of gain * v * e, which must fit the friction left beside the misaligned
        traction ramp, sqrt(1 - share^2) mu g; and the error decays at the rate gain, so the
        vehicle drifts about v * e / gain sideways meanwhile, which must fit the room left
        in the flat model's corridor (delta' less the distance to the path)."""
        p = self.params
        if not target_mps > 0.0:
            return math.inf
        path = self._paths[k]
        r = self._footprint_points
        mu = float(self._under[k][max(0, i - r) : i + p.pursuit.horizon_points + 1].min())
        share = min(1.0, p.misaligned_ramp_share * p.traction_accel_share)
        lateral = math.sqrt(1.0 - share * share) * mu * GRAVITY_MPS2
        off_m = math.hypot(obs.x_m - path.xs[i], obs.y_m - path.ys[i])
        room = max(0.0, self._delta_flat_m - off_m)
        gain = p.pursuit.gain
        return min(lateral / (gain * target_mps), gain * room / target_mps)

    def _steer(self, path: ResampledPath, i: int, obs: Observation) -> float:
        w = yaw_rate_radps(path, i, obs.x_m, obs.y_m, obs.yaw_rad, self.params.pursuit)
        return w if math.isfinite(w) else 0.0

    # --- checks ----------------------------------------------------------------------------
    def _pose_ok(self, obs: Observation) -> bool:
        n = len(self._paths[self.active_path])
        return (
            _finite(obs.x_m, obs.y_m, obs.yaw_rad)
            and isinstance(obs.path_index, (int, np.integer))
            and 0 <= obs.path_index < n
        )

    def _check_observation(self, obs: Observation) -> str:
        """Returns why the observation cannot be used, or "" when it can."""
        if not self._pose_ok(obs):
            return (
                f"pose not usable (x={obs.x_m}, y={obs.y_m}, yaw={obs.yaw_rad}, "
                f"index={obs.path_index})"
            )
        if not _finite(obs.speed_mps):
            return f"speed not finite ({obs.speed_mps})"
        age = getattr(obs, "pose_age_s", 0.0)
        if not (isinstance(age, (int, float)) and math.isfinite(age) and age >= 0.0):
            return f"pose age not usable ({age})"
        return ""

    def _name(self, k: int) -> str:
        return self._course.paths[k].name if self._course is not None else str(k)

    # --- the trace -------------------------------------------------------------------------
    def _record(
        self,
        obs: Observation,
        s: float,
        mu: float,
        lookahead: float,
        theta: float,
        pred: SpeedPrediction | None,
        bound: str,
        bound_value: float,
        why: str,
        v: float,
    ) -> None:
        if pred is None:
            value = mean = std = math.nan
            in_domain = True
        else:
            value, mean, std, in_domain = (
                pred.value_mps,
                pred.mean_mps,
                pred.std_mps,
                pred.in_domain,
            )
        self._trace.append(
            (
                obs.time_s,
                self.active_path,
                s,
                obs.speed_mps,
                mu,
                lookahead,
                theta,
                value,
                mean,
                std,
                in_domain,
                self._aligned_ticks,
                bound,
                bound_value,
                why,
                v,
            )
        )

    TRACE_COLUMNS = (
        "time_s",
        "path",
        "s_m",
        "speed_mps",
        "mu",
        "lookahead_m",
        "theta_rad",
        "flat_value_mps",
        "flat_mean_mps",
        "flat_std_mps",
        "flat_in_domain",
        "aligned_ticks",
        "bound",
        "bound_mps",
        "why",
        "cmd_speed_mps",
    )

    def decision_trace(self) -> dict[str, Any]:
        """Returns the per-tick decisions as named columns, plus the run's events."""
        cols: dict[str, Any] = {}
        rows = (
            list(zip(*self._trace, strict=True)) if self._trace else [()] * len(self.TRACE_COLUMNS)
        )
        for name, col in zip(self.TRACE_COLUMNS, rows, strict=True):
            if name in ("bound", "why"):
                cols[name] = list(col)
            elif name == "flat_in_domain":
                cols[name] = np.asarray(col, dtype=bool)
            elif name in ("path", "aligned_ticks"):
                cols[name] = np.asarray(col, dtype=int)
            else:
                cols[name] = np.asarray(col, dtype=float)
        cols["events"] = list(self._events)
        cols["ramp_judgements"] = {
            f"{self._name(k)}/{j}": dataclasses.asdict(v) for (k, j), v in self._judged.items()
        }
        return cols
