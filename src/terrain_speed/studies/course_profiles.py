"""What random courses are drawn from: the generator's ranges and its named profiles.

Lengths are in metres and angles in radians; `PROFILES` are the parameter sets of
`terrain-speed courses random --profile`.
"""

from __future__ import annotations

import dataclasses
import math

from terrain_speed.world.course_schema import MU_MAX, MU_MIN, RAMP_ANGLE_MAX_RAD


@dataclasses.dataclass(frozen=True)
class CourseGenParams:
    """Ranges random courses are drawn from (lengths in metres, angles in radians)."""

    segments: tuple[int, int] = (2, 6)  # straight segments of the main path
    segment_length_m: tuple[float, float] = (3.0, 14.0)
    turn_max_rad: float = math.radians(172.0)
    sharp_turn_share: float = 0.1  # turns drawn from 120-172 degrees (else 0-120)
    mu_range: tuple[float, float] = (0.009, 1.0)  # log-uniform
    low_mu_share: float = 0.04  # floors/zones drawn from [0.004, 0.009): below the trained range
    walls_share: float = 0.5
    deviation_walls_m: tuple[float, float] = (0.6, 2.0)  # the paper's walls stand at 1 m
    deviation_open_m: tuple[float, float] = (0.5, 4.0)
    raised_start_share: float = 0.15  # courses that start on raised ground (descents first)
    ramp_chance: float = 0.6  # chance of a ramp at each free stretch of a segment
    ramp_redraws: int = 8  # tries at a path's ramps before it goes without
    ramp_length_m: tuple[float, float] = (0.5, 4.5)  # along the slope
    ramp_angle_rad: tuple[float, float] = (0.1, 0.9)
    max_elevation_m: float = 2.5
    run_up_m: float = 1.5  # flat ground before a ramp on the first segment
    run_out_m: float = 1.0  # flat ground after a ramp on the last segment
    alternatives: tuple[int, int] = (0, 2)
    zones: tuple[int, int] = (0, 4)
    ramp_surface_share: float = 0.4  # ramps given their own surface (a zone over the ramp)
    ramp_surface_mu: tuple[float, float] = (0.05, 1.0)  # log-uniform
    zone_size_m: tuple[float, float] = (1.5, 12.0)
    max_path_length_m: float = 90.0
    max_tries: int = 400
    # Corners rounded by arcs of a radius drawn from this range (0, 0: sharp corners), sampled
    # every `arc_step_m`: the dense, smooth waypoints a path planner hands a controller.
    corner_radius_m: tuple[float, float] = (0.0, 0.0)
    arc_step_m: float = 0.2


# Named parameter sets for `terrain-speed courses random --profile`. "wide" reaches further
# into what the course format allows (to find failures the default draw does not): mu from
# 0.004 (10 % of surfaces below the trained 0.009), ramps 0.15-8 m at 0.05-1.0 rad, corridors
# of 0.3-6 m, a quarter of the turns sharp, up to 7 zones of 0.8-15 m.
PROFILES: dict[str, CourseGenParams] = {
    "default": CourseGenParams(),
    "wide": CourseGenParams(
        segments=(2, 7),
        mu_range=(0.004, 1.0),
        low_mu_share=0.1,
        sharp_turn_share=0.25,
        deviation_walls_m=(0.5, 3.0),
        deviation_open_m=(0.3, 6.0),
        raised_start_share=0.3,
        ramp_chance=0.7,
        ramp_length_m=(0.15, 8.0),
        ramp_angle_rad=(0.05, RAMP_ANGLE_MAX_RAD),
        max_elevation_m=4.0,
        zones=(0, 7),
        ramp_surface_share=0.5,
        ramp_surface_mu=(0.02, 1.0),
        zone_size_m=(0.8, 15.0),
    ),
    # "full" spans every range the course format allows, the trained or not: mu 0.001-1.5
    # (5 % of surfaces in 0.004-0.009), corridors of 0.4-8 m walled and 0.2-20 m open, straights
    # up to 60 m, ramps 0.15-50 m at 0.05-1.0 rad up to 20 m high, up to 10 zones of 0.5-30 m,
    # paths up to 300 m. Most of it lies outside what any trial drove.
    "full": CourseGenParams(
        segments=(2, 8),
        segment_length_m=(3.0, 60.0),
        mu_range=(MU_MIN, MU_MAX),
        low_mu_share=0.05,
        sharp_turn_share=0.3,
        deviation_walls_m=(0.4, 8.0),
        deviation_open_m=(0.2, 20.0),
        raised_start_share=0.3,
        ramp_chance=0.7,
        ramp_length_m=(0.15, 50.0),
        ramp_angle_rad=(0.05, RAMP_ANGLE_MAX_RAD),
        max_elevation_m=20.0,
        zones=(0, 10),
        ramp_surface_share=0.5,
        ramp_surface_mu=(0.01, MU_MAX),
        zone_size_m=(0.5, 30.0),
        max_path_length_m=300.0,
    ),
    # "smooth" is the default draw with every corner rounded by an arc of 0.5-8 m radius
    # (as far as the straights and the ramps' clearance allow), waypoints every 0.2 m on it.
    "smooth": CourseGenParams(corner_radius_m=(0.5, 8.0)),
}
