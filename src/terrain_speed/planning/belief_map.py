"""The map the planner senses its terrain on: the robot's map with a planning mu per surface.

Where the traction estimator's belief departs from the map (a surface felt to be more
slippery, an unknown surface), its readings answer the planning mu of that surface; elsewhere
they are the map's own (with whatever noise its sensor adds). `GroundBelief` keeps the
estimator and those planning mus for one run.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from terrain_speed.control.controller import Observation
from terrain_speed.planning.settings import EstimatorSettings
from terrain_speed.planning.traction import SOURCE_MAP, Belief, TractionEstimator
from terrain_speed.world.course_map import CourseMap


def surface_mus(course: CourseMap) -> list[float]:
    """Returns the map's mu per surface (nan: unknown), the floor first."""
    return [course.friction.surface_mu(k) for k in range(course.friction.surfaces)]


class BeliefMap:
    """A `CourseMap` whose friction readings on some surfaces are the planning mu."""

    def __init__(self, course: CourseMap, overrides: dict[int, float]):
        self._course = course
        self.overrides = dict(overrides)  # surface -> planning mu

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns mu at the points: the planning mu on overridden surfaces, else the map's."""
        mu = np.asarray(self._course.friction_at(x_m, y_m), dtype=float)
        if not self.overrides:
            return mu
        surface = self._course.surface_at(x_m, y_m)
        for k, value in self.overrides.items():
            mu = np.where(surface == k, value, mu)
        return mu

    def __getattr__(self, name: str) -> Any:
        return getattr(self._course, name)


def unknown_overrides(course: CourseMap, unknown_mu: float) -> dict[int, float]:
    """Returns the overrides before anything is felt: `unknown_mu` on every unknown surface."""
    return {k: unknown_mu for k, mu in enumerate(surface_mus(course)) if math.isnan(mu)}


class GroundBelief:
    """What a planner believes of the ground: the traction estimator (if enabled) and the
    planning mu of every surface the belief departs from the map on."""

    def __init__(self, course: CourseMap, settings: EstimatorSettings, dt_s: float):
        self.course = course
        self.settings = settings
        self.overrides = unknown_overrides(course, settings.unknown_mu)
        self.estimator = (
            TractionEstimator(settings, surface_mus(course), dt_s) if settings.enabled else None
        )
        self.belief: Belief | None = None  # on the surface under the vehicle, this tick
        self.surface = 0

    def view(self) -> CourseMap | BeliefMap:
        """Returns the map to sense the terrain on: the map as believed."""
        return BeliefMap(self.course, self.overrides) if self.overrides else self.course

    def feel(self, obs: Observation, surface: int) -> list[str]:
        """Takes the tick's readings with the vehicle on `surface`; returns one event per
        surface whose planning mu moved by `resense_ratio` (then the terrain is sensed anew)."""
        est = self.estimator
        if est is None:
            return []
        est.update(obs, surface)
        self.belief, self.surface = est.belief(surface), surface
        ratio, events = self.settings.resense_ratio, []
        for k, map_mu in enumerate(est.map_mus):
            planned = self.overrides.get(k, map_mu)
            b = self.belief if k == surface else est.belief(k)
            if not (b.planning_mu > planned * ratio or b.planning_mu * ratio < planned):
                continue
            if b.source == SOURCE_MAP:
                self.overrides.pop(k, None)
            else:
                self.overrides[k] = b.planning_mu
            events.append(
                f"t={obs.time_s:.2f} s: surface {k} planned at mu={b.planning_mu:.3g} "
                f"({b.source}; map {map_mu:g})"
            )
        return events

    def probe_share(self) -> float:
        """Returns the multiple of the traction limit speed-ups on the surface under the
        vehicle rise at (1: no probe)."""
        return 1.0 if self.estimator is None else self.estimator.probe_share(self.surface)

    def steering_lost(self) -> bool:
        """Returns whether the body fails to turn as commanded (False: no estimator)."""
        return self.estimator is not None and self.estimator.steering_lost()

    def fields(self) -> tuple[float, float, str]:
        """Returns the trace's belief columns for this tick."""
        b = self.belief
        return (math.nan, math.nan, "") if b is None else (b.planning_mu, b.bound_mu, b.source)
