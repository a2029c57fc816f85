"""Where an episode's course comes from: one course file, or a new random course each time.

Random courses are `studies.course_gen`'s: after `reset(seed=s)`, episode k (counting from
0) drives course k of seed s, the file `terrain-speed courses random --seed s --n k+1
--profile P` writes as `course_{k:04d}.yaml`. A reset without a seed goes on to the next
course; the first one ever draws its seed from the environment's generator.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from terrain_speed.artifacts import ProblemError
from terrain_speed.studies.course_gen import PROFILES, random_course_data
from terrain_speed.world.course import Course, build_course, load_course
from terrain_speed.world.course_schema import parse_course

SEED_LIMIT = 2**31 - 1  # a seed drawn from the generator lies in [0, SEED_LIMIT)


class CourseSource(Protocol):
    """Gives the course of each episode."""

    def next_course(self, seed: int | None, rng: np.random.Generator) -> Course:
        """Returns the next episode's course; `seed` is reset's (None: none given)."""
        ...


class FixedCourse:
    """The same course every episode."""

    def __init__(self, course: Course | str | Path):
        self.course = course if isinstance(course, Course) else load_course(course)

    def next_course(self, seed: int | None, rng: np.random.Generator) -> Course:
        """Returns the course."""
        return self.course


class RandomCourses:
    """A new random course of profile `profile` each episode (see the module's docstring)."""

    def __init__(self, profile: str = "default"):
        if profile not in PROFILES:
            raise ProblemError(f"profile: {profile!r} is not one of {', '.join(sorted(PROFILES))}")
        self.profile = profile
        self.seed: int | None = None
        self.index = -1  # the course index within `seed` of the last episode

    def next_course(self, seed: int | None, rng: np.random.Generator) -> Course:
        """Returns course 0 of `seed`, or without one the course after the last."""
        if seed is not None:
            self.seed, self.index = seed, 0
        elif self.seed is None:
            self.seed, self.index = int(rng.integers(SEED_LIMIT)), 0
        else:
            self.index += 1
        data = random_course_data(self.seed, self.index, PROFILES[self.profile])
        return build_course(parse_course(data, source=data["name"]), source=data["name"])


def course_source(course: Course | str | Path | None, profile: str) -> CourseSource:
    """Returns the source for the env's `course` argument: a file or a course, or None for
    random courses of `profile`."""
    if course is None:
        return RandomCourses(profile)
    return FixedCourse(course)
