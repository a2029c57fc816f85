"""The `terrain-speed` command line: parse, hand off, print. Nothing else lives here.

Command groups live in sibling modules and register themselves on `app`; bad input anywhere
ends in one line per problem on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

from terrain_speed.cli._app import app, main

# Importing the command modules registers their commands on `app`.
from terrain_speed.cli import sim_commands  # noqa: E402, F401  isort: skip
from terrain_speed.cli import reliability_commands  # noqa: E402, F401  isort: skip
from terrain_speed.cli import data_commands  # noqa: E402, F401  isort: skip
from terrain_speed.cli import model_commands  # noqa: E402, F401  isort: skip
from terrain_speed.cli import plan_commands  # noqa: E402, F401  isort: skip

__all__ = ["app", "main"]
