"""The map the planner senses its terrain on: the robot's map with a planning mu per surface.

Where the traction estimator's belief departs from the map (a surface felt to be more
slippery, an unknown surface), its readings answer the planning mu of that surface; elsewhere
they are the map's own (with whatever noise its sensor adds).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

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
