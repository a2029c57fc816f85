"""The learned speed models at run time: model files, numpy inference, K-sample uncertainty.

Six small networks (sections V-B-2, V-C-2, V-C-3; `uphill_max` and `flat_feasible` go beyond
the paper), each a single tanh hidden layer:

| network        | inputs (raw units)                  | output                              |
|----------------|-------------------------------------|-------------------------------------|
| flat           | mu, turn_rad, delta_m               | max safe speed, m/s, in [lo, hi]    |
| flat_feasible  | mu, turn_rad, delta_m               | probability some speed is safe      |
| traversability | length_m, angle_rad (signed), mu    | probability the ramp can be crossed |
| downhill       | mu, angle_rad (magnitude), length_m | max safe speed down the ramp, m/s   |
| uphill         | mu, angle_rad (magnitude), length_m | min safe speed up the ramp, m/s     |
| uphill_max     | mu, angle_rad (magnitude), length_m | max safe speed up the ramp, m/s     |

`uphill_max` exists because the measured ramp labels show that steep climbs have an upper safe
speed too (1 m at +0.6 rad on mu = 1: safe 0.1-1.6 m/s, flips from 1.7 m/s), which the paper's
speed decision block, raising speed only to the uphill minimum, does not guard against.
`flat_feasible` exists because in narrow corridors no tested speed is safe (pure pursuit cuts a
90 degree corner by ~0.43 m even at 0.2 m/s), and the flat network's output floor, the slowest
speed, cannot say so: where its K-sample mean probability is below 0.5 the flat prediction is
`vouched=False`, and the planner refuses the turn as it refuses an untraversable ramp.

Features: mu enters as log10(mu) (friction spans 0.009..1, two decades, and the safe speed
changes most at the slippery end); the flat network's delta too (0.25..4 m: the safe speed
falls off a cliff between 0.5 and 0.4 m, where pure pursuit's corner cut alone uses up delta,
and input noise of one size in standardised units would blur 0.4 m as much as 4 m); features
are then standardised with the training mean/std.
Uncertainty (section V-D): the input is copied K times, Gaussian noise of the trained level
(in standardised units) is added, the network runs once on the (K, 3) batch, and the safe side
is mean - m*sigma (flat, downhill, uphill_max) or mean + m*sigma (uphill).

The runtime is numpy only: it never imports JAX (a robot loads weights and runs in
microseconds). Its parts: `model_files` (the files, their checks, `save_network` for `train`),
`network` (one network and its fast sampler), `lookahead` (Table I) and `domain` (the trained
box and the corner guard); `LearnedSpeedModels` here puts them behind the `SpeedModels`
protocol.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from terrain_speed.control.speed_interface import SpeedPrediction, SpeedPredictions
from terrain_speed.learning.arc_table import (
    CRAWL_FILE,
    ArcTable,
    ArcTableError,
    load_arc_table,
)
from terrain_speed.learning.descent_bands import (
    DescentBands,
    DescentBandsError,
    load_descent_bands,
)
from terrain_speed.learning.domain import (
    DOMAIN_TOL,
    check_finite,
    flat_clamp,
    grid_corners,
    ramp_box,
)
from terrain_speed.learning.lookahead import LookaheadTable, load_lookahead
from terrain_speed.learning.model_files import (
    DEFAULT_MODELS_DIR,
    LOOKAHEAD_FILE,
    NETWORK_NAMES,
    ModelFileError,
    load_networks,
)
from terrain_speed.learning.network import Network, Sampler

__all__ = [
    "DEFAULT_MODELS_DIR",
    "LearnedSpeedModels",
    "LookaheadTable",
    "ModelFileError",
    "Network",
    "UncertaintySettings",
]


@dataclasses.dataclass(frozen=True)
class UncertaintySettings:
    """How a prediction turns K noisy network outputs into one safe value (section V-D)."""

    samples: int = 10  # K noisy copies of the input per query (paper: 10)
    std_multiple: float = 2.0  # m in mean -/+ m*sigma (paper: 2)
    seed: int = 0  # seeds each network's numpy Generator, so predictions are reproducible

    def __post_init__(self) -> None:
        if self.samples < 2:
            raise ValueError(f"samples: {self.samples} must be >= 2 to estimate a std")
        if not (math.isfinite(self.std_multiple) and self.std_multiple >= 0):
            raise ValueError(f"std_multiple: {self.std_multiple} must be finite and >= 0")


def ice_speed(
    arcs: ArcTable | None,
    crawls: ArcTable | None,
    mu: float,
    turns: np.ndarray | float,
    delta_m: float,
    speeds_mps: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Returns (speed, vouched) per turn below the flat network's trained mu, where the
    sharp-corner trials ran on ice it was not trained on: the arc table's radius-0 least
    label over the grid cell around (turn, mu, delta) vouches for `speeds_mps` where it is
    at least that; else the crawl table's, the fastest crawl speed that it and every slower
    one kept within delta, vouches for itself where it is slower."""
    t = np.atleast_1d(np.asarray(turns, dtype=float))
    zeros = np.zeros(t.shape)
    vouched = np.zeros(t.shape, dtype=bool)
    if arcs is not None:
        table = arcs.max_speed_mps(t, mu, zeros, delta_m)
        vouched = np.isfinite(table) & (table > 0.0) & (table >= speeds_mps)
    if crawls is None or vouched.all():
        return speeds_mps, vouched
    crawl = crawls.max_speed_mps(t, mu, zeros, delta_m)
    slow = ~vouched & np.isfinite(crawl) & (crawl > 0.0)
    return np.where(slow, np.minimum(speeds_mps, crawl), speeds_mps), vouched | slow


class LearnedSpeedModels:
    """The six networks and the look-ahead table behind the `SpeedModels` protocol.

    Out-of-domain rule (inputs outside the box the network was trained on, per input):
    - on the easier side (more friction, a gentler turn, more allowed deviation, a shorter or
      shallower ramp) the input is clamped to the box: the trained edge is the harder case,
      so its prediction is the conservative one;
    - on the harder side the network is not trusted: flat mu below the trained minimum clamps
      mu and scales the speed by sqrt(mu / mu_min) (cornering speed ~ sqrt(mu g r)), and where
      that falls below the slowest trained speed the prediction is floored there with
      `vouched=False` (no trial drove so slowly; the planner refuses such a turn); a turn
      sharper than trained or a delta tighter than trained gives the slowest trained speed;
      a ramp steeper or more slippery than trained, or longer than trained where friction
      alone cannot hold the vehicle on it (`statically_holdable`), is not traversable (0.0),
      its downhill and uphill maximum are the slowest trained speed and its uphill minimum
      the fastest; a longer ramp friction can hold is clamped to the longest trained.
    Either way the prediction has `in_domain=False` and a `note` naming the input.
    Turn angles are taken by magnitude (the vehicle is symmetric); ramp bounds take the angle's
    magnitude (the network's direction is fixed by which method is called).
    """

    def __init__(
        self,
        networks: Mapping[str, Network],
        lookahead: LookaheadTable,
        settings: UncertaintySettings | None = None,
        source: str = "",
        arcs: ArcTable | None = None,
        descents: DescentBands | None = None,
        crawls: ArcTable | None = None,
    ):
        self.settings = settings or UncertaintySettings()
        self.arcs = arcs  # the arc trials' table; None: bends are taken as sharp corners
        self.crawls = crawls  # the crawl trials' table; None: no turn is vouched under 0.2 m/s
        self.descents = descents  # the descents' fast bands; None: refused descents stay so
        self.networks = dict(networks)
        self.lookahead = lookahead
        self.source = source
        missing = [n for n in NETWORK_NAMES if n not in self.networks]
        if missing:
            raise ModelFileError(f"{source or '(models)'}: networks: missing {missing}")
        k = self.settings.samples
        # One fixed-seed Generator per network: the same sequence of queries gives the same answers.
        self.rngs = {
            n: np.random.default_rng([self.settings.seed, i]) for i, n in enumerate(NETWORK_NAMES)
        }
        self._samplers = {n: Sampler(self.networks[n], k, self.rngs[n]) for n in NETWORK_NAMES}
        flat = self.networks["flat"]
        self._flat_box = (flat.domain["mu"], flat.domain["turn_rad"], flat.domain["delta_m"])
        feas = self.networks["flat_feasible"].domain
        self._feasible_box = (feas["mu"], feas["turn_rad"], feas["delta_m"])
        self._flat_lo, self._flat_hi = flat.output_lo, flat.output_hi
        self._multiple = self.settings.std_multiple

    def reseed(self) -> None:
        """Restarts every network's noise stream, so a run's answers do not depend on the
        queries made before it (the planner calls this at reset)."""
        for i, n in enumerate(NETWORK_NAMES):
            rng = np.random.default_rng([self.settings.seed, i])
            self.rngs[n] = rng
            self._samplers[n].rng = rng

    @classmethod
    def load(
        cls, models_dir: Path | None = None, settings: UncertaintySettings | None = None
    ) -> LearnedSpeedModels:
        """Loads and cross-checks the six model files and the look-ahead table of a directory."""
        models_dir = Path(models_dir) if models_dir is not None else DEFAULT_MODELS_DIR
        networks, lookahead_sha256 = load_networks(models_dir)
        table = load_lookahead(models_dir / LOOKAHEAD_FILE, expected_sha256=lookahead_sha256)
        try:
            arcs = load_arc_table(models_dir)
            crawls = load_arc_table(models_dir, CRAWL_FILE)
            descents = load_descent_bands(models_dir)
        except (ArcTableError, DescentBandsError) as err:
            raise ModelFileError(err.problems) from None
        return cls(networks, table, settings, str(models_dir), arcs, descents, crawls)

    # --- the SpeedModels protocol ---------------------------------------------------------

    def lookahead_m(self, mu: float) -> float:
        """Returns the reaction distance for friction `mu` (Table I, derived from data)."""
        check_finite("lookahead_m", mu=mu)
        return self.lookahead.lookahead_m_at(mu)

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        """Returns mean - m*sigma of the flat network's max safe speed (section V-B-2, V-D)."""
        asked = (mu, abs(turn_rad), delta_m)
        mu, turn, delta_m, scale, floor, notes = flat_clamp(self._flat_box, mu, turn_rad, delta_m)
        mean, std = self._samplers["flat"].mean_std(math.log10(mu), turn, math.log10(delta_m))
        value = (self._flat_lo if floor else mean - self._multiple * std) * scale
        # Scaled below the slowest speed any trial drove, the network vouches for no speed;
        # the sharp-corner trials on that ice may (`ice_speed`).
        vouched = scale == 1.0 or value >= self._flat_lo
        raw, value = value, min(max(value, self._flat_lo), self._flat_hi)
        if not vouched:
            ice, ok = ice_speed(self.arcs, self.crawls, *asked, np.array([value]))
            vouched, value = bool(ok[0]), float(ice[0])
            notes.append(
                f"{raw:.3f} m/s < slowest trained {self._flat_lo:g}: "
                + (
                    f"the sharp-corner trials on that mu vouch for {value:.2f} m/s"
                    if vouched
                    else "unvouched"
                )
            )
        mean = min(max(mean, self._flat_lo), self._flat_hi)
        if notes:
            return SpeedPrediction(value, mean, std, False, "; ".join(notes), vouched)
        return SpeedPrediction(value, mean, std)

    def descent_fast_min_speed(self, length_m: float, angle_rad: float, mu: float) -> float:
        """Returns the lowest speed from which the ramp trials around a descent crossed it at
        every faster speed (`descent_bands`); nan where none vouch for one, or the set has no
        such table."""
        if self.descents is None:
            return math.nan
        return self.descents.fast_min_speed_mps(length_m, angle_rad, mu)

    def arc_max_speed_many(
        self, turn_rads: np.ndarray, mus: np.ndarray | float, radii_m: np.ndarray, delta_m: float
    ) -> np.ndarray:
        """Returns the arc trials' max safe speed per (turn, mu, radius) at `delta_m`: the
        least label of the grid cell around it (`arc_table`); nan outside the trials' grid,
        or for every query when the set has no arc table."""
        if self.arcs is None:
            return np.full(np.broadcast(turn_rads, mus, radii_m).shape, np.nan)
        return self.arcs.max_speed_mps(np.abs(turn_rads), mus, radii_m, delta_m)

    def arc_max_speed_prepared(
        self,
        mus: np.ndarray | float,
        radii_m: np.ndarray,
        delta_m: float,
        cap_mps: float = math.inf,
        bends_only: bool = False,
    ) -> Callable[[np.ndarray, np.ndarray | slice], np.ndarray]:
        """Returns `arc_max_speed_many` for fixed (mu, radius) points, capped at `cap_mps`
        (nan at a turn of 0 if `bends_only`): f(turns, idx) answers points idx at `turns`,
        the points' cells read once (`ArcTable.prepared`)."""
        if self.arcs is None:
            return lambda turns, idx: np.full(np.shape(turns), np.nan)
        answer = self.arcs.prepared(mus, radii_m, delta_m, cap_mps, bends_only)
        return lambda turns, idx: answer(np.abs(turns), idx)

    def flat_max_speed_many(
        self, mu: float, turn_rads: np.ndarray, delta_m: float
    ) -> SpeedPredictions:
        """Returns `flat_max_speed(mu, t, delta_m)` for every t of `turn_rads` in one batched
        pass, from the same noise draws in the same order as one call per turn (a turn-speed
        curve asks hundreds; the notes are left out: ask one turn for its note)."""
        turns = np.abs(np.asarray(turn_rads, dtype=float).ravel())
        if not np.all(np.isfinite(turns)):
            raise ValueError(f"flat_max_speed_many: turn_rads {turn_rads}: must be finite")
        asked_mu, turns_asked, asked_delta = mu, turns, delta_m
        mu, _, delta_m, scale, floor_all, _ = flat_clamp(self._flat_box, mu, 0.0, delta_m)
        turn_hi = self._flat_box[1][1]
        sharp = turns > turn_hi * (1 + DOMAIN_TOL)
        floor = sharp | floor_all
        turns = np.where(sharp, turn_hi, turns)
        feats = np.column_stack(
            [np.full(turns.size, math.log10(mu)), turns, np.full(turns.size, math.log10(delta_m))]
        )
        mean, std = self._samplers["flat"].mean_std_many(feats)
        value = np.where(floor, self._flat_lo, mean - self._multiple * std) * scale
        vouched = np.full(turns.size, scale == 1.0) | (value >= self._flat_lo)
        clipped = np.clip(value, self._flat_lo, self._flat_hi)
        if not vouched.all():
            ice, ok = ice_speed(self.arcs, self.crawls, asked_mu, turns_asked, asked_delta, clipped)
            clipped = np.where(vouched, clipped, ice)
            vouched |= ok
        return SpeedPredictions(
            clipped,
            np.clip(mean, self._flat_lo, self._flat_hi),
            std,
            vouched,
        )

    def flat_feasible(self, mu: float, turn_rad: float, delta_m: float) -> float:
        """Returns the mean over K noisy copies of the probability that some tested speed
        keeps a turn of `turn_rad` on `mu` within `delta_m` (beyond the paper).

        Inputs outside the trained box are clamped to it: on the easier side the edge is the
        harder case; on the harder side (mu, turn or delta beyond it) `flat_max_speed` already
        gives the slowest speed or refuses it, and an infeasible edge stays infeasible beyond.
        """
        check_finite("flat_feasible", turn_rad=turn_rad)
        log_mu, log_delta = self._feasible_inputs(mu, delta_m)
        turn_lo, turn_hi = self._feasible_box[1]
        turn = min(max(abs(turn_rad), turn_lo), turn_hi)
        return self._samplers["flat_feasible"].mean_std(log_mu, turn, log_delta)[0]

    def flat_feasible_many(self, mu: float, turn_rads: np.ndarray, delta_m: float) -> np.ndarray:
        """Returns `flat_feasible(mu, t, delta_m)` for every t of `turn_rads` in one batched
        pass, from the same noise draws in the same order as one call per turn."""
        turns = np.abs(np.asarray(turn_rads, dtype=float).ravel())
        if not np.all(np.isfinite(turns)):
            raise ValueError(f"flat_feasible_many: turn_rads {turn_rads}: must be finite")
        log_mu, log_delta = self._feasible_inputs(mu, delta_m)
        n = turns.size
        feats = np.column_stack(
            [np.full(n, log_mu), np.clip(turns, *self._feasible_box[1]), np.full(n, log_delta)]
        )
        return self._samplers["flat_feasible"].mean_std_many(feats)[0]

    def _feasible_inputs(self, mu: float, delta_m: float) -> tuple[float, float]:
        """Returns log10 of mu and delta clamped to `flat_feasible`'s trained box; raises
        ValueError unless both are finite and positive."""
        check_finite("flat_feasible", mu=mu, delta_m=delta_m)
        if mu <= 0 or delta_m <= 0:
            raise ValueError(f"flat_feasible: mu={mu}, delta_m={delta_m}: must be > 0")
        (mu_lo, mu_hi), _, (delta_lo, delta_hi) = self._feasible_box
        return math.log10(min(max(mu, mu_lo), mu_hi)), math.log10(
            min(max(delta_m, delta_lo), delta_hi)
        )

    def ramp_traversable(self, *, length_m: float, angle_rad: float, mu: float) -> float:
        """Returns the mean over K noisy copies of the traversability probability (V-C-2)."""
        check_finite("ramp_traversable", length_m=length_m, angle_rad=angle_rad, mu=mu)
        net = self.networks["traversability"]
        inputs, harder, _ = ramp_box(net, mu, angle_rad, length_m)
        if harder:
            return 0.0
        mu_c, angle_abs, length_c = inputs
        angle = math.copysign(angle_abs, angle_rad)
        sampler = self._samplers["traversability"]
        mean, _ = sampler.mean_std(length_c, angle, math.log10(mu_c))
        corners = grid_corners(net, (length_c, angle, mu_c)) if angle < 0.0 else []
        if corners:  # descents only: see `domain.grid_corners`
            feats = np.array([(ln, a, math.log10(m)) for ln, a, m in corners])
            mean = min(mean, float(sampler.mean_std_many(feats)[0].min()))
        return mean

    def downhill_max_speed(
        self, *, mu: float, angle_rad: float, length_m: float
    ) -> SpeedPrediction:
        """Returns mean - m*sigma of the downhill network's max safe speed (V-C-3, V-D)."""
        return self._ramp_bound("downhill", mu, angle_rad, length_m, -1.0)

    def uphill_min_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns mean + m*sigma of the uphill network's min safe speed (V-C-3, V-D)."""
        return self._ramp_bound("uphill", mu, angle_rad, length_m, +1.0)

    def uphill_max_speed(self, *, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns mean - m*sigma of the uphill_max network's max safe speed up the ramp (V-D)."""
        return self._ramp_bound("uphill_max", mu, angle_rad, length_m, -1.0)

    def braking_decel_mps2(self, mu: float) -> float:
        """Returns the measured stopping deceleration at `mu` (v^2 / 2 d_stop, lookahead.json)."""
        check_finite("braking_decel_mps2", mu=mu)
        if mu <= 0:
            raise ValueError(f"braking_decel_mps2: mu={mu} must be > 0")
        return self.lookahead.braking_decel_mps2_at(mu)

    # --- helpers -----------------------------------------------------------------------------

    def _ramp_bound(
        self, name: str, mu: float, angle_rad: float, length_m: float, side: float
    ) -> SpeedPrediction:
        """Returns the ramp network `name`'s bound, mean + side*m*sigma, on its safe side."""
        check_finite(name, mu=mu, angle_rad=angle_rad, length_m=length_m)
        net = self.networks[name]
        (mu_c, angle_abs, length_c), harder, notes = ramp_box(net, mu, angle_rad, length_m)
        sampler = self._samplers[name]
        mean, std = sampler.mean_std(math.log10(mu_c), angle_abs, length_c)
        if harder:
            # side -1 (max speed, over-prediction unsafe): slowest; +1 (min speed): fastest.
            value = net.output_lo if side < 0 else net.output_hi
            notes.append("untrusted: " + ("slowest" if side < 0 else "fastest") + " trained speed")
        else:
            value = mean + side * self._multiple * std
            # The corner guard (`domain.grid_corners`): no better than at the grid points around.
            corners = grid_corners(net, (mu_c, angle_abs, length_c)) if name == "downhill" else []
            if corners:
                feats = np.array([(math.log10(m), a, ln) for m, a, ln in corners])
                c_mean, c_std = sampler.mean_std_many(feats)
                c_value = c_mean + side * self._multiple * c_std
                value = (
                    min(value, float(c_value.min()))
                    if side < 0
                    else max(value, float(c_value.max()))
                )
            value = min(max(value, net.output_lo), net.output_hi)
        mean = min(max(mean, net.output_lo), net.output_hi)
        if notes:
            return SpeedPrediction(value, mean, std, False, "; ".join(notes))
        return SpeedPrediction(value, mean, std)
