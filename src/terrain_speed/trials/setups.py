"""The trial set-ups under the name earlier code imports them by; each kind now lives in its
own module (`flat`, `ramp`, `patch`, `arc`, `stopping`) and `terrain_speed.trials` exports
them all."""

from __future__ import annotations

from terrain_speed.trials import (
    ArcTrial,
    FlatTrial,
    PatchTrial,
    RampTrial,
    StoppingResult,
    StoppingTrial,
    run_stopping_trial,
    run_trial,
)

__all__ = [
    "ArcTrial",
    "FlatTrial",
    "PatchTrial",
    "RampTrial",
    "StoppingResult",
    "StoppingTrial",
    "run_stopping_trial",
    "run_trial",
]
