"""A friction map: a floor and polygon surfaces on top of it, each with a friction or unknown.

The ground the physics simulates is one (`Course.friction_at`); what the robot is told, the
course file's optional `map` section, is another (absent, the map is the ground). A query
answers per point the friction (nan where unknown) and which surface holds the point: 0 the
floor, k the k-th zone (later zones lie on top of earlier ones).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from terrain_speed.world.course_schema import UNKNOWN, CourseSpec


def _mu(value: float | str) -> float:
    return math.nan if value == UNKNOWN else float(value)


@dataclasses.dataclass(frozen=True)
class FrictionMap:
    """Surfaces and their friction (nan: unknown); surface 0 is the floor."""

    floor_mu: float
    zones: tuple[tuple[tuple[tuple[float, float], ...], float], ...] = ()  # (polygon, mu)

    @classmethod
    def ground_of(cls, spec: CourseSpec) -> FrictionMap:
        """Returns the ground's own map: the floor and zones the physics simulates."""
        return cls(spec.friction, tuple((tuple(z.polygon), z.friction) for z in spec.zones))

    @classmethod
    def robot_of(cls, spec: CourseSpec) -> FrictionMap:
        """Returns what the robot is told: the file's `map` section, else the ground."""
        if spec.map is None:
            return cls.ground_of(spec)
        zones = tuple((tuple(z.polygon), _mu(z.friction)) for z in spec.map.zones)
        return cls(_mu(spec.map.friction), zones)

    @property
    def surfaces(self) -> int:
        """Returns how many surfaces the map has (the floor and every zone)."""
        return 1 + len(self.zones)

    def surface_mu(self, surface: int) -> float:
        """Returns the friction the map gives a surface (nan: unknown)."""
        return self.floor_mu if surface == 0 else self.zones[surface - 1][1]

    def friction_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the map's mu at the given points (nan where the map says unknown)."""
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        mu = np.full(np.broadcast(x, y).shape, self.floor_mu)
        for polygon, zone_mu in self.zones:
            inside = shapely.contains_xy(Polygon(polygon), x, y)
            mu = np.where(inside, zone_mu, mu)
        return mu

    def surface_at(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Returns the surface holding each point (0: the floor, k: zone k)."""
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        out = np.zeros(np.broadcast(x, y).shape, dtype=int)
        for k, (polygon, _) in enumerate(self.zones, start=1):
            out = np.where(shapely.contains_xy(Polygon(polygon), x, y), k, out)
        return out

    def scaled(self, factor: float, lo: float, hi: float) -> FrictionMap:
        """Returns the map with every known friction times `factor`, clipped to [lo, hi]."""

        def f(mu: float) -> float:
            return mu if math.isnan(mu) else float(np.clip(mu * factor, lo, hi))

        return FrictionMap(f(self.floor_mu), tuple((p, f(mu)) for p, mu in self.zones))
