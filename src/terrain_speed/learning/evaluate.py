"""Evaluating a model set against labels: unsafe shares, margins, traversability CV, Fig. 7/8.

- flat and downhill: share of predictions above the measured max safe speed (unsafe), for the
  noiseless ("raw") prediction and for the K-sample mean - 2 sigma ("adjusted", section V-D),
  and the mean margin given away (measured - adjusted where the adjusted one is slower);
- uphill: the same against the measured min safe speed, below it being unsafe;
- uphill_max (beyond the paper): as downhill, against the climbs' measured max safe speed;
- traversability: false positives and negatives on the training points (section V-C-2: the
  paper had one of each over 161 points) and the error share under k-fold cross-validation;
- flat_feasible (beyond the paper): the same, against whether any tested speed was safe;
- figures: Fig. 7 (traversability, data vs prediction) and Fig. 8 (noisy predictions, raw
  and adjusted, against the data).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from terrain_speed.data.labels import write_json
from terrain_speed.learning import speed_models as sm
from terrain_speed.learning import train

REPORT_FILE = "evaluation.json"
FIG7_FILE = "fig7_traversability.png"
FIG8_FLAT_FILE = "fig8_flat.png"
FIG8_RAMP_FILE = "fig8_ramps.png"
FIG_FEASIBLE_FILE = "fig_flat_feasible.png"
# A prediction counts as above (below) a measured speed only beyond float noise of the grid.
_TOL_MPS = 1e-6


@dataclasses.dataclass(frozen=True)
class EvaluateSettings:
    """How an evaluation is run."""

    cv_folds: int = 5  # k of the k-fold cross-validation of the two classifiers
    seed: int = 0  # seeds the noise of the K-sample predictions and the fold split
    uncertainty: sm.UncertaintySettings = sm.UncertaintySettings()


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


def _measured(name: str, labels: train.Labels) -> tuple[np.ndarray, np.ndarray]:
    """Returns a network's raw inputs and its labels as measured (0.0 kept, not clipped)."""
    x_raw, _ = train.network_data(name, labels)
    if name == "flat":
        keep = train.flat_speed_rows(labels)
        return x_raw, labels.flat["max_safe_speed_mps"][keep].astype(np.float64)
    r = labels.ramp
    sign = train.RAMP_SIGN[name]
    col = train.SPECS[name].target
    keep = (np.sign(r["angle_rad"]) == sign) & r["traversable"].astype(bool) & np.isfinite(r[col])
    return x_raw, r[col][keep].astype(np.float64)


def speed_check(
    net: sm.Network, name: str, labels: train.Labels, settings: EvaluateSettings
) -> SpeedCheck:
    """Runs one speed network on its label rows, raw and K-sample adjusted."""
    x_raw, measured = _measured(name, labels)
    side = -1.0 if train.SPECS[name].unsafe_side == "over" else 1.0
    rng = np.random.default_rng([settings.seed, sm.NETWORK_NAMES.index(name)])
    u = settings.uncertainty
    samples = net.samples(x_raw, u.samples, rng)  # (N, K)
    adjusted, _, _ = sm.adjust_samples(net, samples, u.std_multiple, side)
    return SpeedCheck(x_raw, measured, net.point(x_raw), samples, adjusted, side)


def traversable_prob(
    net: sm.Network, x_raw: np.ndarray, k: int, rng: np.random.Generator
) -> np.ndarray:
    """Returns the mean probability over K noisy copies per row, as `ramp_traversable` (and
    `flat_feasible`) do."""
    return net.samples(x_raw, k, rng).mean(axis=1)


def classifier_check(
    net: sm.Network, name: str, labels: train.Labels, settings: EvaluateSettings
) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray]:
    """Returns a classifier's false positives/negatives on its label rows (K-sample mean
    probability >= 0.5 as positive), with its raw inputs, truth and prediction."""
    x_raw, y = train.network_data(name, labels)
    rng = np.random.default_rng([settings.seed, sm.NETWORK_NAMES.index(name)])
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
    labels: train.Labels,
    train_settings: train.TrainSettings,
    settings: EvaluateSettings,
) -> dict[str, Any]:
    """Returns k-fold CV errors of a classifier network (traversability, or flat_feasible;
    retrained per fold), keyed `{name}_cv_*`."""
    x_raw, y = train.network_data(name, labels)
    n = len(y)
    folds = np.array_split(
        np.random.default_rng(settings.seed).permutation(n), min(settings.cv_folds, n)
    )
    predicted = np.zeros(n, bool)
    rng = np.random.default_rng([settings.seed, 99])
    for i, held in enumerate(folds):
        mask = np.ones(n, bool)
        mask[held] = False
        net, _, _, _ = train.fit_rows(name, x_raw, y, train_settings, labels, mask, fold=i + 1)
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


def _train_settings_of(net: sm.Network) -> train.TrainSettings:
    """Returns the training settings recorded in a model file (CV retrains with the same)."""
    recorded = net.metadata.get("training", {})
    fields = {f.name for f in dataclasses.fields(train.TrainSettings)}
    return train.TrainSettings(**{k: v for k, v in recorded.items() if k in fields})


def evaluate(
    models_dir: Path | None,
    labels_dir: Path,
    out_dir: Path | None = None,
    settings: EvaluateSettings | None = None,
) -> dict[str, Any]:
    """Evaluates a model set on a labels directory; writes the report and figures to `out_dir`."""
    settings = settings or EvaluateSettings()
    models = sm.LearnedSpeedModels.load(models_dir, settings.uncertainty)
    labels = train.load_labels(labels_dir)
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
        figures = write_figures(out_dir, checks, (x_raw, truth, pred), (x_f, truth_f, pred_f))
        report["figures"] = [str(p) for p in figures]
        write_json(out_dir / REPORT_FILE, report)
    return report


# --- figures ----------------------------------------------------------------------------------


Classified = tuple[np.ndarray, np.ndarray, np.ndarray]  # raw inputs (N, 3), truth, prediction


def _classifier_figure(
    path: Path,
    rows: Classified,
    panel: tuple[int, str],
    xy: tuple[int, int],
    names: tuple[str, str, str, str],
    title: str,
    x_scale: float = 1.0,
    log_y: bool = False,
) -> None:
    """Writes data (top) vs prediction (bottom) of a classifier, one column per value of input
    `panel` (index, label), input columns `xy` on the axes (x times `x_scale`, y on a log axis
    if `log_y`); `names`: x label, y label, positive, negative."""
    import matplotlib.pyplot as plt

    x_raw, truth, pred = rows
    col, label = panel
    values = sorted(set(x_raw[:, col].tolist()))
    fig, axes = plt.subplots(
        2, len(values), figsize=(4 * len(values), 7), squeeze=False, sharex=True, sharey=True
    )
    px, py = x_raw[:, xy[0]] * x_scale, x_raw[:, xy[1]]
    for j, value in enumerate(values):
        in_panel = np.isclose(x_raw[:, col], value)
        for i, (flags, what) in enumerate(((truth, "data"), (pred, "prediction"))):
            ax = axes[i, j]
            for ok, marker, colour, name in (
                (True, "o", "tab:green", names[2]),
                (False, "x", "tab:red", names[3]),
            ):
                sel = in_panel & (flags == ok)
                ax.scatter(px[sel], py[sel], marker=marker, c=colour, label=name)
            if i == 1:
                wrong = in_panel & (pred != truth)
                ax.scatter(
                    px[wrong], py[wrong], s=180, facecolors="none", edgecolors="k",
                    label="misclassified",
                )  # fmt: skip
            ax.set_title(f"{what}, {label} = {value:g}")
            ax.set_xlabel(names[0])
            ax.set_ylabel(names[1])
            if log_y:
                ax.set_yscale("log")
    axes[1, 0].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(_tmp(path), dpi=90, format="png")
    plt.close(fig)
    _commit(path)


def write_figures(
    out_dir: Path,
    checks: dict[str, SpeedCheck],
    traversability: Classified,
    feasible: Classified,
) -> list[Path]:
    """Writes the Fig. 7 and Fig. 8 equivalents and the flat_feasible map as PNGs; returns
    their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [
        out_dir / FIG7_FILE,
        out_dir / FIG8_FLAT_FILE,
        out_dir / FIG8_RAMP_FILE,
        out_dir / FIG_FEASIBLE_FILE,
    ]

    # Fig. 7: traversability per mu, data (top) vs prediction (bottom), length x signed angle.
    _classifier_figure(
        paths[0], traversability, (2, "mu"), (0, 1),
        ("ramp length (m)", "ramp angle (rad)", "traversable", "not"),
        "Fig. 7 equivalent: ramp traversability, training data vs network",
    )  # fmt: skip
    # Beyond the paper: where some tested speed keeps a turn within delta, per delta up to
    # 0.5 m (above it every turn is feasible on the seed grid), turn x log10 mu.
    x_f, truth_f, pred_f = feasible
    narrow = x_f[:, 2] <= 0.5 + 1e-9
    _classifier_figure(
        paths[3], (x_f[narrow], truth_f[narrow], pred_f[narrow]), (2, "delta (m)"), (1, 0),
        ("turn (deg)", "mu", "some speed safe", "none"),
        "flat_feasible: is any tested speed safe through the turn? training data vs network",
        x_scale=math.degrees(1.0), log_y=True,
    )  # fmt: skip

    # Fig. 8 (flat): max safe speed vs turn angle per mu for two deltas.
    flat = checks["flat"]
    mus = sorted(set(flat.x_raw[:, 0].tolist()), reverse=True)
    deltas = sorted(set(flat.x_raw[:, 2].tolist()))
    show = sorted({deltas[0], deltas[-1]})
    fig, axes = plt.subplots(
        len(show), len(mus), figsize=(3.6 * len(mus), 3.2 * len(show)), squeeze=False, sharey=True
    )
    for i, d in enumerate(show):
        for j, mu in enumerate(mus):
            ax = axes[i, j]
            rows = np.isclose(flat.x_raw[:, 0], mu) & np.isclose(flat.x_raw[:, 2], d)
            turn_deg = np.degrees(flat.x_raw[rows, 1])
            order = np.argsort(turn_deg)
            k = flat.samples_mps.shape[1]
            ax.scatter(
                np.repeat(turn_deg, k),
                flat.samples_mps[rows].ravel(),
                s=4,
                c="tab:purple",
                alpha=0.4,
                label="noisy predictions",
            )
            ax.plot(
                turn_deg[order],
                flat.measured_mps[rows][order],
                "ks-",
                ms=3,
                label="measured max safe",
            )
            ax.plot(
                turn_deg[order],
                flat.adjusted_mps[rows][order],
                "-",
                c="tab:green",
                lw=2,
                label="adjusted (mean - 2 sigma)",
            )
            ax.set_title(f"mu = {mu:g}, delta = {d:g} m", fontsize=9)
            ax.set_xlabel("turn angle (deg)")
            ax.set_ylim(0, 2.1)
    axes[0, 0].set_ylabel("speed (m/s)")
    axes[0, 0].legend(loc="lower left", fontsize=7)
    fig.suptitle("Fig. 8 equivalent: flat network, noisy and adjusted predictions against the data")
    fig.tight_layout()
    fig.savefig(_tmp(paths[1]), dpi=90, format="png")
    plt.close(fig)
    _commit(paths[1])

    # Fig. 8 (ramps): predicted vs measured bound, downhill and uphill.
    names = ("downhill", "uphill", "uphill_max")
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4.5), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        c = checks[name]
        k = c.samples_mps.shape[1]
        ax.scatter(
            np.repeat(c.measured_mps, k),
            c.samples_mps.ravel(),
            s=4,
            c="tab:purple",
            alpha=0.4,
            label="noisy predictions",
        )
        ax.scatter(c.measured_mps, c.adjusted_mps, s=14, c="tab:green", label="adjusted")
        ax.plot([0, 2.1], [0, 2.1], "k--", lw=1)
        unsafe = "above" if c.side < 0 else "below"
        ax.set_title(f"{name}: unsafe {unsafe} the diagonal", fontsize=10)
        ax.set_xlabel("measured bound (m/s)")
        ax.set_ylabel("predicted bound (m/s)")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 8 equivalent: ramp speed bounds")
    fig.tight_layout()
    fig.savefig(_tmp(paths[2]), dpi=90, format="png")
    plt.close(fig)
    _commit(paths[2])
    return paths


def _tmp(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp")


def _commit(path: Path) -> None:
    _tmp(path).replace(path)
