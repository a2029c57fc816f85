"""The ONNX export: each graph computes what the numpy runtime does, inside and beyond the
trained box, carries its model file's metadata, and the CLI refuses bad input cleanly."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest
from typer.testing import CliRunner

from terrain_speed.artifacts import sha256_file
from terrain_speed.cli import app
from terrain_speed.learning.model_files import (
    DEFAULT_MODELS_DIR,
    NETWORK_DOMAIN_KEYS,
    NETWORK_INPUTS,
    NETWORK_NAMES,
    load_networks,
)
from terrain_speed.learning.network import Network, Sampler
from terrain_speed.learning.onnx_export import MANIFEST, TABLE_FILES, export_onnx

ROWS = 10_000
K = 10
TOL = 1e-5


@pytest.fixture(scope="module")
def exported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("onnx")
    export_onnx(DEFAULT_MODELS_DIR, out)
    return out


@pytest.fixture(scope="module")
def networks() -> dict[str, Network]:
    return load_networks(DEFAULT_MODELS_DIR)[0]


def _session(path: Path) -> ort.InferenceSession:
    return ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])


def _inputs(net: Network, rng: np.random.Generator, n: int, spread: float) -> np.ndarray:
    """Returns n raw inputs drawn over `spread` times the trained range of each input (log10
    inputs in log space; angles by magnitude, either sign)."""
    columns = []
    for key, transform in zip(NETWORK_DOMAIN_KEYS[net.name], net.transforms, strict=True):
        lo, hi = net.domain[key]
        if key.endswith("_abs"):
            reach = hi + 0.5 * (spread - 1.0) * (hi - lo)
            columns.append(rng.uniform(-reach, reach, n))
        elif transform == "log10":
            llo, lhi = np.log10(lo), np.log10(hi)
            pad = 0.5 * (spread - 1.0) * (lhi - llo)
            columns.append(10.0 ** rng.uniform(llo - pad, lhi + pad, n))
        else:
            pad = 0.5 * (spread - 1.0) * (hi - lo)
            columns.append(rng.uniform(lo - pad, hi + pad, n))
    return np.column_stack(columns)


def _outside_share(net: Network, raw: np.ndarray) -> float:
    outside = np.zeros(len(raw), dtype=bool)
    for i, key in enumerate(NETWORK_DOMAIN_KEYS[net.name]):
        lo, hi = net.domain[key]
        value = np.abs(raw[:, i]) if key.endswith("_abs") else raw[:, i]
        outside |= (value < lo) | (value > hi)
    return float(outside.mean())


@pytest.mark.parametrize("name", NETWORK_NAMES)
def test_graph_matches_the_numpy_runtime(exported, networks, name):
    net = networks[name]
    rng = np.random.default_rng(20)
    raw = _inputs(net, rng, ROWS, spread=1.5)
    assert 0.3 < _outside_share(net, raw) < 0.9  # both inside and beyond the trained box
    eps = rng.standard_normal((K, raw.shape[1]))
    point, mean, std = _session(exported / f"{name}.onnx").run(None, {"inputs": raw, "noise": eps})
    xn = (net.features(raw) - net.mean) / net.std
    samples = net.outputs(xn[:, None, :] + net.noise_std * eps[None])  # (N, K), section V-D
    assert point.shape == mean.shape == std.shape == (ROWS,)
    assert np.max(np.abs(point - net.point(raw))) <= TOL
    assert np.max(np.abs(mean - samples.mean(axis=1))) <= TOL
    assert np.max(np.abs(std - samples.std(axis=1, ddof=1))) <= TOL
    assert np.ptp(point) > 0.1  # the inputs reach the network's slopes, not only a flat end


@pytest.mark.parametrize("name", NETWORK_NAMES)
def test_single_queries_match_the_planners_sampler(exported, networks, name):
    net = networks[name]
    session = _session(exported / f"{name}.onnx")
    sampler = Sampler(net, K, np.random.default_rng(7))
    mirror = np.random.default_rng(7)  # draws the sampler's noise in the same order
    raw = _inputs(net, np.random.default_rng(3), 50, spread=1.0)
    for row, feat in zip(raw, net.features(raw), strict=True):
        want = sampler.mean_std(*feat)
        eps = mirror.standard_normal((K, raw.shape[1]))
        _, mean, std = session.run(None, {"inputs": row[None], "noise": eps})
        assert abs(mean[0] - want[0]) <= TOL and abs(std[0] - want[1]) <= TOL


@pytest.mark.parametrize("name", NETWORK_NAMES)
def test_metadata_round_trips(exported, networks, name):
    net = networks[name]
    model = onnx.load(str(exported / f"{name}.onnx"))
    props = {p.key: p.value for p in model.metadata_props}
    assert json.loads(props["source_json"]) == net.metadata
    assert props["name"] == name
    assert props["metadata_sha256"] == net.metadata["metadata_sha256"]
    for key in ("domain", "inputs", "units", "labels_sha256", "training", "normalisation"):
        assert json.loads(props[key]) == net.metadata[key], key
    columns = json.loads(props["onnx.inputs"])[0]["columns"]
    assert [c["name"] for c in columns] == list(NETWORK_INPUTS[name])
    assert [c["units"] for c in columns] == net.metadata["units"]
    batch = model.graph.input[0].type.tensor_type.shape.dim[0]
    assert batch.dim_param == "batch" and not batch.HasField("dim_value")


def test_manifest_and_tables(exported):
    manifest = json.loads((exported / MANIFEST).read_text())
    assert sorted(manifest["networks"]) == sorted(NETWORK_NAMES)
    for entry in manifest["networks"].values():
        assert sha256_file(exported / entry["file"]) == entry["sha256"]
    for table in TABLE_FILES:
        assert (exported / table).read_bytes() == (DEFAULT_MODELS_DIR / table).read_bytes()
        assert manifest["tables"][table]["sha256"] == sha256_file(exported / table)


def _stderr_lines(result) -> list[str]:
    return [line for line in (result.stderr or "").splitlines() if line.strip()]


def test_cli_exports_and_refuses_bad_input(tmp_path):
    runner = CliRunner()
    out = tmp_path / "onnx"
    ok = runner.invoke(app, ["export", str(DEFAULT_MODELS_DIR), "--out", str(out)])
    assert ok.exit_code == 0, ok.output
    assert len(ok.stdout.splitlines()) == len(NETWORK_NAMES) + len(TABLE_FILES) + 1
    bad_format = runner.invoke(
        app, ["export", str(DEFAULT_MODELS_DIR), "--out", str(tmp_path / "x"), "--format", "tf"]
    )
    assert bad_format.exit_code == 2
    assert _stderr_lines(bad_format) == ["error: --format: 'tf' is unknown; choose one of: onnx"]
    missing = runner.invoke(app, ["export", str(tmp_path / "nomodels"), "--out", str(out)])
    assert missing.exit_code == 2
    assert len(_stderr_lines(missing)) == 1 and "nomodels" in missing.stderr
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    onto_file = runner.invoke(app, ["export", str(DEFAULT_MODELS_DIR), "--out", str(a_file)])
    assert onto_file.exit_code == 2
    assert _stderr_lines(onto_file) == [f"error: {a_file}: --out: exists and is not a directory"]
    for result in (bad_format, missing, onto_file):
        assert "Traceback" not in result.output + result.stderr
    assert not (tmp_path / "x").exists()
