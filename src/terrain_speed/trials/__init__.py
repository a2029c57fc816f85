"""The data-collection trials: the paper's two (sections V-B-1 and V-C-1), the stopping trial
behind Table I, and two flat trials of ours: the corner on a patch, and the turn as an arc.

One module per kind defines its set-up, its grid, its input columns and how a grid row
becomes a run; `registry.KINDS` lists the kinds. The flat, patch and arc trials run on open
ground (no walls) and record the maximum deviation, so one run can be judged against any
delta up to the run's own.
"""

from __future__ import annotations

from terrain_speed.trials.arc import ArcGrid, ArcTrial
from terrain_speed.trials.flat import FlatGrid, FlatTrial
from terrain_speed.trials.kind import Grid, TrialKind
from terrain_speed.trials.patch import PatchGrid, PatchTrial
from terrain_speed.trials.ramp import RampGrid, RampTrial
from terrain_speed.trials.registry import KINDS
from terrain_speed.trials.runner import run_trial
from terrain_speed.trials.stopping import (
    StoppingGrid,
    StoppingResult,
    StoppingTrial,
    run_stopping_trial,
)

__all__ = [
    "KINDS",
    "ArcGrid",
    "ArcTrial",
    "FlatGrid",
    "FlatTrial",
    "Grid",
    "PatchGrid",
    "PatchTrial",
    "RampGrid",
    "RampTrial",
    "StoppingGrid",
    "StoppingResult",
    "StoppingTrial",
    "TrialKind",
    "run_stopping_trial",
    "run_trial",
]
