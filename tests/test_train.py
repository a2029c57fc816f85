"""Training the speed networks (JAX): determinism, asymmetric losses, model files, CLI, evaluate."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from terrain_speed.artifacts import sha256_file
from terrain_speed.cli import app
from terrain_speed.data.labels import read_json
from terrain_speed.learning import model_files as mf
from terrain_speed.learning import speed_models as sm
from terrain_speed.learning import train
from terrain_speed.learning import training_data as td
from terrain_speed.learning.network_specs import SPECS
from terrain_speed.learning.synthetic_labels import write_synthetic_labels

STEPS = 400  # enough to fit the synthetic labels' shape; keeps the module to seconds


@pytest.fixture(scope="module")
def labels_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_synthetic_labels(tmp_path_factory.mktemp("labels"), seed=0)


@pytest.fixture(scope="module")
def cli_models(labels_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A model set trained by the `train` command."""
    out = tmp_path_factory.mktemp("cli") / "models"
    result = CliRunner().invoke(
        app,
        [
            "train",
            str(labels_dir),
            "--out",
            str(out),
            "--seed",
            "3",
            "--steps",
            str(STEPS),
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    assert set(json.loads(result.stdout)["networks"]) == set(mf.NETWORK_NAMES)
    return out


def test_same_labels_and_seed_give_identical_files(
    labels_dir: Path, cli_models: Path, tmp_path: Path
) -> None:
    train.train_all(labels_dir, tmp_path / "again", train.TrainSettings(seed=3, steps=STEPS))
    files = sorted(p.name for p in cli_models.iterdir())
    assert files == sorted(p.name for p in (tmp_path / "again").iterdir())
    assert len(files) == 2 * len(mf.NETWORK_NAMES) + 1
    for f in files:
        assert (cli_models / f).read_bytes() == (tmp_path / "again" / f).read_bytes(), f


def test_another_seed_gives_other_weights(labels_dir: Path, cli_models: Path) -> None:
    other = train.train_network(
        "uphill", td.load_labels(labels_dir), train.TrainSettings(seed=4, steps=STEPS)
    )
    with np.load(cli_models / "uphill.npz") as z:
        assert not np.array_equal(z["w1"], other.weights["w1"])


def test_metadata_records_how_the_model_was_made(labels_dir: Path, cli_models: Path) -> None:
    labels = td.load_labels(labels_dir)
    for name in mf.NETWORK_NAMES:
        meta = json.loads((cli_models / f"{name}.json").read_text())
        assert meta["format_version"] == mf.FORMAT_VERSION
        assert meta["inputs"] == list(mf.NETWORK_INPUTS[name]) and len(meta["units"]) == 3
        assert meta["npz_sha256"] == sha256_file(cli_models / f"{name}.npz")
        assert meta["labels_sha256"] == {f: sha256_file(labels_dir / f) for f in td.LABEL_FILES}
        assert (
            meta["labels_provenance"]["flat_labels.parquet"]["source_provenance_hash"]
            == "synthetic-0"
        )
        assert meta["training"]["seed"] == 3 and meta["training"]["steps"] == STEPS
        assert meta["architecture"]["hidden"] == SPECS[name].hidden
        assert meta["input_noise_std"] == train.TrainSettings().noise_std(name)
        assert meta["metrics"]["rows"] == meta["training"]["rows"] > 0
        x_raw, _ = td.network_data(name, labels)
        assert meta["domain"]["mu"] == [
            x_raw[:, mf.NETWORK_INPUTS[name].index("mu")].min(),
            x_raw[:, mf.NETWORK_INPUTS[name].index("mu")].max(),
        ]
    assert (cli_models / "lookahead.json").read_bytes() == (
        labels_dir / "lookahead.json"
    ).read_bytes()
    assert (
        json.loads((cli_models / "traversability.json").read_text())["architecture"]["hidden"] == 24
    )


def test_saved_network_predicts_what_was_trained(labels_dir: Path, cli_models: Path) -> None:
    labels = td.load_labels(labels_dir)
    trained = train.train_network("flat", labels, train.TrainSettings(seed=3, steps=STEPS))
    loaded = sm.LearnedSpeedModels.load(cli_models).networks["flat"]
    x_raw, _ = td.network_data("flat", labels)
    np.testing.assert_allclose(loaded.point(x_raw), trained.network.point(x_raw), atol=1e-12)
    assert np.all((loaded.point(x_raw) >= 0.2) & (loaded.point(x_raw) <= 2.0))


def test_flat_feasible_learns_where_no_speed_is_safe(labels_dir: Path, cli_models: Path) -> None:
    """The synthetic labels have no safe speed for turns of 60 deg or more at delta 0.3 m."""
    labels = td.load_labels(labels_dir)
    x_raw, y = td.network_data("flat_feasible", labels)
    assert set(np.unique(y)) == {0.0, 1.0} and int(np.sum(y == 0.0)) == 40
    models = sm.LearnedSpeedModels.load(cli_models)
    assert models.flat_feasible(0.5, math.radians(90), 0.3) < 0.5
    assert models.flat_feasible(0.5, math.radians(90), 1.0) > 0.5
    assert models.flat_feasible(0.5, math.radians(15), 0.3) > 0.5
    assert models.flat_feasible(0.5, math.radians(90), 0.1) < 0.5  # clamped to the 0.3 edge
    meta = models.networks["flat_feasible"].metadata
    assert meta["metrics"]["false_positives"] + meta["metrics"]["false_negatives"] <= 2


def _unsafe_share(name: str, labels: td.Labels, weight: float) -> float:
    t = train.train_network(
        name, labels, train.TrainSettings(steps=STEPS, unsafe_error_weight=weight)
    )
    x_raw, y = td.network_data(name, labels)
    pred = t.network.point(x_raw)
    return float(np.mean(pred > y + 1e-6) if name == "flat" else np.mean(pred < y - 1e-6))


@pytest.mark.parametrize("name", ["flat", "uphill"])
def test_asymmetric_loss_moves_predictions_to_the_safe_side(labels_dir: Path, name: str) -> None:
    """Weighting unsafe errors 30x cuts the share of unsafe point predictions (over for flat,
    under for uphill) against the symmetric MSE."""
    labels = td.load_labels(labels_dir)
    symmetric, asymmetric = _unsafe_share(name, labels, 1.0), _unsafe_share(name, labels, 30.0)
    assert asymmetric < symmetric


def test_missing_or_corrupt_labels_fail_clearly(labels_dir: Path, tmp_path: Path) -> None:
    for f in td.LABEL_FILES:
        (tmp_path / f).write_bytes((labels_dir / f).read_bytes())
    (tmp_path / "ramp_labels.parquet").unlink()
    data = bytearray((tmp_path / "flat_labels.parquet").read_bytes())
    (tmp_path / "flat_labels.parquet").write_bytes(bytes(data[: len(data) // 2]))
    with pytest.raises(td.TrainingError) as err:
        td.load_labels(tmp_path)
    text = str(err.value)
    assert "ramp_labels.parquet: (file): no such file" in text
    assert "flat_labels.parquet" in text
    result = CliRunner().invoke(app, ["train", str(tmp_path), "--out", str(tmp_path / "m")])
    assert result.exit_code == 2
    assert "error:" in result.stderr and "ramp_labels.parquet" in result.stderr
    assert not (tmp_path / "m").exists()


def test_evaluate_reports_the_issue_keys(
    cli_models: Path, labels_dir: Path, tmp_path: Path
) -> None:
    result = CliRunner().invoke(
        app, ["evaluate", str(cli_models), str(labels_dir), "--out", str(tmp_path), "--json"]
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    for key in (
        "flat_unsafe_raw",
        "flat_unsafe_adjusted",
        "downhill_unsafe_adjusted",
        "uphill_unsafe_adjusted",
        "uphill_max_unsafe_adjusted",
        "uphill_max_unsafe_raw",
        "traversability_cv_error",
    ):
        assert 0.0 <= report[key] <= 1.0, key
    assert report["labels_match_training"] is True
    n = report["traversability_rows"]
    assert 0 <= report["traversability_fp"] + report["traversability_fn"] <= n
    assert read_json(tmp_path / "evaluation.json")["flat_rows"] == report["flat_rows"] == 420
    assert report["flat_rows_measured_zero"] == 40  # delta 0.3 m, turns of 60-165 deg
    assert 0.0 <= report["flat_feasible_cv_error"] <= 1.0
    names = {Path(fig).name for fig in report["figures"]}
    assert {"fig7_traversability.png", "fig_flat_feasible.png"} <= names
    for fig in report["figures"]:
        assert Path(fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_evaluate_missing_models_fails_clearly(labels_dir: Path, tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["evaluate", str(tmp_path / "none"), str(labels_dir)])
    assert result.exit_code == 2
    assert "none: (directory): no such directory" in result.stderr
