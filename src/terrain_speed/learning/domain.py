"""The trained box of a network and what a query outside it gets: clamping to the box on
the easier side, the static-hold rule for ramps longer than trained, and the corner guard
that keeps a ramp network between grid points no more optimistic than at the points around.

The rule as a whole is `LearnedSpeedModels`'s docstring; these are its parts.
"""

from __future__ import annotations

import bisect
import itertools
import math

from terrain_speed.control.speed_interface import STATIC_HOLD_MARGIN, statically_holdable
from terrain_speed.learning.network import Network

# Relative slack on the trained box: grid values pass through JSON and float32 round trips.
DOMAIN_TOL = 1e-6
Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]  # (lo, hi) per input


def check_finite(where: str, **values: float) -> None:
    """Raises ValueError naming the first input that is not finite."""
    for k, v in values.items():
        if not math.isfinite(v):
            raise ValueError(f"{where}: {k}={v} is not finite")


def grid_bracket(values: tuple[float, ...], x: float) -> tuple[float, ...]:
    """Returns the grid values either side of x (x itself when it is one, to 1e-9)."""
    if not values:
        return (x,)
    k = bisect.bisect_left(values, x)
    if k < len(values) and abs(values[k] - x) <= 1e-9 * max(1.0, abs(x)):
        return (values[k],)
    if k == 0 or k == len(values):
        return (values[min(k, len(values) - 1)],)
    return (values[k - 1], values[k])


def flat_clamp(
    box: Box, mu: float, turn_rad: float, delta_m: float
) -> tuple[float, float, float, float, bool, list[str]]:
    """Returns the flat query's mu, turn magnitude and delta clamped to the trained `box`
    ((lo, hi) of mu, turn and delta), the speed's scale below the trained mu, whether the
    slowest speed is forced (a turn sharper or a delta tighter than trained), and the notes;
    raises ValueError on inputs no query allows."""
    if not (math.isfinite(mu) and math.isfinite(turn_rad) and math.isfinite(delta_m)) or mu <= 0:
        raise ValueError(
            f"flat_max_speed: mu={mu}, turn_rad={turn_rad}, delta_m={delta_m}: "
            "must be finite, mu > 0"
        )
    (mu_lo, mu_hi), (_, turn_hi), (delta_lo, delta_hi) = box
    turn = abs(turn_rad)
    notes: list[str] = []
    scale = 1.0
    floor = False
    if mu < mu_lo * (1 - DOMAIN_TOL):
        notes.append(f"mu {mu:g} below trained {mu_lo:g}: clamped, speed x sqrt(mu/mu_min)")
        scale = math.sqrt(mu / mu_lo)
        mu = mu_lo
    elif mu > mu_hi * (1 + DOMAIN_TOL):
        notes.append(f"mu {mu:g} above trained {mu_hi:g}: clamped")
        mu = mu_hi
    if turn > turn_hi * (1 + DOMAIN_TOL):
        notes.append(
            f"turn {math.degrees(turn):.1f} deg above trained "
            f"{math.degrees(turn_hi):.1f}: slowest speed"
        )
        turn, floor = turn_hi, True
    if delta_m < delta_lo * (1 - DOMAIN_TOL):
        notes.append(f"delta {delta_m:g} m below trained {delta_lo:g}: slowest speed")
        delta_m, floor = delta_lo, True
    elif delta_m > delta_hi * (1 + DOMAIN_TOL):
        notes.append(f"delta {delta_m:g} m above trained {delta_hi:g}: clamped")
        delta_m = delta_hi
    return mu, turn, delta_m, scale, floor, notes


def ramp_box(
    net: Network, mu: float, angle_rad: float, length_m: float
) -> tuple[tuple[float, float, float], bool, list[str]]:
    """Returns clamped (mu, |angle|, length), whether an input lay on the harder side, notes."""
    if mu <= 0:
        raise ValueError(f"{net.name}: mu={mu} must be > 0")
    (mu_lo, mu_hi) = net.domain["mu"]
    (a_lo, a_hi) = net.domain["angle_rad_abs"]
    (l_lo, l_hi) = net.domain["length_m"]
    angle = abs(angle_rad)
    mu_in = mu
    notes: list[str] = []
    harder = False
    if mu < mu_lo * (1 - DOMAIN_TOL):
        notes.append(f"mu {mu:g} below trained {mu_lo:g}")
        mu, harder = mu_lo, True
    elif mu > mu_hi * (1 + DOMAIN_TOL):
        notes.append(f"mu {mu:g} above trained {mu_hi:g}: clamped")
        mu = mu_hi
    if angle > a_hi * (1 + DOMAIN_TOL):
        notes.append(f"|angle| {angle:g} rad above trained {a_hi:g}")
        angle, harder = a_hi, True
    elif angle < a_lo * (1 - DOMAIN_TOL):
        notes.append(f"|angle| {angle:g} rad below trained {a_lo:g}: clamped")
        angle = a_lo
    if length_m > l_hi * (1 + DOMAIN_TOL):
        # Momentum carries a climb only so far, and a descent steeper than friction can
        # hold keeps gaining speed, so the trained edge speaks for a longer ramp only if
        # friction alone holds the vehicle on it (`statically_holdable`); then speed is
        # not used up along the ramp and the longest trained ramp is the binding case.
        if statically_holdable(abs(angle_rad), mu_in):
            notes.append(
                f"length {length_m:g} m above trained {l_hi:g}: friction holds the vehicle "
                f"(tan|a| <= {STATIC_HOLD_MARGIN:g} mu), clamped"
            )
            length_m = l_hi
        else:
            notes.append(
                f"length {length_m:g} m above trained {l_hi:g} and tan|a| > "
                f"{STATIC_HOLD_MARGIN:g} mu"
            )
            length_m, harder = l_hi, True
    elif length_m < l_lo * (1 - DOMAIN_TOL):
        notes.append(f"length {length_m:g} m below trained {l_lo:g}: clamped")
        length_m = l_lo
    return (mu, angle, length_m), harder, notes


def grid_corners(
    net: Network, point: tuple[float, float, float]
) -> list[tuple[float, float, float]]:
    """Returns the label-grid points around `point` (in the network's input order).

    The corner guard (beyond the paper): between grid points a ramp network is never
    taken as more optimistic than at the grid points around the query. The trials are
    chaotic on steep ramps, and a network fitted to them exactly at the grid points
    can bulge in between: the traversability network gave p = 0.71 to a 0.80 rad
    descent on mu 0.16 that every trial at mu 0.09 and 0.2 flipped on (p <= 0.02 there),
    and the vehicle flipped on it (random course seed 1 no. 5).

    Along mu both neighbours count (neither side is the harder one on a descent: grip
    flips the vehicle, ice lets it slide). Along length and angle only the easier one
    (shorter, shallower) does: its robust descent label (`labels.ramp_labels`) already
    holds on the harder neighbours, so the cell up to the next grid point is covered;
    taking the harder corner too judged a -0.41 rad descent by the trials at -0.6 rad
    (the label at -0.5 is itself robust) and capped it at 0.28 m/s on mu 0.9, where
    every trial at -0.4 rad succeeded at all 20 speeds.
    """
    if not net.grid:
        return []
    axes = []
    for key, x in zip(net.inputs, point, strict=True):
        bracket = grid_bracket(net.grid.get(key, ()), x)
        if key != "mu":
            bracket = (min(bracket, key=abs),)
        axes.append(bracket)
    a, b, c = axes
    return [q for q in itertools.product(a, b, c) if q != point]
