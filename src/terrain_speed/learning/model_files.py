"""The model files: a network as `<name>.npz` weights plus a `<name>.json` sidecar (both
checksummed), the six names and inputs a model set must have, and the checks that name every
problem of a file before a network is built from it.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.artifacts import ProblemError, write_atomic
from terrain_speed.learning.network import Network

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


class ModelFileError(ProblemError):
    """A model file that is missing, corrupt or mismatched: lines are 'file: what is wrong'."""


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


def network_from_files(models_dir: Path, name: str) -> Network:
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


def _check_header(name: str, meta: Mapping[str, Any], where: str) -> None:
    """Raises ModelFileError unless the sidecar names this network, its inputs, transforms,
    architecture, noise and trained box with the types this code reads."""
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
    _require(meta, "normalisation", dict, where, problems)
    arch = _require(meta, "architecture", dict, where, problems) or {}
    output = arch.get("output")
    if output not in OUTPUTS:
        problems.append(f"{where}: architecture.output: {output!r}, expected one of {OUTPUTS}")
    if arch.get("activation") != "tanh":
        problems.append(
            f"{where}: architecture.activation: {arch.get('activation')!r}, this code runs 'tanh'"
        )
    _require(meta, "input_noise_std", (int, float), where, problems)
    _require(meta, "domain", dict, where, problems)
    if problems:
        raise ModelFileError(problems)


def _weight_problems(arrays: Mapping[str, np.ndarray], d: int, h: Any, npz_path: Path) -> list[str]:
    """Returns a line for every weight array missing, of the wrong shape or non-finite."""
    problems = []
    shapes = {"w1": (h, d), "b1": (h,), "w2": (1, h), "b2": (1,)}
    for k, shape in shapes.items():
        if k not in arrays:
            problems.append(f"{npz_path}: {k}: missing")
        elif arrays[k].shape != shape:
            problems.append(f"{npz_path}: {k}: shape {arrays[k].shape}, architecture says {shape}")
        elif not np.all(np.isfinite(arrays[k])):
            problems.append(f"{npz_path}: {k}: non-finite weights")
    return problems


def _domain(
    name: str, domain_raw: Mapping[str, Any], where: str, problems: list[str]
) -> dict[str, tuple[float, float]]:
    """Returns the trained box, adding a line for every bad or missing entry."""
    domain: dict[str, tuple[float, float]] = {}
    for key, box in domain_raw.items():
        if not (isinstance(box, list) and len(box) == 2 and box[0] <= box[1]):
            problems.append(f"{where}: domain.{key}: expected [min, max]")
        else:
            domain[key] = (float(box[0]), float(box[1]))
    for key in NETWORK_DOMAIN_KEYS[name]:
        if key not in domain:
            problems.append(f"{where}: domain.{key}: missing")
    return domain


def _output_ranges(
    arch: Mapping[str, Any], where: str, problems: list[str]
) -> tuple[float, float, float, float]:
    """Returns (output lo, hi, sigmoid lo, hi): a speed's clip and sigmoid spans (a
    probability: 0 and 1), adding a line unless the clip range is non-empty within the other."""
    speed = arch.get("output") == "speed"
    lo, hi = arch.get("output_range", [0.0, 1.0]) if speed else (0.0, 1.0)
    sig_lo, sig_hi = arch.get("sigmoid_range", [lo, hi]) if speed else (0.0, 1.0)
    if not (float(sig_lo) <= float(lo) < float(hi) <= float(sig_hi)):
        problems.append(
            f"{where}: architecture: output_range [{lo}, {hi}] must be non-empty and within "
            f"sigmoid_range [{sig_lo}, {sig_hi}]"
        )
    return float(lo), float(hi), float(sig_lo), float(sig_hi)


def _grid(meta: Mapping[str, Any], where: str, problems: list[str]) -> dict[str, tuple[float, ...]]:
    """Returns the label grid per input (sorted), adding a line for every bad entry."""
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
    return grid


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def network_from_parts(
    name: str,
    meta: dict[str, Any],
    arrays: Mapping[str, np.ndarray],
    json_path: Path,
    npz_path: Path,
) -> Network:
    """Returns the network of metadata + weights after checking they fit each other and `name`."""
    where = str(json_path)
    _check_header(name, meta, where)
    norm, arch = meta["normalisation"], meta["architecture"]
    d = len(NETWORK_INPUTS[name])
    problems = _weight_problems(arrays, d, arch.get("hidden"), npz_path)
    mean = np.asarray(norm.get("mean", []), dtype=np.float64)
    std = np.asarray(norm.get("std", []), dtype=np.float64)
    if mean.shape != (d,) or std.shape != (d,) or not np.all(std > 0):
        problems.append(f"{where}: normalisation: need {d} means and {d} positive stds")
    domain = _domain(name, meta["domain"], where, problems)
    lo, hi, sig_lo, sig_hi = _output_ranges(arch, where, problems)
    grid = _grid(meta, where, problems)
    if problems:
        raise ModelFileError(problems)
    return Network(
        name=name,
        inputs=tuple(meta["inputs"]),
        transforms=tuple(meta["transforms"]),
        mean=mean,
        std=std,
        w1=arrays["w1"],
        b1=arrays["b1"],
        w2=arrays["w2"][0],
        b2=float(arrays["b2"][0]),
        output=str(arch["output"]),
        output_lo=lo,
        output_hi=hi,
        sigmoid_lo=sig_lo,
        sigmoid_hi=sig_hi,
        noise_std=float(meta["input_noise_std"]),
        domain=domain,
        metadata=meta,
        grid=grid,
    )


def check_set_version(models_dir: Path) -> None:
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


def load_networks(models_dir: Path) -> tuple[dict[str, Network], str]:
    """Loads and cross-checks the six networks of a model set; returns them and the sha256
    of the look-ahead table they were trained with."""
    if not models_dir.is_dir():
        raise ModelFileError(f"{models_dir}: (directory): no such directory")
    check_set_version(models_dir)
    networks = {n: network_from_files(models_dir, n) for n in NETWORK_NAMES}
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
    return networks, expected
