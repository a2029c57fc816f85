"""A kind of trial as one record: its set-up, its grid, the columns that name one trial, how
to build and run a trial from a grid row, and how its rows count as failures.

Each kind's module (`flat`, `ramp`, `stopping`, `patch`, `arc`) defines its record once;
`registry.KINDS` lists them. The data layer reads sweeps, resume keys, schemas and
provenance from these records and keeps no per-kind table of its own.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, Protocol

from terrain_speed.sim.loop import LoopParams

Row = Mapping[str, Any]  # one trial's inputs, or its whole row (inputs and metrics)


class Grid(Protocol):
    """A trial grid: a frozen dataclass whose tuple fields are swept, the others fixed."""

    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

    def trials(self) -> list[dict[str, float]]:
        """Returns the trial inputs in grid order."""
        ...


def no_problems(where: str, values: Mapping[str, Any]) -> list[str]:
    """Returns no problems (a kind whose fields need no check beyond their ranges)."""
    return []


def no_defaults() -> dict[str, Any]:
    """Returns no runner settings (a kind whose runner takes none beyond its set-up's)."""
    return {}


@dataclasses.dataclass(frozen=True)
class TrialKind:
    """One kind of trial, everything a sweep needs to know about it."""

    name: str
    setup: type[Any]  # the trial dataclass; its field defaults are recorded in provenance
    grid: type[Grid]
    input_columns: tuple[str, ...]  # identify a trial (the resume key) and lead its row
    build: Callable[[Row], Any]  # the trial of a grid row
    run: Callable[[Any, Grid, LoopParams], dict[str, Any]]  # (trial, grid, loop) -> metrics
    failed: Callable[[], dict[str, Any]]  # the metric columns of a trial that raised
    failure_causes: tuple[str, ...]  # every cause `failure_cause` names, and "error"
    failure_cause: Callable[[Row], str | None]  # a finished row's cause (None: it succeeded)
    # (field, lo, hi): every value of the grid field must lie in [lo, hi]
    ranges: tuple[tuple[str, float, float], ...] = ()
    check: Callable[[str, Mapping[str, Any]], list[str]] = no_problems  # further field checks
    runner_defaults: Callable[[], dict[str, Any]] = no_defaults  # for provenance
    seeded: bool = True  # rows carry a per-trial seed
    outcome_column: str = "success"  # True where the trial succeeded
    sim_time_column: str = "time_s"  # simulated seconds of the trial
    for_models: bool = False  # the speed models are trained on this kind's sweeps

    def run_row(self, row: Row, grid: Grid, loop: LoopParams) -> dict[str, Any]:
        """Builds the trial of a grid row, runs it and returns its metric columns."""
        return self.run(self.build(row), grid, loop)

    def setup_defaults(self) -> dict[str, Any]:
        """Returns the set-up's fixed settings (leg lengths, thresholds) for provenance."""
        out: dict[str, Any] = {
            f.name: f.default
            for f in dataclasses.fields(self.setup)
            if f.default is not dataclasses.MISSING
        }
        return {**out, **self.runner_defaults()}
