"""The model set as ONNX for a robot: each network's forward pass in one float64 graph, its
sidecar JSON as metadata_props, the set's tables copied beside, and a manifest.

Built with `onnx.helper` from the model files alone (numpy + onnx, no JAX). A graph takes the
raw inputs (N, d) in `model_files.NETWORK_INPUTS` order and K standard normal draws (K, d), and
computes as the numpy runtime does: feature transforms (log10, |.|), standardisation, tanh
layer, scaled sigmoid, clip (`Network.point`), and over K noisy copies of each row the mean
and sample std of the unclipped outputs (`Network.samples`, section V-D). The out-of-domain
rule and mean -/+ m*sigma stay with the caller (`LearnedSpeedModels`; docs/deploy.md).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from terrain_speed import __version__
from terrain_speed.artifacts import ProblemError, sha256_bytes, write_atomic
from terrain_speed.learning.arc_table import ARC_FILE, CRAWL_FILE
from terrain_speed.learning.descent_bands import DESCENT_FILE
from terrain_speed.learning.model_files import LOOKAHEAD_FILE, NETWORK_DOMAIN_KEYS
from terrain_speed.learning.network import Network
from terrain_speed.learning.network_specs import SPECS
from terrain_speed.learning.speed_models import LearnedSpeedModels

FORMATS = ("onnx",)
# Opset 17 / IR 8: read by ONNX Runtime 1.14 and later (robots lag behind the newest).
OPSET = 17
IR_VERSION = 8
INPUT = "inputs"  # (N, d) raw inputs, float64
NOISE = "noise"  # (K, d) standard normal draws, scaled by the trained noise std in the graph
SAMPLE_MEAN = "sample_mean"  # (N,) mean of the K noisy outputs, not clipped (section V-D)
SAMPLE_STD = "sample_std"  # (N,) their sample std (ddof=1)
OUTPUT_UNITS = {"speed": "m/s", "probability": "1"}
# Not networks: copied beside the graphs (the optional ones where the set has them).
TABLE_FILES = (LOOKAHEAD_FILE, ARC_FILE, CRAWL_FILE, DESCENT_FILE)
MANIFEST = "manifest.json"
BATCH = "batch"
SAMPLES = "samples"


class ExportError(ProblemError):
    """An export that cannot be made: lines are 'where: what is wrong'."""


@dataclasses.dataclass(frozen=True)
class ExportedFile:
    """One written file: its path, what it is ("network", "table", "manifest") and size."""

    path: Path
    kind: str
    size_bytes: int
    sha256: str


def output_name(net: Network) -> str:
    """Returns the name of a graph's clipped output: "speed_mps" or "probability"."""
    return "speed_mps" if net.output == "speed" else "probability"


def _const(name: str, value: Any) -> TensorProto:
    return numpy_helper.from_array(np.asarray(value, dtype=np.float64), name)


def _feature_nodes(net: Network) -> list[onnx.NodeProto]:
    """Returns the nodes `inputs` (N, d) -> `features` (N, d): `network.feature_matrix`."""
    d = len(net.transforms)
    columns = [f"raw_{i}" for i in range(d)]
    nodes = [helper.make_node("Split", [INPUT, "split_sizes"], columns, axis=1)]
    features = []
    for i, (column, transform) in enumerate(zip(columns, net.transforms, strict=True)):
        if transform == "log10":
            nodes.append(helper.make_node("Log", [column], [f"ln_{i}"]))
            nodes.append(helper.make_node("Div", [f"ln_{i}", "ln_10"], [f"feature_{i}"]))
        elif transform == "abs":
            nodes.append(helper.make_node("Abs", [column], [f"feature_{i}"]))
        elif transform == "identity":
            nodes.append(helper.make_node("Identity", [column], [f"feature_{i}"]))
        else:
            raise ExportError(f"{net.name}: transforms[{i}]: {transform!r} has no ONNX form")
        features.append(f"feature_{i}")
    nodes.append(helper.make_node("Concat", features, ["features"], axis=1))
    return nodes


def _mlp_nodes(x: str, prefix: str) -> list[onnx.NodeProto]:
    """Returns the nodes standardised features `x` (..., d) -> `<prefix>scaled` (...):
    tanh layer and scaled sigmoid, `Network.outputs`."""
    p = prefix
    return [
        helper.make_node("MatMul", [x, "w1_t"], [f"{p}pre_bias"]),
        helper.make_node("Add", [f"{p}pre_bias", "b1"], [f"{p}pre_hidden"]),
        helper.make_node("Tanh", [f"{p}pre_hidden"], [f"{p}hidden"]),
        helper.make_node("MatMul", [f"{p}hidden", "w2"], [f"{p}hidden_w2"]),
        helper.make_node("Add", [f"{p}hidden_w2", "b2"], [f"{p}logit"]),
        helper.make_node("Sigmoid", [f"{p}logit"], [f"{p}sigmoid"]),
        helper.make_node("Mul", [f"{p}sigmoid", "sigmoid_span"], [f"{p}span"]),
        helper.make_node("Add", [f"{p}span", "sigmoid_lo"], [f"{p}scaled"]),
    ]


def _sample_nodes() -> list[onnx.NodeProto]:
    """Returns the nodes `standardised` (N, d), `noise` (K, d) -> `sample_mean`, `sample_std`
    (N,): K noisy copies per row (section V-D), their mean and sample std (ddof=1)."""
    node = helper.make_node
    return [
        node("Mul", [NOISE, "noise_std"], ["noise_scaled"]),  # (K, d)
        node("Unsqueeze", ["standardised", "axis_1"], ["standardised_1"]),  # (N, 1, d)
        node("Add", ["standardised_1", "noise_scaled"], ["noisy"]),  # (N, K, d)
        *_mlp_nodes("noisy", "k_"),  # k_scaled: (N, K)
        node("ReduceMean", ["k_scaled"], [SAMPLE_MEAN], axes=[1], keepdims=0),
        node("Unsqueeze", [SAMPLE_MEAN, "axis_1"], ["mean_1"]),  # (N, 1)
        node("Sub", ["k_scaled", "mean_1"], ["deviation"]),
        node("Mul", ["deviation", "deviation"], ["squared"]),
        node("ReduceSum", ["squared", "axis_1"], ["sum_squared"], keepdims=0),
        node("Shape", [NOISE], ["noise_shape"]),
        node("Gather", ["noise_shape", "zero_index"], ["k_int"]),
        node("Cast", ["k_int"], ["k"], to=TensorProto.DOUBLE),
        node("Sub", ["k", "one"], ["k_minus_1"]),
        node("Div", ["sum_squared", "k_minus_1"], ["variance"]),
        node("Sqrt", ["variance"], [SAMPLE_STD]),
    ]


def _network_graph(net: Network) -> onnx.GraphProto:
    """Returns the graph of `Network.point` and of the K-sample mean and std."""
    d = len(net.inputs)
    initializers = [
        numpy_helper.from_array(np.ones(d, dtype=np.int64), "split_sizes"),
        numpy_helper.from_array(np.array([1], dtype=np.int64), "axis_1"),
        numpy_helper.from_array(np.array(0, dtype=np.int64), "zero_index"),
        _const("one", 1.0),
        _const("ln_10", math.log(10.0)),
        _const("mean", net.mean),
        _const("std", net.std),
        _const("w1_t", net.w1.T),  # (d, h)
        _const("b1", net.b1),
        _const("w2", net.w2),  # (h,)
        _const("b2", net.b2),
        _const("sigmoid_lo", net.sigmoid_lo),
        _const("sigmoid_span", net.sigmoid_hi - net.sigmoid_lo),
        _const("output_lo", net.output_lo),
        _const("output_hi", net.output_hi),
        _const("noise_std", net.noise_std),
    ]
    nodes = [
        *_feature_nodes(net),
        helper.make_node("Sub", ["features", "mean"], ["centred"]),
        helper.make_node("Div", ["centred", "std"], ["standardised"]),
        *_mlp_nodes("standardised", ""),
        helper.make_node("Clip", ["scaled", "output_lo", "output_hi"], [output_name(net)]),
        *_sample_nodes(),
    ]
    double = TensorProto.DOUBLE
    return helper.make_graph(
        nodes,
        net.name,
        inputs=[
            helper.make_tensor_value_info(INPUT, double, [BATCH, d]),
            helper.make_tensor_value_info(NOISE, double, [SAMPLES, d]),
        ],
        outputs=[
            helper.make_tensor_value_info(name, double, [BATCH])
            for name in (output_name(net), SAMPLE_MEAN, SAMPLE_STD)
        ],
        initializer=initializers,
    )


def io_description(net: Network) -> dict[str, Any]:
    """Returns the graph's inputs (name, units, transform, trained range) and outputs."""
    units = net.metadata.get("units") or SPECS[net.name].units
    columns = [
        {
            "column": i,
            "name": name,
            "units": unit,
            "transform": transform,
            "domain_key": key,
            "domain": list(net.domain[key]),
        }
        for i, (name, unit, transform, key) in enumerate(
            zip(net.inputs, units, net.transforms, NETWORK_DOMAIN_KEYS[net.name], strict=True)
        )
    ]
    units_out = OUTPUT_UNITS[net.output]
    return {
        "inputs": [
            {"name": INPUT, "shape": [BATCH, len(columns)], "columns": columns},
            {
                "name": NOISE,
                "shape": [SAMPLES, len(columns)],
                "units": "standard normal draws (K >= 2); the graph scales them by noise_std",
                "noise_std": net.noise_std,
            },
        ],
        "outputs": [
            {
                "name": output_name(net),
                "units": units_out,
                "shape": [BATCH],
                "range": [net.output_lo, net.output_hi],
                "of": "noiseless, clipped",
            },
            {
                "name": SAMPLE_MEAN,
                "units": units_out,
                "shape": [BATCH],
                "range": [net.sigmoid_lo, net.sigmoid_hi],
                "of": "K noisy copies, not clipped",
            },
            {
                "name": SAMPLE_STD,
                "units": units_out,
                "shape": [BATCH],
                "of": "K noisy copies, ddof=1",
            },
        ],
    }


def metadata_props(net: Network) -> dict[str, str]:
    """Returns the sidecar JSON as strings (top-level keys; non-strings as JSON), the whole
    sidecar under `source_json`, and the graph's inputs and outputs under `onnx.*`."""
    props = {
        key: value if isinstance(value, str) else json.dumps(value, sort_keys=True)
        for key, value in net.metadata.items()
    }
    props["source_json"] = json.dumps(net.metadata, sort_keys=True)
    io = io_description(net)
    props["onnx.inputs"] = json.dumps(io["inputs"])
    props["onnx.outputs"] = json.dumps(io["outputs"])
    props["onnx.precision"] = "float64"
    return props


def network_model(net: Network) -> onnx.ModelProto:
    """Returns the checked ONNX model of one network, its metadata attached."""
    model = helper.make_model(
        _network_graph(net),
        producer_name="terrain-speed",
        producer_version=__version__,
        doc_string=str(net.metadata.get("description", net.name)),
        opset_imports=[helper.make_opsetid("", OPSET)],
        ir_version=IR_VERSION,
    )
    model.model_version = int(net.metadata.get("format_version", 0))
    helper.set_model_props(model, metadata_props(net))
    onnx.checker.check_model(model, full_check=True)
    return model


def _write(path: Path, data: bytes, kind: str) -> ExportedFile:
    write_atomic(path, data)
    return ExportedFile(path, kind, len(data), sha256_bytes(data))


def export_onnx(models_dir: Path, out_dir: Path) -> list[ExportedFile]:
    """Writes `<network>.onnx` for each network of a checked model set, copies its tables
    and writes `manifest.json`; returns the files written, the manifest last."""
    models_dir, out_dir = Path(models_dir), Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ExportError(f"{out_dir}: --out: exists and is not a directory")
    models = LearnedSpeedModels.load(models_dir)
    written = []
    manifest: dict[str, Any] = {"format": "onnx", "opset": OPSET, "ir_version": IR_VERSION}
    manifest["networks"] = {}
    for name, net in models.networks.items():
        data = network_model(net).SerializeToString()
        item = _write(out_dir / f"{name}.onnx", data, "network")
        written.append(item)
        manifest["networks"][name] = {
            "file": item.path.name,
            "sha256": item.sha256,
            "source_metadata_sha256": net.metadata.get("metadata_sha256"),
            **io_description(net),
        }
    manifest["tables"] = {}
    for table in TABLE_FILES:
        source = models_dir / table
        if source.exists():
            item = _write(out_dir / table, source.read_bytes(), "table")
            written.append(item)
            manifest["tables"][table] = {"file": table, "sha256": item.sha256}
    text = json.dumps(manifest, indent=2) + "\n"
    written.append(_write(out_dir / MANIFEST, text.encode(), "manifest"))
    return written
