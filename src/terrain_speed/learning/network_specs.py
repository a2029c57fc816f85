"""What each of the six networks learns: its target column, architecture, output range and
the side of its loss where an error is unsafe."""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class NetworkSpec:
    """What one network learns: its target, architecture and loss."""

    name: str
    target: str  # label column
    units: tuple[str, ...]  # of the raw inputs (model_files.NETWORK_INPUTS order)
    hidden: int  # neurons in the one hidden layer
    output: str  # "speed" (scaled sigmoid, clipped to output_range_mps) or "probability"
    output_range_mps: tuple[float, float]
    unsafe_side: str  # "over", "under" (asymmetric MSE) or "none" (BCE)
    description: str


SPECS: dict[str, NetworkSpec] = {
    "flat": NetworkSpec(
        "flat", "max_safe_speed_mps", ("1", "rad", "m"), 10, "speed", (0.2, 2.0), "over",
        "max safe speed through a turn on flat ground (section V-B-2)",
    ),
    # 24 hidden units (the paper's 5 fitted its 0.4-0.6 rad grid): over the seed grid's
    # 0.1-0.9 rad, 0.5-4.5 m, mu 0.05-1 box 5 units misjudged 4.4 % of the training ramps,
    # 24 units 0.2 % (5-fold CV: 5.0 % vs 4.1 %; before the 0.2 and 0.3 m lengths; docs/models.md).
    # Beyond the paper: whether any tested speed gets through the turn within delta. Pure
    # pursuit cuts a 90 degree corner by ~0.43 m even at 0.2 m/s, so 102 of the 756 flat
    # labels are 0.0 (turns of 45-150 deg at delta 0.25-0.4 m); the flat network, whose
    # output floor is the slowest speed, cannot say "none" (docs/models.md). 24 units, as
    # traversability, chosen on the 756 rows at delta >= 0.25 m: 5-fold CV 1.7 % (10 units
    # 2.1 %; noise 0.1 instead of 0.02: 2.2 %); on all 1 092 rows (delta from 0.05 m) 2.6 %.
    "flat_feasible": NetworkSpec(
        "flat_feasible", "feasible", ("1", "rad", "m"), 24, "probability", (0.0, 1.0), "none",
        "probability that some tested speed keeps the turn within delta (beyond the paper)",
    ),
    "traversability": NetworkSpec(
        "traversability", "traversable", ("m", "rad", "1"), 24, "probability", (0.0, 1.0), "none",
        "probability the ramp can be crossed at some tested speed (section V-C-2)",
    ),
    "downhill": NetworkSpec(
        "downhill", "max_safe_speed_mps", ("1", "rad", "m"), 10, "speed", (0.1, 2.0), "over",
        "max safe speed down a traversable ramp (section V-C-3)",
    ),
    "uphill": NetworkSpec(
        "uphill", "min_safe_speed_mps", ("1", "rad", "m"), 10, "speed", (0.1, 2.0), "under",
        "min safe speed up a traversable ramp (section V-C-3)",
    ),
    # Beyond the paper: steep climbs flip above a speed too (1 m at +0.6 rad, mu = 1: safe
    # 0.1-1.6 m/s), so the climb gets an upper bound like the descent's.
    "uphill_max": NetworkSpec(
        "uphill_max", "max_safe_speed_mps", ("1", "rad", "m"), 10, "speed", (0.1, 2.0), "over",
        "max safe speed up a traversable ramp (beyond the paper: steep climbs flip when fast)",
    ),
}  # fmt: skip


# Which ramp rows a ramp-bound network learns from: descents (-1) or climbs (+1).
RAMP_SIGN = {"downhill": -1.0, "uphill": 1.0, "uphill_max": 1.0}

# The scaled sigmoid of a speed network reaches this far beyond its clip range, so a label at
# the slowest (or fastest) tested speed is reachable rather than only approached.
SIGMOID_HEADROOM_MPS = 0.1


def sigmoid_range(spec: NetworkSpec) -> tuple[float, float]:
    """Returns the span of a network's scaled sigmoid (probability: 0..1)."""
    if spec.output == "probability":
        return (0.0, 1.0)
    lo, hi = spec.output_range_mps
    return (lo - SIGMOID_HEADROOM_MPS, hi + SIGMOID_HEADROOM_MPS)
