"""One trained network at run time: its weights and normalisation, batched noisy outputs
(section V-D), and the fast sampler behind single queries.

Each network is a single tanh hidden layer whose output is a scaled sigmoid. Numpy only.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np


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


class Sampler:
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
