"""What every artefact writer and every input check share: atomic files, checksums, the error
that carries one line per problem, and settings fields that carry their allowed range.

Data sets, model files, reports and course files are written to a temp file in the same
directory and renamed over the target, so a reader sees the old file or the new one, never
half of one; their checksums let a reader name a corrupt or truncated file instead of using it.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any


class ProblemError(Exception):
    """Bad input or a bad artefact; `problems` holds one line per problem ('where: what')."""

    def __init__(self, problems: list[str] | str):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__("\n".join(self.problems))


def setting(
    default: Any,
    lo: float | None = None,
    hi: float | None = None,
    choices: tuple[str, ...] | None = None,
    lo_open: bool = False,
) -> Any:
    """Returns a dataclass field with its allowed range ([lo, hi], or (lo, hi] with
    `lo_open`) or its allowed choices, checked by `validate_settings`."""
    return dataclasses.field(
        default=default, metadata={"lo": lo, "hi": hi, "choices": choices, "lo_open": lo_open}
    )


def validate_settings(group: Any, qualified: bool = True) -> None:
    """Raises ValueError naming every field of the dataclass `group` (as `Class.field` when
    `qualified`) outside its `setting` range or choices, or not of its default's type."""
    problems = []
    where = f"{type(group).__name__}." if qualified else ""
    for f in dataclasses.fields(group):
        meta, value = f.metadata, getattr(group, f.name)
        if meta.get("choices") is not None:
            if value not in meta["choices"]:
                problems.append(f"{where}{f.name}: {value!r} is not one of {meta['choices']}")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        whole = isinstance(f.default, int) and not isinstance(f.default, bool)
        if whole and not float(value).is_integer():
            problems.append(f"{where}{f.name}: {value} is not a whole number")
            continue
        lo, hi, lo_open = meta.get("lo"), meta.get("hi"), meta.get("lo_open", False)
        low_ok = lo is None or (value > lo if lo_open else value >= lo)
        if math.isnan(value) or not low_ok or (hi is not None and value > hi):
            span = f"{'(' if lo_open else '['}{lo if lo is not None else '-inf'}, "
            span += f"{hi if hi is not None else 'inf'}]"
            problems.append(f"{where}{f.name}: {value} is outside {span}")
    if problems:
        raise ValueError("; ".join(problems))


def temp_path(path: Path) -> Path:
    """Returns a temp file name beside `path` (hidden, per process) for an atomic write."""
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def write_atomic(path: Path, data: bytes | str) -> None:
    """Writes `data` to `path` via a synced temp file in the same directory and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    with open(tmp, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_sealed_json(path: Path, body: dict[str, Any]) -> Path:
    """Writes `body` as JSON with the sha256 of its canonical form (`read_sealed_json`)."""
    write_atomic(path, json.dumps({**body, "sha256": _body_digest(body)}, indent=1) + "\n")
    return path


def read_sealed_json(
    path: Path, format_version: int, error: type[ProblemError], what: str
) -> dict[str, Any]:
    """Returns the body of a file `write_sealed_json` wrote; raises `error` ('file: field:
    problem') on an unreadable, edited or corrupt file or another format version."""
    try:
        raw = json.loads(Path(path).read_text())
        body = {k: v for k, v in raw.items() if k != "sha256"}
        if raw.get("sha256") != _body_digest(body):
            raise error(f"{path}: sha256: checksum mismatch; edited or corrupt")
        version = body["format_version"]
    except (json.JSONDecodeError, KeyError, TypeError, AttributeError) as err:
        raise error(f"{path}: (file): unreadable {what}: {err!r}") from None
    if version != format_version:
        raise error(f"{path}: format_version: {version}, this code reads {format_version}")
    return body


def _body_digest(body: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def sha256_bytes(data: bytes) -> str:
    """Returns the hex sha256 of `data`."""
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    """Returns the hex sha256 of a file's bytes."""
    return sha256_bytes(Path(path).read_bytes())


_PACKAGE_DIR = Path(__file__).resolve().parent


def _module_file(name: str) -> Path | None:
    """Returns the source of package module `name` (a module or a subpackage's __init__)."""
    for path in (_PACKAGE_DIR / (name.replace(".", "/") + ".py"),
                 _PACKAGE_DIR / name.replace(".", "/") / "__init__.py"):  # fmt: skip
        if path.exists():
            return path
    return None


def module_closure(root: str) -> frozenset[str]:
    """Returns the package modules `root` imports, directly or through others, itself included
    (module names as in `terrain_speed.<name>`; read from the sources' import statements,
    function-level imports too; `from terrain_speed.pkg import mod` counts pkg and pkg.mod)."""
    seen: set[str] = set()
    todo = [root]
    while todo:
        name = todo.pop()
        path = _module_file(name)
        if name in seen or path is None:
            continue
        seen.add(name)
        if "." in name:  # importing a.b runs a's __init__ first
            todo.append(name.rsplit(".", 1)[0])
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                mods = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            elif isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            else:
                continue
            todo += [
                m.removeprefix("terrain_speed.") for m in mods if m.startswith("terrain_speed.")
            ]
    return frozenset(seen)


@functools.cache
def code_sha256(root: str | None = None) -> str:
    """Returns a sha256 over this package's Python sources (relative names and bytes): all of
    them, or with `root` only the modules it depends on (`module_closure`).

    Cached results (campaign records, case-study cells) carry it, so that results of other
    code are run again instead of being read back as if they were this code's; a result that
    depends on part of the package (the best constant speed: the simulation, not the
    planner) is keyed by that part, so that a planner change does not rerun it.
    """
    names = module_closure(root) if root is not None else None
    h = hashlib.sha256()
    for f in sorted(_PACKAGE_DIR.rglob("*.py")):
        rel = f.relative_to(_PACKAGE_DIR).as_posix()
        module = rel.removesuffix(".py").removesuffix("/__init__").replace("/", ".")
        if names is None or module in names:
            h.update(rel.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def directory_sha256(directory: Path) -> str:
    """Returns a sha256 over a directory's visible files (names and bytes; not recursive)."""
    h = hashlib.sha256()
    for f in sorted(Path(directory).iterdir()):
        if f.is_file() and not f.name.startswith("."):
            h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()
