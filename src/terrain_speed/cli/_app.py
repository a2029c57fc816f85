"""The typer application and the error contract shared by every command."""

from __future__ import annotations

import contextlib
import json
import sys
from collections.abc import Iterator
from typing import Any, NoReturn

import typer

from terrain_speed.artifacts import ProblemError

app = typer.Typer(
    name="terrain-speed",
    help="Fast, safe, proactive speed planning for a skid-steer UGV on changing terrain.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_BAD_INPUT = 2


class InputError(ProblemError):
    """Bad input from the user: each line of `problems` is 'where: field: reason'."""


def fail(problems: list[str] | str) -> NoReturn:
    """Prints one line per problem to stderr and exits with code 2."""
    for line in [problems] if isinstance(problems, str) else problems:
        print(f"error: {line}", file=sys.stderr)
    raise typer.Exit(EXIT_BAD_INPUT)


@contextlib.contextmanager
def user_errors() -> Iterator[None]:
    """Turns the project's input errors into the CLI's error contract."""
    try:
        yield
    except ProblemError as err:
        fail(err.problems)
    except FileNotFoundError as err:
        fail(f"{err.filename}: (file): no such file")


def print_json(obj: Any) -> None:
    """Prints one JSON object on stdout."""
    print(json.dumps(obj, indent=2, sort_keys=False, default=_jsonable))


def _jsonable(o: Any) -> Any:
    if hasattr(o, "tolist"):
        return o.tolist()
    if hasattr(o, "item"):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def main() -> None:
    """Entry point of the console script."""
    app()
