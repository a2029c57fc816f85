"""Evaluating a model set against labels: unsafe shares, margins, traversability CV, Fig. 7/8.

- flat and downhill: share of predictions above the measured max safe speed (unsafe), for the
  noiseless ("raw") prediction and for the K-sample mean - 2 sigma ("adjusted", section V-D),
  and the mean margin given away (measured - adjusted where the adjusted one is slower);
- uphill: the same against the measured min safe speed, below it being unsafe;
- uphill_max (beyond the paper): as downhill, against the climbs' measured max safe speed;
- traversability: false positives and negatives on the training points (section V-C-2: the
  paper had one of each over 161 points) and the error share under k-fold cross-validation;
- flat_feasible (beyond the paper): the same, against whether any tested speed was safe;
- figures (`evaluation_figures`): Fig. 7 (traversability, data vs prediction) and Fig. 8
  (noisy predictions, raw and adjusted, against the data).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.data.labels import write_json
from terrain_speed.learning.model_files import NETWORK_NAMES
from terrain_speed.learning.network import Network, adjust_samples
from terrain_speed.learning.network_specs import RAMP_SIGN, SPECS
from terrain_speed.learning.speed_models import LearnedSpeedModels, UncertaintySettings
from terrain_speed.learning.train import TrainSettings, fit_rows
from terrain_speed.learning.training_data import (
    Labels,
    flat_speed_rows,
    load_labels,
    network_data,
)

REPORT_FILE = "evaluation.json"
FIG7_FILE = "fig7_traversability.png"
FIG8_FLAT_FILE = "fig8_flat.png"
FIG8_RAMP_FILE = "fig8_ramps.png"
FIG_FEASIBLE_FILE = "fig_flat_feasible.png"
Classified = tuple[np.ndarray, np.ndarray, np.ndarray]  # raw inputs (N, 3), truth, prediction
# A prediction counts as above (below) a measured speed only beyond float noise of the grid.
_TOL_MPS = 1e-6


@dataclasses.dataclass(frozen=True)
class EvaluateSettings:
    """How an evaluation is run."""

    cv_folds: int = 5  # k of the k-fold cross-validation of the two classifiers
    seed: int = 0  # seeds the noise of the K-sample predictions and the fold split
    uncertainty: UncertaintySettings = UncertaintySettings()


@dataclasses.dataclass(frozen=True)
class SpeedCheck:
    """Predictions of one speed network on its label rows."""

    x_raw: np.ndarray  # (N, 3) raw inputs
    measured_mps: np.ndarray  # (N,) the label (not clipped to the output range)
    raw_mps: np.ndarray  # (N,) noiseless prediction
    samples_mps: np.ndarray  # (N, K) noisy predictions
    adjusted_mps: np.ndarray  # (N,) mean -/+ m sigma, clipped to the output range
    side: float  # -1: over-prediction unsafe (max speed); +1: under-prediction unsafe

    def unsafe(self, pred: np.ndarray) -> np.ndarray:
        """Returns which predictions lie on the unsafe side of the measured speed."""
        if self.side < 0:
            return pred > self.measured_mps + _TOL_MPS
        return pred < self.measured_mps - _TOL_MPS

    def summary(self, prefix: str) -> dict[str, Any]:
        """Returns the shares and margins of this check under `prefix`_ keys."""
        given_away = np.maximum(0.0, self.side * (self.adjusted_mps - self.measured_mps))
        # A row whose measured speed is 0.0 (even the slowest tested speed failed: for flat
        # runs, pure pursuit's corner cut alone breaks a tight delta) has no safe prediction:
        # the unsafe shares are over the rows where one exists, the others are counted apart.
        possible = self.measured_mps > 0.0
        return {
            f"{prefix}_rows": int(len(self.measured_mps)),
            f"{prefix}_unsafe_raw": _share(self.unsafe(self.raw_mps)[possible]),
            f"{prefix}_unsafe_adjusted": _share(self.unsafe(self.adjusted_mps)[possible]),
            f"{prefix}_unsafe_adjusted_all_rows": _share(self.unsafe(self.adjusted_mps)),
            f"{prefix}_margin_mps": round(float(np.mean(given_away)), 4)
            if len(given_away)
            else 0.0,
            f"{prefix}_mae_raw_mps": round(
                float(np.mean(np.abs(self.raw_mps - self.measured_mps))), 4
            )
            if len(self.measured_mps)
            else 0.0,
        }


def _share(flags: np.ndarray) -> float:
    return round(float(np.mean(flags)), 4) if len(flags) else 0.0


def _measured(name: str, labels: Labels) -> tuple[np.ndarray, np.ndarray]:
    """Returns a network's raw inputs and its labels as measured (0.0 kept, not clipped)."""
    x_raw, _ = network_data(name, labels)
    if name == "flat":
        keep = flat_speed_rows(labels)
        return x_raw, labels.flat["max_safe_speed_mps"][keep].astype(np.float64)
    r = labels.ramp
    sign = RAMP_SIGN[name]
    col = SPECS[name].target
    keep = (np.sign(r["angle_rad"]) == sign) & r["traversable"].astype(bool) & np.isfinite(r[col])
    return x_raw, r[col][keep].astype(np.float64)


def speed_check(net: Network, name: str, labels: Labels, settings: EvaluateSettings) -> SpeedCheck:
    """Runs one speed network on its label rows, raw and K-sample adjusted."""
    x_raw, measured = _measured(name, labels)
    side = -1.0 if SPECS[name].unsafe_side == "over" else 1.0
    rng = np.random.default_rng([settings.seed, NETWORK_NAMES.index(name)])
    u = settings.uncertainty
    samples = net.samples(x_raw, u.samples, rng)  # (N, K)
    adjusted, _, _ = adjust_samples(net, samples, u.std_multiple, side)
    return SpeedCheck(x_raw, measured, net.point(x_raw), samples, adjusted, side)


def traversable_prob(
    net: Network, x_raw: np.ndarray, k: int, rng: np.random.Generator
) -> np.ndarray:
    """Returns the mean probability over K noisy copies per row, as `ramp_traversable` (and
    `flat_feasible`) do."""
    return net.samples(x_raw, k, rng).mean(axis=1)


def classifier_check(
    net: Network, name: str, labels: Labels, settings: EvaluateSettings
) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray]:
    """Returns a classifier's false positives/negatives on its label rows (K-sample mean
    probability >= 0.5 as positive), with its raw inputs, truth and prediction."""
    x_raw, y = network_data(name, labels)
    rng = np.random.default_rng([settings.seed, NETWORK_NAMES.index(name)])
    pred = traversable_prob(net, x_raw, settings.uncertainty.samples, rng) >= 0.5
    truth = y >= 0.5
    report = {
        f"{name}_rows": int(len(y)),
        f"{name}_fp": int(np.sum(pred & ~truth)),
        f"{name}_fn": int(np.sum(~pred & truth)),
    }
    return report, x_raw, truth, pred


def cross_validate_classifier(
    name: str,
    labels: Labels,
    train_settings: TrainSettings,
    settings: EvaluateSettings,
) -> dict[str, Any]:
    """Returns k-fold CV errors of a classifier network (traversability, or flat_feasible;
    retrained per fold), keyed `{name}_cv_*`."""
    x_raw, y = network_data(name, labels)
    n = len(y)
    folds = np.array_split(
        np.random.default_rng(settings.seed).permutation(n), min(settings.cv_folds, n)
    )
    predicted = np.zeros(n, bool)
    rng = np.random.default_rng([settings.seed, 99])
    for i, held in enumerate(folds):
        mask = np.ones(n, bool)
        mask[held] = False
        net, _, _, _ = fit_rows(name, x_raw, y, train_settings, labels, mask, fold=i + 1)
        predicted[held] = (
            traversable_prob(net, x_raw[held], settings.uncertainty.samples, rng) >= 0.5
        )
    truth = y >= 0.5
    errors = predicted != truth
    return {
        f"{name}_cv_folds": len(folds),
        f"{name}_cv_fp": int(np.sum(predicted & ~truth)),
        f"{name}_cv_fn": int(np.sum(~predicted & truth)),
        f"{name}_cv_error": _share(errors),
    }


def _train_settings_of(net: Network) -> TrainSettings:
    """Returns the training settings recorded in a model file (CV retrains with the same)."""
    recorded = net.metadata.get("training", {})
    fields = {f.name for f in dataclasses.fields(TrainSettings)}
    return TrainSettings(**{k: v for k, v in recorded.items() if k in fields})


def evaluate(
    models_dir: Path | None,
    labels_dir: Path,
    out_dir: Path | None = None,
    settings: EvaluateSettings | None = None,
) -> dict[str, Any]:
    """Evaluates a model set on a labels directory; writes the report and figures to `out_dir`."""
    settings = settings or EvaluateSettings()
    models = LearnedSpeedModels.load(models_dir, settings.uncertainty)
    labels = load_labels(labels_dir)
    report: dict[str, Any] = {
        "models_dir": str(models.source),
        "labels_dir": str(labels.directory),
        # False: these labels are not the ones the models were trained on (a hold-out test).
        "labels_match_training": models.networks["flat"].metadata.get("labels_sha256")
        == labels.sha256,
        "samples": settings.uncertainty.samples,
        "std_multiple": settings.uncertainty.std_multiple,
    }
    checks = {
        n: speed_check(models.networks[n], n, labels, settings)
        for n in ("flat", "downhill", "uphill", "uphill_max")
    }
    for n, c in checks.items():
        report |= c.summary(n)
    report["flat_rows_measured_zero"] = int(np.sum(checks["flat"].measured_mps <= 0.0))

    trav = models.networks["traversability"]
    trav_report, x_raw, truth, pred = classifier_check(trav, "traversability", labels, settings)
    report |= trav_report
    report |= cross_validate_classifier(
        "traversability", labels, _train_settings_of(trav), settings
    )
    feas = models.networks["flat_feasible"]
    feas_report, x_f, truth_f, pred_f = classifier_check(feas, "flat_feasible", labels, settings)
    report |= feas_report
    report |= cross_validate_classifier("flat_feasible", labels, _train_settings_of(feas), settings)
    report["targets"] = {
        "flat_unsafe_adjusted_max": 0.02,
        "downhill_unsafe_adjusted_max": 0.02,
        # Beyond the targets: the climb's upper bound is held to the downhill's.
        "uphill_max_unsafe_adjusted_max": 0.02,
        "traversability_cv_error_max": 0.03,
        "met": bool(
            report["flat_unsafe_adjusted"] <= 0.02
            and report["downhill_unsafe_adjusted"] <= 0.02
            and report["uphill_max_unsafe_adjusted"] <= 0.02
            and report["traversability_cv_error"] <= 0.03
        ),
    }
    if out_dir is not None:
        out_dir = Path(out_dir)
        from terrain_speed.learning.evaluation_figures import write_figures  # matplotlib

        figures = write_figures(out_dir, checks, (x_raw, truth, pred), (x_f, truth_f, pred_f))
        report["figures"] = [str(p) for p in figures]
        write_json(out_dir / REPORT_FILE, report)
    return report
