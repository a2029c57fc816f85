"""What decides a sweep's outcomes, hashed: the grid, the vehicle, physics, loop, pursuit and
trial settings, and the MuJoCo version; and the keys and seeds of single trials.

A sweep resumes only chunks, and a label or model file names only sweeps, of the same
provenance hash.
"""

from __future__ import annotations

import dataclasses
import hashlib
from typing import Any

import mujoco

from terrain_speed.data.grids import grid_dict
from terrain_speed.data.store import canonical_json
from terrain_speed.sim.loop import LoopParams
from terrain_speed.sim.scene import PhysicsParams
from terrain_speed.trials.kind import Grid
from terrain_speed.trials.registry import KINDS
from terrain_speed.vehicle.jackal import VehicleParams
from terrain_speed.vehicle.pursuit import PursuitParams

# Sweeps record no per-tick traces: the outcome metrics do not depend on them.
SWEEP_LOOP = LoopParams(record_traces=False)


def provenance(kind: str, grid: Grid) -> dict[str, Any]:
    """Returns everything that decides a sweep's outcomes (hashed by `provenance_hash`)."""
    vehicle = VehicleParams()
    return {
        "kind": kind,
        "grid": grid_dict(grid),
        "vehicle": vehicle.description(),  # its parameters and the tyre shape
        "vehicle_hash": vehicle.hash(),
        "physics": dataclasses.asdict(PhysicsParams()),
        "loop": dataclasses.asdict(SWEEP_LOOP),
        "pursuit": dataclasses.asdict(PursuitParams()),
        "trial_defaults": KINDS[kind].setup_defaults(),
        "mujoco_version": mujoco.__version__,
    }


def provenance_hash(kind: str, grid: Grid) -> str:
    """Returns a stable hash of the grid and every setting that decides the outcomes."""
    return hashlib.sha256(canonical_json(provenance(kind, grid))).hexdigest()[:16]


def trial_key(kind: str, inputs: dict[str, Any]) -> tuple[float, ...]:
    """Returns the inputs that identify a trial (resume key)."""
    return tuple(float(inputs[c]) for c in KINDS[kind].input_columns)


def trial_seed(kind: str, inputs: dict[str, Any]) -> int:
    """Returns a per-trial seed derived from the trial's inputs (provenance; MuJoCo is
    deterministic, so no trial draws random numbers today)."""
    digest = hashlib.sha256(canonical_json([kind, list(trial_key(kind, inputs))])).digest()
    return int.from_bytes(digest[:4], "big")
