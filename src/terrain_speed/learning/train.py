"""Training the six speed networks with JAX + Optax + Equinox (sections V-B-2, V-C-2/3, V-D).

Each network is one tanh hidden layer, trained full-batch with Adam on a cosine schedule.
Gaussian noise of `input_noise_std` (standardised feature units) is added to the inputs at
every step (section V-D), as it is at prediction time. The speed networks squash their output
into their speed range with a scaled sigmoid and learn with an asymmetric MSE: a squared error
on the unsafe side (over-prediction for flat and downhill, under-prediction for uphill) counts
`unsafe_error_weight` times. `uphill_max` (the climb's upper bound) and `flat_feasible`
(whether any tested speed keeps a turn within delta) go beyond the paper. The two classifiers,
traversability and flat_feasible, learn with binary cross-entropy.

Deterministic: one PRNG key per network from (seed, network name) drives the initial weights
and the noise, so the same labels and seed give bit-identical model files.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import math
import time
import zlib
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax

from terrain_speed.artifacts import ProblemError
from terrain_speed.data.labels import FLAT_SPEED_MIN_DELTA_M, read_json, write_json
from terrain_speed.data.sweep import StoreError, read_table, write_table
from terrain_speed.learning import speed_models as sm
from terrain_speed.vehicle.jackal import VehicleParams

FLAT_LABELS = "flat_labels.parquet"
RAMP_LABELS = "ramp_labels.parquet"
LABEL_FILES = (FLAT_LABELS, RAMP_LABELS, sm.LOOKAHEAD_FILE)
# Labels' Parquet metadata keys copied into every model file (provenance of the sweep behind them).
PROVENANCE_KEYS = ("source_provenance_hash", "vehicle_hash", "mujoco_version", "package_version")


class TrainingError(ProblemError):
    """Labels that cannot be trained on: each line is 'file: field: reason'."""


@dataclasses.dataclass(frozen=True)
class NetworkSpec:
    """What one network learns: its target, architecture and loss."""

    name: str
    target: str  # label column
    units: tuple[str, ...]  # of the raw inputs (sm.NETWORK_INPUTS order)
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


@dataclasses.dataclass(frozen=True)
class TrainSettings:
    """Training settings shared by the six networks (saved in every model file)."""

    seed: int = 0
    steps: int = 4000  # full-batch Adam steps per network
    learning_rate: float = 0.02  # peak of the cosine schedule
    final_lr_fraction: float = 0.05  # the schedule ends at this fraction of the peak
    # Gaussian input noise (section V-D), in standardised feature units (1 = one training std
    # of that feature): 0.1 blurs each input by a tenth of its spread, comparable to the gap
    # between neighbouring grid values of delta and the turn angle.
    input_noise_std: float = 0.1
    # The traversability classifier's noise: its data has an irregular boundary (single
    # traversable points among failures), and noise that blurs it costs cross-validated
    # accuracy; 0.02 was chosen by 5-fold CV on the seed labels (0.1 gave ~5% errors, 0.02 ~2-3%).
    traversability_noise_std: float = 0.02
    # flat_feasible's noise: as traversability's, a sharp boundary (chosen by 5-fold CV on the
    # seed labels at delta >= 0.25 m: 0.02 gave 1.7 % errors, 0.1 gave 2.2 %).
    feasibility_noise_std: float = 0.02
    # Asymmetric MSE: a squared error on the unsafe side (over-predicting a max speed,
    # under-predicting a min speed) counts this many times one on the safe side (section V-B-2).
    unsafe_error_weight: float = 10.0

    def __post_init__(self) -> None:
        if (
            self.steps < 1
            or self.learning_rate <= 0
            or min(self.input_noise_std, self.traversability_noise_std, self.feasibility_noise_std)
            < 0
        ):
            raise ValueError("steps >= 1, learning_rate > 0 and noise stds >= 0 are required")
        if self.unsafe_error_weight < 1:
            raise ValueError(f"unsafe_error_weight: {self.unsafe_error_weight} must be >= 1")

    def noise_std(self, name: str) -> float:
        """Returns the input noise of network `name`, standardised units."""
        if name == "traversability":
            return self.traversability_noise_std
        if name == "flat_feasible":
            return self.feasibility_noise_std
        return self.input_noise_std


@dataclasses.dataclass(frozen=True)
class Labels:
    """The label tables of one labels directory, with their checksums and provenance."""

    directory: Path
    flat: dict[str, np.ndarray]  # column -> (N,) values
    ramp: dict[str, np.ndarray]
    sha256: dict[str, str]  # file name -> sha256 of its bytes
    provenance: dict[str, dict[str, str]]  # file name -> PROVENANCE_KEYS found in its metadata


_FLAT_COLUMNS = ("turn_rad", "mu", "delta_m", "max_safe_speed_mps")
_RAMP_COLUMNS = (
    "length_m",
    "angle_rad",
    "mu",
    "traversable",
    "min_safe_speed_mps",
    "max_safe_speed_mps",
)


def load_labels(labels_dir: Path) -> Labels:
    """Reads and verifies flat_labels.parquet, ramp_labels.parquet and lookahead.json."""
    labels_dir = Path(labels_dir)
    problems: list[str] = []
    tables: dict[str, dict[str, np.ndarray]] = {}
    provenance: dict[str, dict[str, str]] = {}
    for file, columns in ((FLAT_LABELS, _FLAT_COLUMNS), (RAMP_LABELS, _RAMP_COLUMNS)):
        try:
            table, meta = read_table(labels_dir / file)
        except StoreError as err:
            problems.extend(err.problems)
            continue
        missing = [c for c in columns if c not in table.column_names]
        if missing:
            problems.append(f"{labels_dir / file}: columns: missing {missing}")
            continue
        if table.num_rows == 0:
            problems.append(f"{labels_dir / file}: (rows): the table is empty")
            continue
        tables[file] = {c: table.column(c).to_numpy(zero_copy_only=False) for c in columns}
        provenance[file] = {k: meta[k] for k in PROVENANCE_KEYS if k in meta}
    try:
        look = read_json(labels_dir / sm.LOOKAHEAD_FILE)
        provenance[sm.LOOKAHEAD_FILE] = {k: str(look[k]) for k in PROVENANCE_KEYS if k in look}
        sm.load_lookahead(labels_dir / sm.LOOKAHEAD_FILE)
    except StoreError as err:
        problems.extend(err.problems)
    except sm.ModelFileError as err:
        problems.extend(err.problems)
    if problems:
        raise TrainingError(problems)
    return Labels(
        directory=labels_dir,
        flat=tables[FLAT_LABELS],
        ramp=tables[RAMP_LABELS],
        sha256={f: sm.sha256_file(labels_dir / f) for f in LABEL_FILES},
        provenance=provenance,
    )


def flat_speed_rows(labels: Labels) -> np.ndarray:
    """Returns which flat label rows the flat speed network learns from (delta >=
    FLAT_SPEED_MIN_DELTA_M; below it nearly every bend is 0.0, and only flat_feasible learns)."""
    return labels.flat["delta_m"] >= FLAT_SPEED_MIN_DELTA_M - 1e-9


def network_data(name: str, labels: Labels) -> tuple[np.ndarray, np.ndarray]:
    """Returns a network's raw inputs (N, 3) in sm.NETWORK_INPUTS order and targets (N,)."""
    spec = SPECS[name]
    if name in ("flat", "flat_feasible"):
        t = labels.flat
        x = np.stack([t["mu"], t["turn_rad"], t["delta_m"]], axis=1)
        if name == "flat_feasible":  # 1: some tested speed was safe
            return x.astype(np.float64), (t["max_safe_speed_mps"] > 0.0).astype(np.float64)
        # A label of 0.0 (even the slowest speed failed) becomes the output floor: the closest
        # the network can get; evaluation still counts it against the measured 0.0, and
        # flat_feasible learns it.
        keep = flat_speed_rows(labels)
        y = np.clip(t["max_safe_speed_mps"][keep], *spec.output_range_mps)
        return x[keep].astype(np.float64), y.astype(np.float64)
    r = labels.ramp
    if name == "traversability":
        x = np.stack([r["length_m"], r["angle_rad"], r["mu"]], axis=1)
        return x.astype(np.float64), r["traversable"].astype(np.float64)
    sign = RAMP_SIGN[name]
    keep = (np.sign(r["angle_rad"]) == sign) & r["traversable"].astype(bool)
    keep &= np.isfinite(r[spec.target])
    x = np.stack([r["mu"][keep], r["angle_rad"][keep], r["length_m"][keep]], axis=1)
    return x.astype(np.float64), np.clip(r[spec.target][keep], *spec.output_range_mps).astype(
        np.float64
    )


def domain_of(name: str, x_raw: np.ndarray) -> dict[str, list[float]]:
    """Returns the trained box of a network's raw inputs ("angle_rad_abs" = |angle_rad|)."""
    out: dict[str, list[float]] = {}
    for i, key in enumerate(sm.NETWORK_INPUTS[name]):
        col = x_raw[:, i]
        if key == "angle_rad":
            col = np.abs(col)
            key = "angle_rad_abs"
        out[key] = [float(col.min()), float(col.max())]
    return out


def grid_of(name: str, x_raw: np.ndarray) -> dict[str, list[float]]:
    """Returns the label grid of a ramp network's raw inputs, as the network is queried
    (the bound networks take |angle_rad|), for the corner guard; flat and flat_feasible: none
    (their inputs are queried as they come)."""
    if name in ("flat", "flat_feasible"):
        return {}
    out: dict[str, list[float]] = {}
    for i, key in enumerate(sm.NETWORK_INPUTS[name]):
        col = x_raw[:, i]
        if key == "angle_rad" and name != "traversability":
            col = np.abs(col)
        out[key] = sorted({round(float(v), 10) for v in col})
    return out


# --- the JAX side -------------------------------------------------------------------------------


@cache
def _trainer(
    d: int, spec: NetworkSpec, settings: TrainSettings
) -> tuple[Callable[..., Any], Any, Callable[[jax.Array], Any]]:
    """Returns (jitted fit, static part of the model, init) for one network shape and loss."""
    lo, hi = sigmoid_range(spec)
    side = {"over": 1.0, "under": -1.0, "none": 0.0}[spec.unsafe_side]
    noise_std = settings.noise_std(spec.name)
    schedule = optax.cosine_decay_schedule(
        settings.learning_rate, settings.steps, alpha=settings.final_lr_fraction
    )
    opt = optax.adam(schedule)

    def init(key: jax.Array) -> Any:
        return eqx.nn.MLP(d, 1, spec.hidden, depth=1, activation=jnp.tanh, key=key)

    _, static = eqx.partition(init(jax.random.PRNGKey(0)), eqx.is_array)

    def loss_fn(params: Any, x: jax.Array, y: jax.Array, w: jax.Array, key: jax.Array) -> jax.Array:
        model = eqx.combine(params, static)
        x_noisy = x + noise_std * jax.random.normal(key, x.shape)  # section V-D
        z = jax.vmap(model)(x_noisy)[:, 0]  # (N,)
        if spec.output == "probability":
            per_row = optax.sigmoid_binary_cross_entropy(z, y)
        else:
            err = lo + (hi - lo) * jax.nn.sigmoid(z) - y
            per_row = jnp.where(side * err > 0, settings.unsafe_error_weight, 1.0) * err**2
        return jnp.sum(w * per_row) / jnp.sum(w)

    @jax.jit
    def fit(
        params: Any, x: jax.Array, y: jax.Array, w: jax.Array, key: jax.Array
    ) -> tuple[Any, jax.Array]:
        def step(carry: tuple[Any, Any], k: jax.Array) -> tuple[tuple[Any, Any], jax.Array]:
            p, state = carry
            loss, grads = jax.value_and_grad(loss_fn)(p, x, y, w, k)
            updates, state = opt.update(grads, state, p)
            return (optax.apply_updates(p, updates), state), loss

        keys = jax.random.split(key, settings.steps)
        (params, _), losses = jax.lax.scan(step, (params, opt.init(params)), keys)
        return params, losses[-1]

    return fit, static, init


def fit_network(
    name: str,
    x_feat_norm: np.ndarray,
    y: np.ndarray,
    settings: TrainSettings,
    weight: np.ndarray | None = None,
    fold: int = 0,
) -> tuple[dict[str, np.ndarray], float]:
    """Trains one network on standardised features; returns (weights w1 b1 w2 b2, final loss).

    `weight` (N,) of 0/1 masks rows out (cross-validation keeps one compiled shape); `fold`
    derives a distinct but reproducible key per fold.
    """
    spec = SPECS[name]
    fit, _, init = _trainer(x_feat_norm.shape[1], spec, settings)
    key = jax.random.fold_in(
        jax.random.PRNGKey(settings.seed), zlib.crc32(name.encode()) & 0x7FFFFFFF
    )
    key = jax.random.fold_in(key, fold)
    init_key, noise_key = jax.random.split(key)
    params, _ = eqx.partition(init(init_key), eqx.is_array)
    w = np.ones(len(y)) if weight is None else weight
    params, loss = fit(
        params,
        jnp.asarray(x_feat_norm, jnp.float32),
        jnp.asarray(y, jnp.float32),
        jnp.asarray(w, jnp.float32),
        noise_key,
    )
    first, second = params.layers
    weights = {
        "w1": np.asarray(first.weight, np.float32),
        "b1": np.asarray(first.bias, np.float32),
        "w2": np.asarray(second.weight, np.float32),
        "b2": np.asarray(second.bias, np.float32),
    }
    return weights, float(loss)


# --- from labels to model files ---------------------------------------------------------------


def normalisation(x_feat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns the mean and std of features (a constant feature gets std 1)."""
    mean = x_feat.mean(axis=0)
    std = x_feat.std(axis=0)
    return mean, np.where(std > 1e-12, std, 1.0)


def _versions() -> dict[str, str]:
    out = {}
    for pkg in ("jax", "optax", "equinox", "numpy", "terrain-speed"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = ""
    return out


def model_metadata(
    name: str,
    x_raw: np.ndarray,
    mean: np.ndarray,
    std: np.ndarray,
    settings: TrainSettings,
    labels: Labels,
) -> dict[str, Any]:
    """Returns everything a model file records about how its network was made (no metrics yet)."""
    spec = SPECS[name]
    return {
        "description": spec.description,
        "inputs": list(sm.NETWORK_INPUTS[name]),
        "units": list(spec.units),
        "transforms": list(sm.NETWORK_TRANSFORMS[name]),
        "target": spec.target,
        "normalisation": {
            "kind": "standard score of the transformed features: (f - mean) / std",
            "mean": [float(v) for v in mean],
            "std": [float(v) for v in std],
        },
        "architecture": {
            "kind": "mlp",
            "hidden_layers": 1,
            "hidden": spec.hidden,
            "activation": "tanh",
            "output": spec.output,
            "output_range": list(spec.output_range_mps),
            "sigmoid_range": list(sigmoid_range(spec)),
            "output_activation": "sigmoid"
            if spec.output == "probability"
            else "clip(lo + (hi - lo) * sigmoid, output_range) with (lo, hi) = sigmoid_range",
        },
        "input_noise_std": settings.noise_std(name),
        "input_noise_units": "standardised feature units (section V-D)",
        "loss": {
            "kind": "binary_cross_entropy" if spec.output == "probability" else "asymmetric_mse",
            "unsafe_side": spec.unsafe_side,
            "unsafe_error_weight": settings.unsafe_error_weight if spec.output == "speed" else 1.0,
        },
        "training": {
            **dataclasses.asdict(settings),
            "optimiser": "adam",
            "schedule": "cosine decay",
            "batch": "full",
            "rows": int(len(x_raw)),
            "versions": _versions(),
        },
        "domain": domain_of(name, x_raw),
        "grid": grid_of(name, x_raw),
        "labels_sha256": dict(labels.sha256),
        "labels_provenance": {f: dict(p) for f, p in labels.provenance.items()},
        "vehicle_hash": VehicleParams().hash(),
    }


def training_metrics(
    net: sm.Network, x_raw: np.ndarray, y: np.ndarray, loss: float, seed: int
) -> dict[str, Any]:
    """Returns fit metrics on the training rows (point and K=10, 2-sigma adjusted predictions)."""
    out: dict[str, Any] = {"final_loss": round(loss, 6), "rows": int(len(y))}
    point = net.point(x_raw)
    if net.output == "probability":
        pred = point >= 0.5
        truth = y >= 0.5
        out |= {
            "false_positives": int(np.sum(pred & ~truth)),
            "false_negatives": int(np.sum(~pred & truth)),
        }
        return out
    side = -1.0 if SPECS[net.name].unsafe_side == "over" else 1.0
    settings = sm.UncertaintySettings()
    adjusted, _, _ = sm.predict_adjusted(
        net, x_raw, settings.samples, settings.std_multiple, side, np.random.default_rng(seed)
    )
    tol = 1e-9
    unsafe_point = point > y + tol if side < 0 else point < y - tol
    unsafe_adj = adjusted > y + tol if side < 0 else adjusted < y - tol
    out |= {
        "mae_mps": round(float(np.mean(np.abs(point - y))), 4),
        "unsafe_share_raw": round(float(np.mean(unsafe_point)), 4),
        "unsafe_share_adjusted": round(float(np.mean(unsafe_adj)), 4),
    }
    return out


@dataclasses.dataclass(frozen=True)
class TrainedNetwork:
    """One trained network and what it took."""

    name: str
    network: sm.Network
    weights: dict[str, np.ndarray]
    metadata: dict[str, Any]
    wall_s: float


def fit_rows(
    name: str,
    x_raw: np.ndarray,
    y: np.ndarray,
    settings: TrainSettings,
    labels: Labels,
    mask: np.ndarray | None = None,
    fold: int = 0,
) -> tuple[sm.Network, dict[str, np.ndarray], dict[str, Any], float]:
    """Trains one network on the rows of `mask` (None: all); returns (net, weights, meta, loss).

    Normalisation and the trained box come from the masked rows only; the other rows stay in
    the arrays as zero-weight padding, so every fold of a cross-validation shares one compile.
    """
    keep = np.ones(len(y), bool) if mask is None else mask.astype(bool)
    x_feat = sm.feature_matrix(sm.NETWORK_TRANSFORMS[name], x_raw)
    mean, std = normalisation(x_feat[keep])
    weights, loss = fit_network(
        name, (x_feat - mean) / std, y, settings, keep.astype(np.float64), fold
    )
    meta = model_metadata(name, x_raw[keep], mean, std, settings, labels)
    meta = {**meta, "name": name, "format_version": sm.FORMAT_VERSION}
    where = Path(f"({name}, in memory)")
    net = sm.network_from_parts(
        name, meta, {k: v.astype(np.float64) for k, v in weights.items()}, where, where
    )
    return net, weights, meta, loss


def train_network(name: str, labels: Labels, settings: TrainSettings) -> TrainedNetwork:
    """Trains one network on its labels and returns it with its metadata (not yet written)."""
    t0 = time.perf_counter()
    x_raw, y = network_data(name, labels)
    if len(y) < 2:
        raise TrainingError(f"{labels.directory}: {name}: only {len(y)} usable label row(s)")
    net, weights, meta, loss = fit_rows(name, x_raw, y, settings, labels)
    meta["metrics"] = training_metrics(net, x_raw, y, loss, settings.seed)
    return TrainedNetwork(name, net, weights, meta, time.perf_counter() - t0)


def train_all(
    labels_dir: Path, models_dir: Path, settings: TrainSettings | None = None
) -> dict[str, TrainedNetwork]:
    """Trains the six networks on a labels directory and writes the model set to `models_dir`."""
    settings = settings or TrainSettings()
    labels = load_labels(labels_dir)
    trained = {name: train_network(name, labels, settings) for name in sm.NETWORK_NAMES}
    models_dir = Path(models_dir)
    models_dir.mkdir(parents=True, exist_ok=True)
    src = labels.directory / sm.LOOKAHEAD_FILE
    if src.resolve() != (models_dir / sm.LOOKAHEAD_FILE).resolve():
        sm.write_atomic(models_dir / sm.LOOKAHEAD_FILE, src.read_bytes())
    for t in trained.values():
        sm.save_network(models_dir, t.name, t.weights, t.metadata)
    return trained


# --- synthetic labels (tests and benchmarks only; shapes, not physics) ------------------------


def write_synthetic_labels(out_dir: Path, seed: int = 0) -> Path:
    """Writes plausible seed-grid labels: speed falls with turn and low mu, rises with delta."""
    rng = np.random.default_rng(seed)
    flat_rows = []
    for turn_deg in range(0, 166, 15):
        turn = math.radians(turn_deg)
        for mu in (1.0, 0.5, 0.09, 0.05, 0.009):
            for delta in (0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0):
                grip = math.sqrt(mu)
                v = 0.2 + 1.8 * math.exp(-2.0 * turn * (1.05 - grip) / (0.5 + delta / 2))
                v = math.floor((v + rng.uniform(-0.1, 0.1)) / 0.2 + 1e-9) * 0.2
                v = round(min(max(v, 0.2), 2.0), 1)
                if delta < 0.4 and turn_deg >= 60:
                    v = 0.0  # pure pursuit's corner cut alone exceeds delta: no speed is safe
                flat_rows.append(
                    {
                        "turn_rad": turn,
                        "mu": mu,
                        "delta_m": delta,
                        "max_safe_speed_mps": v,
                        "n_speeds": 10,
                    }
                )
    ramp_rows = []
    for length in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0):
        for angle in (0.4, 0.5, 0.55, 0.6, -0.4, -0.5, -0.55, -0.6):
            for mu in (0.09, 0.5, 1.0):
                a = abs(angle)
                if angle > 0:
                    ok = mu > math.tan(a) * 0.9 - 0.04 * length
                    lo = min(0.1 + 0.25 * length * math.tan(a) / mu, 2.0)
                    hi = 2.0
                else:
                    ok = not (mu < 0.1 and length > 1.5)
                    lo = 0.1
                    hi = max(0.1, 2.0 - 1.5 * math.tan(a) * (1.1 - mu) - 0.1 * length)
                lo, hi = (
                    round(math.ceil(lo / 0.1 - 1e-9) * 0.1, 1),
                    round(math.floor(hi / 0.1 + 1e-9) * 0.1, 1),
                )
                ramp_rows.append(
                    {
                        "length_m": length, "angle_rad": angle, "mu": mu, "traversable": ok,
                        "min_safe_speed_mps": lo if ok else math.nan,
                        "max_safe_speed_mps": hi if ok else math.nan, "n_speeds": 20,
                    }
                )  # fmt: skip
    import pyarrow as pa

    out_dir = Path(out_dir)
    meta = {
        "source": "synthetic",
        "source_provenance_hash": f"synthetic-{seed}",
        "vehicle_hash": VehicleParams().hash(),
    }
    write_table(out_dir / FLAT_LABELS, pa.Table.from_pylist(flat_rows), meta)
    write_table(out_dir / RAMP_LABELS, pa.Table.from_pylist(ramp_rows), meta)
    bins = [(0.2, None, 2.5), (0.04, 0.2, 5.0), (0.009, 0.04, 10.0), (0.0, 0.009, 15.0)]
    write_json(
        out_dir / sm.LOOKAHEAD_FILE,
        {
            "rule": "synthetic: the paper's Table I",
            "bins": [
                {"mu_min": lo, "mu_max": hi, "lookahead_m": d, "paper_lookahead_m": d}
                for lo, hi, d in bins
            ],
            "stopping": [[1.0, 1.0], [0.009, 20.0]],
            **meta,
        },
    )
    return out_dir
