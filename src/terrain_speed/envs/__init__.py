"""Gymnasium environments over the closed loop: importing this package registers them.

`gymnasium.make("terrain_speed/Course-v0", course=PATH)` after `import terrain_speed.envs`,
or `gymnasium.make("terrain_speed.envs:terrain_speed/Course-v0", ...)` without the import
(Gymnasium 1.x loads no plugins by entry point). See docs/gym.md.
"""

from __future__ import annotations

import gymnasium

COURSE_ENV_ID = "terrain_speed/Course-v0"


def register_envs() -> None:
    """Registers the environments with Gymnasium (once; later calls change nothing)."""
    if COURSE_ENV_ID not in gymnasium.registry:
        gymnasium.register(id=COURSE_ENV_ID, entry_point="terrain_speed.envs.course_env:CourseEnv")


register_envs()
