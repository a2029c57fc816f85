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

The label files and each network's rows are `training_data`'s, what each network learns is
`network_specs`'; this module is the JAX side and the writing of the model set.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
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

from terrain_speed.artifacts import sha256_file, write_atomic
from terrain_speed.data.labels import ARC_LABELS, CRAWL_LABELS, DESCENT_BAND_LABELS
from terrain_speed.data.store import read_table
from terrain_speed.learning.arc_table import ARC_FILE, CRAWL_FILE, ArcTable
from terrain_speed.learning.descent_bands import DescentBands
from terrain_speed.learning.model_files import (
    FORMAT_VERSION,
    LOOKAHEAD_FILE,
    NETWORK_INPUTS,
    NETWORK_NAMES,
    NETWORK_TRANSFORMS,
    network_from_parts,
    save_network,
)
from terrain_speed.learning.network import Network, feature_matrix, predict_adjusted
from terrain_speed.learning.network_specs import SPECS, NetworkSpec, sigmoid_range
from terrain_speed.learning.speed_models import UncertaintySettings
from terrain_speed.learning.training_data import (
    Labels,
    TrainingError,
    domain_of,
    grid_of,
    load_labels,
    network_data,
)
from terrain_speed.vehicle.jackal import VehicleParams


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
        "inputs": list(NETWORK_INPUTS[name]),
        "units": list(spec.units),
        "transforms": list(NETWORK_TRANSFORMS[name]),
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
    net: Network, x_raw: np.ndarray, y: np.ndarray, loss: float, seed: int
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
    settings = UncertaintySettings()
    adjusted, _, _ = predict_adjusted(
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
    network: Network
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
) -> tuple[Network, dict[str, np.ndarray], dict[str, Any], float]:
    """Trains one network on the rows of `mask` (None: all); returns (net, weights, meta, loss).

    Normalisation and the trained box come from the masked rows only; the other rows stay in
    the arrays as zero-weight padding, so every fold of a cross-validation shares one compile.
    """
    keep = np.ones(len(y), bool) if mask is None else mask.astype(bool)
    x_feat = feature_matrix(NETWORK_TRANSFORMS[name], x_raw)
    mean, std = normalisation(x_feat[keep])
    weights, loss = fit_network(
        name, (x_feat - mean) / std, y, settings, keep.astype(np.float64), fold
    )
    meta = model_metadata(name, x_raw[keep], mean, std, settings, labels)
    meta = {**meta, "name": name, "format_version": FORMAT_VERSION}
    where = Path(f"({name}, in memory)")
    net = network_from_parts(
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
    trained = {name: train_network(name, labels, settings) for name in NETWORK_NAMES}
    models_dir = Path(models_dir)
    models_dir.mkdir(parents=True, exist_ok=True)
    src = labels.directory / LOOKAHEAD_FILE
    if src.resolve() != (models_dir / LOOKAHEAD_FILE).resolve():
        write_atomic(models_dir / LOOKAHEAD_FILE, src.read_bytes())
    for t in trained.values():
        save_network(models_dir, t.name, t.weights, t.metadata)
    write_tables(labels.directory, models_dir)
    return trained


def _table_metadata(meta: dict[str, Any], path: Path) -> dict[str, Any]:
    """Returns the provenance a table file carries from its label file (`meta` its metadata)."""
    keep = ("source_provenance_hash", "source_sha256", "vehicle_hash", "mujoco_version")
    return {**{k: meta[k] for k in keep if k in meta}, "labels_sha256": sha256_file(path)}


def write_descent_bands(labels_dir: Path, models_dir: Path) -> Path | None:
    """Writes the descent fast-band table of `labels_dir`'s descent band labels into
    `models_dir` (None: the labels have none, and a descent the network refuses stays
    refused)."""
    path = Path(labels_dir) / DESCENT_BAND_LABELS
    if not path.exists():
        return None
    table, meta = read_table(path)
    if table.num_rows == 0:  # a ramp grid without descents
        return None
    keep = ("kind", "source_provenance_hash", "vehicle_hash", "mujoco_version")
    sources = [{k: src[k] for k in keep if k in src} for src in json.loads(meta["sources"])]
    metadata = {"sources": sources, "labels_sha256": sha256_file(path)}
    return DescentBands.from_labels(table, metadata).save(models_dir)


def write_arc_table(
    labels_dir: Path, models_dir: Path, labels_file: str = ARC_LABELS, file: str = ARC_FILE
) -> Path | None:
    """Writes the arc-speed table of `labels_dir`'s arc labels into `models_dir` (None: the
    labels have no arc trials, and the model set takes bends as sharp corners); with
    CRAWL_LABELS and CRAWL_FILE, the crawl table (None: turns the flat network cannot vouch
    for below its trained mu stay refused)."""
    path = Path(labels_dir) / labels_file
    if not path.exists():
        return None
    table, meta = read_table(path)
    return ArcTable.from_labels(table, _table_metadata(meta, path)).save(models_dir, file)


def write_tables(labels_dir: Path, models_dir: Path) -> list[Path]:
    """Writes the model set's tables of trial labels (no training): arc speeds, crawl
    speeds, descent fast bands; returns those the labels had."""
    written = (
        write_arc_table(labels_dir, models_dir),
        write_arc_table(labels_dir, models_dir, CRAWL_LABELS, CRAWL_FILE),
        write_descent_bands(labels_dir, models_dir),
    )
    return [p for p in written if p is not None]
