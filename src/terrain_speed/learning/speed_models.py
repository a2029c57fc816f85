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

This module is numpy only: it never imports JAX (a robot loads weights and runs in
microseconds). `train` writes the files with `save_network`; `LearnedSpeedModels` reads them.
"""

from __future__ import annotations

import bisect
import dataclasses
import hashlib
import io
import itertools
import json
import math
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.artifacts import ProblemError, sha256_file, write_atomic
from terrain_speed.control.speed_interface import SpeedPrediction, SpeedPredictions

# 2: the model set gained `uphill_max` (version 1 sets have four networks; retrain them).
# 3: the model set gained `flat_feasible` (version 2 sets have five networks).
FORMAT_VERSION = 3
NETWORK_NAMES = ("flat", "traversability", "downhill", "uphill", "uphill_max", "flat_feasible")
# The inputs each network must take, in order (a model file with others is rejected).
NETWORK_INPUTS: dict[str, tuple[str, ...]] = {
    "flat": ("mu", "turn_rad", "delta_m"),
    "traversability": ("length_m", "angle_rad", "mu"),
    "downhill": ("mu", "angle_rad", "length_m"),
    "uphill": ("mu", "angle_rad", "length_m"),
    "uphill_max": ("mu", "angle_rad", "length_m"),
    "flat_feasible": ("mu", "turn_rad", "delta_m"),
}
# Feature transforms per input (mu in log space: it spans two decades); the fast path needs them.
NETWORK_TRANSFORMS: dict[str, tuple[str, ...]] = {
    "flat": ("log10", "identity", "log10"),
    "traversability": ("identity", "identity", "log10"),
    "downhill": ("log10", "abs", "identity"),
    "uphill": ("log10", "abs", "identity"),
    "uphill_max": ("log10", "abs", "identity"),
    "flat_feasible": ("log10", "identity", "log10"),
}
# The trained box each network must record (raw units; "angle_rad_abs" is |angle_rad|).
NETWORK_DOMAIN_KEYS: dict[str, tuple[str, ...]] = {
    "flat": ("mu", "turn_rad", "delta_m"),
    "traversability": ("length_m", "angle_rad_abs", "mu"),
    "downhill": ("mu", "angle_rad_abs", "length_m"),
    "uphill": ("mu", "angle_rad_abs", "length_m"),
    "uphill_max": ("mu", "angle_rad_abs", "length_m"),
    "flat_feasible": ("mu", "turn_rad", "delta_m"),
}
OUTPUTS = ("speed", "probability")
WEIGHT_NAMES = ("w1", "b1", "w2", "b2")
LOOKAHEAD_FILE = "lookahead.json"
DEFAULT_MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
# Relative slack on the trained box: grid values pass through JSON and float32 round trips.
_DOMAIN_TOL = 1e-6


class ModelFileError(ProblemError):
    """A model file that is missing, corrupt or mismatched: lines are 'file: what is wrong'."""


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


# --- files ---------------------------------------------------------------------------------


def _metadata_digest(meta: Mapping[str, Any]) -> str:
    body = {k: v for k, v in meta.items() if k != "metadata_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def _npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """Returns an .npz archive with a fixed timestamp, so equal weights give equal bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for name in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.ascontiguousarray(arrays[name]))
            zf.writestr(
                zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0)), member.getvalue()
            )
    return buf.getvalue()


def save_network(
    models_dir: Path, name: str, weights: Mapping[str, np.ndarray], meta: dict[str, Any]
) -> None:
    """Writes `<name>.npz` and its `<name>.json` sidecar (with both checksums), atomically."""
    data = _npz_bytes({k: np.asarray(weights[k]) for k in WEIGHT_NAMES})
    meta = {**meta, "name": name, "format_version": FORMAT_VERSION, "weights_file": f"{name}.npz"}
    meta["npz_sha256"] = hashlib.sha256(data).hexdigest()
    meta["metadata_sha256"] = _metadata_digest(meta)
    # Weights first: a crash between the two leaves a sidecar whose checksum no longer matches.
    write_atomic(Path(models_dir) / f"{name}.npz", data)
    write_atomic(
        Path(models_dir) / f"{name}.json",
        (json.dumps(meta, indent=2, sort_keys=True) + "\n").encode(),
    )


def _require(
    meta: Mapping[str, Any],
    key: str,
    kind: type | tuple[type, ...],
    where: str,
    problems: list[str],
) -> Any:
    if key not in meta:
        problems.append(f"{where}: {key}: missing")
        return None
    if not isinstance(meta[key], kind):
        problems.append(f"{where}: {key}: expected {kind}, got {type(meta[key]).__name__}")
        return None
    return meta[key]


def _read_metadata(path: Path) -> dict[str, Any]:
    if not path.exists():
        raise ModelFileError(f"{path}: (file): no such file")
    try:
        meta = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ModelFileError(f"{path}: (file): not valid JSON (truncated?): {err}") from None
    if not isinstance(meta, dict):
        raise ModelFileError(f"{path}: (file): expected a JSON object")
    if meta.get("metadata_sha256") != _metadata_digest(meta):
        raise ModelFileError(
            f"{path}: metadata_sha256: checksum mismatch; the file was edited or is corrupt"
        )
    return meta


@dataclasses.dataclass(frozen=True)
class Network:
    """One trained network: weights, feature transforms, normalisation, noise and output range."""

    name: str
    inputs: tuple[str, ...]
    transforms: tuple[str, ...]
    mean: np.ndarray  # (d,) feature mean (after transforms)
    std: np.ndarray  # (d,) feature std
    w1: np.ndarray  # (h, d)
    b1: np.ndarray  # (h,)
    w2: np.ndarray  # (h,)
    b2: float
    output: str  # "speed" or "probability"
    output_lo: float  # a "speed" prediction is clipped to [output_lo, output_hi], m/s
    output_hi: float  # (probability: 0 and 1)
    sigmoid_lo: float  # the scaled sigmoid spans [sigmoid_lo, sigmoid_hi], a little wider than
    sigmoid_hi: float  # the clip range so that labels at its ends are reachable (probability: 0, 1)
    noise_std: float  # Gaussian input noise, standardised units (section V-D)
    domain: dict[str, tuple[float, float]]  # trained box, raw units ("angle_rad_abs": |angle|)
    metadata: dict[str, Any]
    # The label grid per input, as the network is queried (ramp bounds: |angle|); empty for
    # files written before it was recorded (no corner guard then, see `LearnedSpeedModels`).
    grid: dict[str, tuple[float, ...]] = dataclasses.field(default_factory=dict)

    def features(self, raw: np.ndarray) -> np.ndarray:
        """Returns the transformed features of raw inputs (..., d)."""
        return feature_matrix(self.transforms, raw)

    def outputs(self, x_norm: np.ndarray) -> np.ndarray:
        """Returns the network outputs for standardised features (..., d) -> (...)."""
        hidden = np.tanh(x_norm @ self.w1.T + self.b1)
        z = hidden @ self.w2 + self.b2
        sig = 1.0 / (1.0 + np.exp(-z))
        return self.sigmoid_lo + (self.sigmoid_hi - self.sigmoid_lo) * sig

    def point(self, raw: np.ndarray) -> np.ndarray:
        """Returns the noiseless outputs for raw inputs (N, d) -> (N,), clipped to the range."""
        out = self.outputs((self.features(raw) - self.mean) / self.std)
        return np.clip(out, self.output_lo, self.output_hi)

    def samples(self, raw: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
        """Returns K noisy outputs per raw input (N, d) -> (N, K), section V-D (not clipped)."""
        xn = (self.features(raw) - self.mean) / self.std  # (N, d)
        eps = rng.standard_normal((xn.shape[0], k, xn.shape[1]))  # (N, K, d)
        return self.outputs(xn[:, None, :] + self.noise_std * eps)


def feature_matrix(transforms: tuple[str, ...], raw: np.ndarray) -> np.ndarray:
    """Returns the transformed features of raw inputs (..., d) (log10 for mu, |.| for angles)."""
    out = np.array(raw, dtype=np.float64)
    for i, t in enumerate(transforms):
        if t == "log10":
            out[..., i] = np.log10(out[..., i])
        elif t == "abs":
            out[..., i] = np.abs(out[..., i])
    return out


def _network_from_files(models_dir: Path, name: str) -> Network:
    """Loads and checks `<name>.json` and `<name>.npz`."""
    json_path = Path(models_dir) / f"{name}.json"
    meta = _read_metadata(json_path)
    npz_sha = meta.get("npz_sha256")
    if not isinstance(npz_sha, str):
        raise ModelFileError(f"{json_path}: npz_sha256: missing")
    npz_path = Path(models_dir) / f"{name}.npz"
    if not npz_path.exists():
        raise ModelFileError(f"{npz_path}: (file): no such file")
    data = npz_path.read_bytes()
    if hashlib.sha256(data).hexdigest() != npz_sha:
        raise ModelFileError(
            f"{npz_path}: (file): checksum mismatch with {json_path.name}; "
            "corrupt or from another training run"
        )
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            arrays = {k: np.asarray(z[k], dtype=np.float64) for k in WEIGHT_NAMES if k in z}
    except (KeyError, ValueError, OSError, zipfile.BadZipFile) as err:
        raise ModelFileError(f"{npz_path}: (file): unreadable weights: {err}") from None
    return network_from_parts(name, meta, arrays, json_path, npz_path)


def network_from_parts(
    name: str,
    meta: dict[str, Any],
    arrays: Mapping[str, np.ndarray],
    json_path: Path,
    npz_path: Path,
) -> Network:
    """Returns the network of metadata + weights after checking they fit each other and `name`."""
    where = str(json_path)
    problems: list[str] = []
    version = _require(meta, "format_version", int, where, problems)
    if version is not None and version != FORMAT_VERSION:
        problems.append(f"{where}: format_version: {version}, this code reads {FORMAT_VERSION}")
    if meta.get("name") != name:
        problems.append(f"{where}: name: {meta.get('name')!r}, expected {name!r}")
    inputs = _require(meta, "inputs", list, where, problems)
    if inputs is not None and tuple(inputs) != NETWORK_INPUTS[name]:
        problems.append(f"{where}: inputs: {inputs}, expected {list(NETWORK_INPUTS[name])}")
    transforms = _require(meta, "transforms", list, where, problems)
    if transforms is not None and tuple(transforms) != NETWORK_TRANSFORMS[name]:
        problems.append(
            f"{where}: transforms: {transforms}, expected {list(NETWORK_TRANSFORMS[name])}"
        )
    norm = _require(meta, "normalisation", dict, where, problems) or {}
    arch = _require(meta, "architecture", dict, where, problems) or {}
    output = arch.get("output")
    if output not in OUTPUTS:
        problems.append(f"{where}: architecture.output: {output!r}, expected one of {OUTPUTS}")
    if arch.get("activation") != "tanh":
        problems.append(
            f"{where}: architecture.activation: {arch.get('activation')!r}, this code runs 'tanh'"
        )
    noise = _require(meta, "input_noise_std", (int, float), where, problems)
    domain_raw = _require(meta, "domain", dict, where, problems) or {}
    if problems:
        raise ModelFileError(problems)

    d, h = len(NETWORK_INPUTS[name]), arch.get("hidden")
    shapes = {"w1": (h, d), "b1": (h,), "w2": (1, h), "b2": (1,)}
    for k, shape in shapes.items():
        if k not in arrays:
            problems.append(f"{npz_path}: {k}: missing")
        elif arrays[k].shape != shape:
            problems.append(f"{npz_path}: {k}: shape {arrays[k].shape}, architecture says {shape}")
        elif not np.all(np.isfinite(arrays[k])):
            problems.append(f"{npz_path}: {k}: non-finite weights")
    mean = np.asarray(norm.get("mean", []), dtype=np.float64)
    std = np.asarray(norm.get("std", []), dtype=np.float64)
    if mean.shape != (d,) or std.shape != (d,) or not np.all(std > 0):
        problems.append(f"{where}: normalisation: need {d} means and {d} positive stds")
    domain: dict[str, tuple[float, float]] = {}
    for key, box in domain_raw.items():
        if not (isinstance(box, list) and len(box) == 2 and box[0] <= box[1]):
            problems.append(f"{where}: domain.{key}: expected [min, max]")
        else:
            domain[key] = (float(box[0]), float(box[1]))
    for key in NETWORK_DOMAIN_KEYS[name]:
        if key not in domain:
            problems.append(f"{where}: domain.{key}: missing")
    lo, hi = arch.get("output_range", [0.0, 1.0]) if output == "speed" else (0.0, 1.0)
    sig_lo, sig_hi = arch.get("sigmoid_range", [lo, hi]) if output == "speed" else (0.0, 1.0)
    if not (float(sig_lo) <= float(lo) < float(hi) <= float(sig_hi)):
        problems.append(
            f"{where}: architecture: output_range [{lo}, {hi}] must be non-empty and within "
            f"sigmoid_range [{sig_lo}, {sig_hi}]"
        )
    grid: dict[str, tuple[float, ...]] = {}
    grid_raw = meta.get("grid", {})
    if not isinstance(grid_raw, dict):
        problems.append(f"{where}: grid: expected a mapping of input to grid values")
        grid_raw = {}
    for key, values in grid_raw.items():
        if not (isinstance(values, list) and values and all(_is_number(v) for v in values)):
            problems.append(f"{where}: grid.{key}: expected a non-empty list of numbers")
        else:
            grid[key] = tuple(sorted(float(v) for v in values))
    if problems:
        raise ModelFileError(problems)
    assert inputs is not None and transforms is not None and noise is not None
    return Network(
        name=name,
        inputs=tuple(inputs),
        transforms=tuple(transforms),
        mean=mean,
        std=std,
        w1=arrays["w1"],
        b1=arrays["b1"],
        w2=arrays["w2"][0],
        b2=float(arrays["b2"][0]),
        output=str(output),
        output_lo=float(lo),
        output_hi=float(hi),
        sigmoid_lo=float(sig_lo),
        sigmoid_hi=float(sig_hi),
        noise_std=float(noise),
        domain=domain,
        metadata=meta,
        grid=grid,
    )


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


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


@dataclasses.dataclass(frozen=True)
class LookaheadTable:
    """The reaction distance by mu bin (Table I, from measured stopping distances)."""

    mu_min: tuple[float, ...]  # bins sorted by mu_min, descending
    mu_max: tuple[float, ...]  # math.inf for the open top bin
    lookahead_m: tuple[float, ...]
    rule: str
    # The measured stopping distances behind the table: (mu, distance) ascending in mu, from
    # `stop_speed_mps` (the "stopping" list and "speed_mps" of lookahead.json).
    stopping: tuple[tuple[float, float], ...] = ()
    stop_speed_mps: float = 2.0

    def lookahead_m_at(self, mu: float) -> float:
        """Returns the look-ahead of the bin holding `mu` (outside every bin: the nearest end)."""
        for lo, d in zip(self.mu_min, self.lookahead_m, strict=True):
            if mu >= lo:
                return d
        return self.lookahead_m[-1]  # below every bin: the most slippery bin's (longest) distance

    def stopping_distance_m_at(self, mu: float) -> float:
        """Returns the stopping distance from `stop_speed_mps` at `mu`, log-log interpolated.

        Outside the measured mus the nearest end's distance is used, scaled as 1/mu below the
        lowest (d = v^2 / (2 mu g) for a sliding stop): never shorter than measured.
        """
        if not self.stopping:
            raise ModelFileError("lookahead.json: stopping: no measured stopping distances")
        mus = [m for m, _ in self.stopping]
        ds = [d for _, d in self.stopping]
        if mu <= mus[0]:
            return ds[0] * mus[0] / mu
        if mu >= mus[-1]:
            return ds[-1]
        return float(10 ** np.interp(math.log10(mu), np.log10(mus), np.log10(ds)))

    def braking_decel_mps2_at(self, mu: float) -> float:
        """Returns the mean deceleration of a stop from `stop_speed_mps`: v^2 / (2 d_stop)."""
        return self.stop_speed_mps**2 / (2.0 * self.stopping_distance_m_at(mu))


def load_lookahead(path: Path, expected_sha256: str | None = None) -> LookaheadTable:
    """Reads `lookahead.json` (the labels' copy), checking its sha256 when one is given."""
    path = Path(path)
    if not path.exists():
        raise ModelFileError(f"{path}: (file): no such file")
    if expected_sha256 is not None and sha256_file(path) != expected_sha256:
        raise ModelFileError(
            f"{path}: (file): sha256 differs from the one the models were trained with"
        )
    try:
        obj = json.loads(path.read_text())
        bins = sorted(obj["bins"], key=lambda b: -float(b["mu_min"] or 0.0))
        table = LookaheadTable(
            mu_min=tuple(float(b["mu_min"] or 0.0) for b in bins),
            mu_max=tuple(math.inf if b["mu_max"] is None else float(b["mu_max"]) for b in bins),
            lookahead_m=tuple(float(b["lookahead_m"]) for b in bins),
            rule=str(obj.get("rule", "")),
            stopping=tuple(sorted((float(m), float(d)) for m, d in obj.get("stopping", []))),
            stop_speed_mps=float(obj.get("speed_mps", 2.0)),
        )
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as err:
        raise ModelFileError(f"{path}: bins: unreadable look-ahead table: {err!r}") from None
    if not all(m > 0 and d > 0 and math.isfinite(m + d) for m, d in table.stopping):
        raise ModelFileError(f"{path}: stopping: every (mu, distance) must be positive and finite")
    if not table.lookahead_m or not all(d > 0 and math.isfinite(d) for d in table.lookahead_m):
        raise ModelFileError(f"{path}: bins: need at least one bin with a positive lookahead_m")
    return table


# --- fast single queries ---------------------------------------------------------------------


class _Sampler:
    """Runs one network on K noisy copies of one input with preallocated buffers (~10 us).

    The standardisation is folded into the first layer (W1/std, b1 - W1 mean/std) and the
    noise into a scaled copy of it, so a query is: draw (K, d) normals, two small matmuls, tanh.
    The output sigmoid is written as 0.5 + 0.5 tanh(z/2), so the mean and std of the outputs
    follow from the sum and sum of squares of one tanh vector.
    """

    def __init__(self, net: Network, k: int, rng: np.random.Generator):
        self.k = k
        self.rng = rng
        self.transforms = net.transforms
        w1n = net.w1 / net.std  # (h, d)
        self.w1n = np.ascontiguousarray(w1n)
        self.b1n = net.b1 - w1n @ net.mean  # (h,)
        self.noise_w1t = np.ascontiguousarray((net.noise_std * net.w1).T)  # (d, h): eps @ this
        self.w2_half = 0.5 * net.w2  # (h,)
        self.b2_half = 0.5 * net.b2
        span = net.sigmoid_hi - net.sigmoid_lo
        self.out_mid = net.sigmoid_lo + 0.5 * span
        self.out_half = 0.5 * span  # output = out_mid + out_half * tanh(z/2)
        self.feat = np.zeros(net.w1.shape[1])
        self.eps = np.zeros((k, net.w1.shape[1]))
        self.hid = np.zeros((k, net.w1.shape[0]))
        self.h0 = np.zeros(net.w1.shape[0])
        self.t = np.zeros(k)
        self.ones = np.ones(k)

    def mean_std(self, f0: float, f1: float, f2: float) -> tuple[float, float]:
        """Returns mean and sample std (ddof=1) of K noisy outputs at features (f0, f1, f2)."""
        feat = self.feat
        feat[0], feat[1], feat[2] = f0, f1, f2
        np.matmul(self.w1n, feat, out=self.h0)
        self.h0 += self.b1n
        self.rng.standard_normal(out=self.eps)
        hid = np.matmul(self.eps, self.noise_w1t, out=self.hid)  # (K, h)
        hid += self.h0
        np.tanh(hid, out=hid)
        t = np.matmul(hid, self.w2_half, out=self.t)  # (K,)
        t += self.b2_half
        np.tanh(t, out=t)
        s1 = float(np.dot(self.ones, t))
        s2 = float(np.dot(t, t))
        k = self.k
        m = s1 / k
        var = max((s2 - k * m * m) / (k - 1), 0.0)
        return self.out_mid + self.out_half * m, self.out_half * math.sqrt(var)

    def mean_std_many(self, feats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns means and sample stds (ddof=1) of K noisy outputs at each row of feats
        (n, d), in one batched pass (the corner guard's grid points)."""
        n, k = feats.shape[0], self.k
        h0 = feats @ self.w1n.T + self.b1n  # (n, h)
        eps = self.rng.standard_normal((n * k, feats.shape[1]))
        hid = eps @ self.noise_w1t  # (n K, h)
        hid += np.repeat(h0, k, axis=0)
        np.tanh(hid, out=hid)
        t = (hid @ self.w2_half).reshape(n, k)
        t += self.b2_half
        np.tanh(t, out=t)
        m = t.sum(axis=1) / k
        var = np.maximum(((t * t).sum(axis=1) - k * m * m) / (k - 1), 0.0)
        return self.out_mid + self.out_half * m, self.out_half * np.sqrt(var)


# A ramp longer than trained is judged at the trained maximum length only if friction alone
# holds the vehicle on it with this margin: tan|angle| <= margin * mu (a block on an incline,
# mu cos a >= sin a; four driven wheels carry the whole weight). The ramp labels put the static
# limit near tan a / mu ~ 0.85-1.1 (mu 0.5: 0.4 rad climbs at the slowest speed at every trained
# length, 0.5 rad needs more speed the longer it is), so 0.8 keeps 20% of friction in reserve.
STATIC_HOLD_MARGIN = 0.8


def statically_holdable(angle_abs_rad: float, mu: float) -> bool:
    """Returns whether friction alone holds the vehicle on a slope: tan|a| <= margin * mu."""
    return math.tan(angle_abs_rad) <= STATIC_HOLD_MARGIN * mu


def _check_set_version(models_dir: Path) -> None:
    """Rejects a model set written by another format version with one clear line."""
    flat = models_dir / "flat.json"
    if not flat.exists():
        return  # the per-file checks name what is missing
    try:
        version = json.loads(flat.read_text()).get("format_version")
    except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
        return  # the per-file checks report the corrupt file
    older = {
        1: "a four-network set without uphill_max and flat_feasible",
        2: "a five-network set without flat_feasible",
    }
    if version in older:
        raise ModelFileError(
            f"{models_dir}: format_version: {version} ({older[version]}); this code reads "
            f"{FORMAT_VERSION}: retrain with `terrain-speed train LABELS_DIR --out {models_dir}`"
        )


def _check_finite(where: str, **values: float) -> None:
    for k, v in values.items():
        if not math.isfinite(v):
            raise ValueError(f"{where}: {k}={v} is not finite")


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
    ):
        self.settings = settings or UncertaintySettings()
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
        self._samplers = {n: _Sampler(self.networks[n], k, self.rngs[n]) for n in NETWORK_NAMES}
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
        if not models_dir.is_dir():
            raise ModelFileError(f"{models_dir}: (directory): no such directory")
        _check_set_version(models_dir)
        networks = {n: _network_from_files(models_dir, n) for n in NETWORK_NAMES}
        problems = []
        first = networks[NETWORK_NAMES[0]].metadata.get("labels_sha256")
        for n, net in networks.items():
            if net.metadata.get("labels_sha256") != first:
                problems.append(
                    f"{models_dir / (n + '.json')}: labels_sha256: trained on other labels than "
                    f"{NETWORK_NAMES[0]}.json; retrain the set together"
                )
        if problems:
            raise ModelFileError(problems)
        expected = (first or {}).get(LOOKAHEAD_FILE) if isinstance(first, dict) else None
        if expected is None:
            raise ModelFileError(
                f"{models_dir / 'flat.json'}: labels_sha256: no entry for {LOOKAHEAD_FILE}"
            )
        table = load_lookahead(models_dir / LOOKAHEAD_FILE, expected_sha256=expected)
        return cls(networks, table, settings, source=str(models_dir))

    # --- the SpeedModels protocol ---------------------------------------------------------

    def lookahead_m(self, mu: float) -> float:
        """Returns the reaction distance for friction `mu` (Table I, derived from data)."""
        _check_finite("lookahead_m", mu=mu)
        return self.lookahead.lookahead_m_at(mu)

    def flat_max_speed(self, mu: float, turn_rad: float, delta_m: float) -> SpeedPrediction:
        """Returns mean - m*sigma of the flat network's max safe speed (section V-B-2, V-D)."""
        mu, turn, delta_m, scale, floor, notes = self._flat_clamp(mu, turn_rad, delta_m)
        mean, std = self._samplers["flat"].mean_std(math.log10(mu), turn, math.log10(delta_m))
        value = (self._flat_lo if floor else mean - self._multiple * std) * scale
        # Scaled below the slowest speed any trial drove, no trial vouches for the floor.
        vouched = scale == 1.0 or value >= self._flat_lo
        if not vouched:
            notes.append(f"{value:.3f} m/s < slowest trained {self._flat_lo:g}: unvouched")
        value = min(max(value, self._flat_lo), self._flat_hi)
        mean = min(max(mean, self._flat_lo), self._flat_hi)
        if notes:
            return SpeedPrediction(value, mean, std, False, "; ".join(notes), vouched)
        return SpeedPrediction(value, mean, std)

    def flat_max_speed_many(
        self, mu: float, turn_rads: np.ndarray, delta_m: float
    ) -> SpeedPredictions:
        """Returns `flat_max_speed(mu, t, delta_m)` for every t of `turn_rads` in one batched
        pass, from the same noise draws in the same order as one call per turn (a turn-speed
        curve asks hundreds; the notes are left out: ask one turn for its note)."""
        turns = np.abs(np.asarray(turn_rads, dtype=float).ravel())
        if not np.all(np.isfinite(turns)):
            raise ValueError(f"flat_max_speed_many: turn_rads {turn_rads}: must be finite")
        mu, _, delta_m, scale, floor_all, _ = self._flat_clamp(mu, 0.0, delta_m)
        turn_hi = self._flat_box[1][1]
        sharp = turns > turn_hi * (1 + _DOMAIN_TOL)
        floor = sharp | floor_all
        turns = np.where(sharp, turn_hi, turns)
        feats = np.column_stack(
            [np.full(turns.size, math.log10(mu)), turns, np.full(turns.size, math.log10(delta_m))]
        )
        mean, std = self._samplers["flat"].mean_std_many(feats)
        value = np.where(floor, self._flat_lo, mean - self._multiple * std) * scale
        vouched = np.full(turns.size, scale == 1.0) | (value >= self._flat_lo)
        return SpeedPredictions(
            np.clip(value, self._flat_lo, self._flat_hi),
            np.clip(mean, self._flat_lo, self._flat_hi),
            std,
            vouched,
        )

    def _flat_clamp(
        self, mu: float, turn_rad: float, delta_m: float
    ) -> tuple[float, float, float, float, bool, list[str]]:
        """Returns the flat query's mu, turn magnitude and delta clamped to the trained box,
        the speed's scale below the trained mu, whether the slowest speed is forced (a turn
        sharper or a delta tighter than trained), and the notes; raises ValueError on inputs
        no query allows."""
        if (
            not (math.isfinite(mu) and math.isfinite(turn_rad) and math.isfinite(delta_m))
            or mu <= 0
        ):
            raise ValueError(
                f"flat_max_speed: mu={mu}, turn_rad={turn_rad}, delta_m={delta_m}: "
                "must be finite, mu > 0"
            )
        (mu_lo, mu_hi), (_, turn_hi), (delta_lo, delta_hi) = self._flat_box
        turn = abs(turn_rad)
        notes: list[str] = []
        scale = 1.0
        floor = False
        if mu < mu_lo * (1 - _DOMAIN_TOL):
            notes.append(f"mu {mu:g} below trained {mu_lo:g}: clamped, speed x sqrt(mu/mu_min)")
            scale = math.sqrt(mu / mu_lo)
            mu = mu_lo
        elif mu > mu_hi * (1 + _DOMAIN_TOL):
            notes.append(f"mu {mu:g} above trained {mu_hi:g}: clamped")
            mu = mu_hi
        if turn > turn_hi * (1 + _DOMAIN_TOL):
            notes.append(
                f"turn {math.degrees(turn):.1f} deg above trained "
                f"{math.degrees(turn_hi):.1f}: slowest speed"
            )
            turn, floor = turn_hi, True
        if delta_m < delta_lo * (1 - _DOMAIN_TOL):
            notes.append(f"delta {delta_m:g} m below trained {delta_lo:g}: slowest speed")
            delta_m, floor = delta_lo, True
        elif delta_m > delta_hi * (1 + _DOMAIN_TOL):
            notes.append(f"delta {delta_m:g} m above trained {delta_hi:g}: clamped")
            delta_m = delta_hi
        return mu, turn, delta_m, scale, floor, notes

    def flat_feasible(self, mu: float, turn_rad: float, delta_m: float) -> float:
        """Returns the mean over K noisy copies of the probability that some tested speed
        keeps a turn of `turn_rad` on `mu` within `delta_m` (beyond the paper).

        Inputs outside the trained box are clamped to it: on the easier side the edge is the
        harder case; on the harder side (mu, turn or delta beyond it) `flat_max_speed` already
        gives the slowest speed or refuses it, and an infeasible edge stays infeasible beyond.
        """
        _check_finite("flat_feasible", turn_rad=turn_rad)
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
        _check_finite("flat_feasible", mu=mu, delta_m=delta_m)
        if mu <= 0 or delta_m <= 0:
            raise ValueError(f"flat_feasible: mu={mu}, delta_m={delta_m}: must be > 0")
        (mu_lo, mu_hi), _, (delta_lo, delta_hi) = self._feasible_box
        return math.log10(min(max(mu, mu_lo), mu_hi)), math.log10(
            min(max(delta_m, delta_lo), delta_hi)
        )

    def ramp_traversable(self, length_m: float, angle_rad: float, mu: float) -> float:
        """Returns the mean over K noisy copies of the traversability probability (V-C-2)."""
        _check_finite("ramp_traversable", length_m=length_m, angle_rad=angle_rad, mu=mu)
        net = self.networks["traversability"]
        inputs, harder, _ = self._ramp_box(net, mu, angle_rad, length_m)
        if harder:
            return 0.0
        mu_c, angle_abs, length_c = inputs
        angle = math.copysign(angle_abs, angle_rad)
        sampler = self._samplers["traversability"]
        mean, _ = sampler.mean_std(length_c, angle, math.log10(mu_c))
        corners = self._corners(net, (length_c, angle, mu_c)) if angle < 0.0 else []
        if corners:  # descents only: see `_corners`
            feats = np.array([(ln, a, math.log10(m)) for ln, a, m in corners])
            mean = min(mean, float(sampler.mean_std_many(feats)[0].min()))
        return mean

    @staticmethod
    def _corners(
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

    def downhill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns mean - m*sigma of the downhill network's max safe speed (V-C-3, V-D)."""
        return self._ramp_bound("downhill", mu, angle_rad, length_m, -1.0)

    def uphill_min_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns mean + m*sigma of the uphill network's min safe speed (V-C-3, V-D)."""
        return self._ramp_bound("uphill", mu, angle_rad, length_m, +1.0)

    def uphill_max_speed(self, mu: float, angle_rad: float, length_m: float) -> SpeedPrediction:
        """Returns mean - m*sigma of the uphill_max network's max safe speed up the ramp (V-D)."""
        return self._ramp_bound("uphill_max", mu, angle_rad, length_m, -1.0)

    def braking_decel_mps2(self, mu: float) -> float:
        """Returns the measured stopping deceleration at `mu` (v^2 / 2 d_stop, lookahead.json)."""
        _check_finite("braking_decel_mps2", mu=mu)
        if mu <= 0:
            raise ValueError(f"braking_decel_mps2: mu={mu} must be > 0")
        return self.lookahead.braking_decel_mps2_at(mu)

    # --- helpers -----------------------------------------------------------------------------

    @staticmethod
    def _ramp_box(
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
        if mu < mu_lo * (1 - _DOMAIN_TOL):
            notes.append(f"mu {mu:g} below trained {mu_lo:g}")
            mu, harder = mu_lo, True
        elif mu > mu_hi * (1 + _DOMAIN_TOL):
            notes.append(f"mu {mu:g} above trained {mu_hi:g}: clamped")
            mu = mu_hi
        if angle > a_hi * (1 + _DOMAIN_TOL):
            notes.append(f"|angle| {angle:g} rad above trained {a_hi:g}")
            angle, harder = a_hi, True
        elif angle < a_lo * (1 - _DOMAIN_TOL):
            notes.append(f"|angle| {angle:g} rad below trained {a_lo:g}: clamped")
            angle = a_lo
        if length_m > l_hi * (1 + _DOMAIN_TOL):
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
        elif length_m < l_lo * (1 - _DOMAIN_TOL):
            notes.append(f"length {length_m:g} m below trained {l_lo:g}: clamped")
            length_m = l_lo
        return (mu, angle, length_m), harder, notes

    def _ramp_bound(
        self, name: str, mu: float, angle_rad: float, length_m: float, side: float
    ) -> SpeedPrediction:
        _check_finite(name, mu=mu, angle_rad=angle_rad, length_m=length_m)
        net = self.networks[name]
        (mu_c, angle_abs, length_c), harder, notes = self._ramp_box(net, mu, angle_rad, length_m)
        sampler = self._samplers[name]
        mean, std = sampler.mean_std(math.log10(mu_c), angle_abs, length_c)
        if harder:
            # side -1 (max speed, over-prediction unsafe): slowest; +1 (min speed): fastest.
            value = net.output_lo if side < 0 else net.output_hi
            notes.append("untrusted: " + ("slowest" if side < 0 else "fastest") + " trained speed")
        else:
            value = mean + side * self._multiple * std
            # The corner guard (see `_corners`): no better than at the grid points around.
            corners = self._corners(net, (mu_c, angle_abs, length_c)) if name == "downhill" else []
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


def adjust_samples(
    net: Network, samples: np.ndarray, multiple: float, side: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns (adjusted, mean, std) of K noisy outputs per row (N, K), section V-D.

    `side` is -1 where over-prediction is unsafe (mean - m*sigma) and +1 where under-prediction
    is (mean + m*sigma); adjusted values and means are clipped to the network's output range,
    as `LearnedSpeedModels` does for one query.
    """
    mean, std = samples.mean(axis=1), samples.std(axis=1, ddof=1)
    adjusted = np.clip(mean + side * multiple * std, net.output_lo, net.output_hi)
    return adjusted, np.clip(mean, net.output_lo, net.output_hi), std


def predict_adjusted(
    net: Network, raw: np.ndarray, k: int, multiple: float, side: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns (adjusted, mean, std) over K noisy copies per raw input (N, d), batched."""
    return adjust_samples(net, net.samples(raw, k, rng), multiple, side)
