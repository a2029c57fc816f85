"""The campaign store: JSON lines sealed with their own sha256, appended and fsynced.

A record's `record_sha256` is the sha256 of its sorted JSON without that key; a line that is
not valid JSON or whose seal does not match is corrupt (a crash mid-write, or an edit), and
its course runs again. Summaries are written whole, atomically, sealed the same way (`sha256`).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from terrain_speed.artifacts import write_atomic


def seal(record: dict[str, Any]) -> dict[str, Any]:
    """Returns `record` with its `record_sha256`."""
    body = json.dumps(record, sort_keys=True)
    return {**record, "record_sha256": hashlib.sha256(body.encode()).hexdigest()}


def intact(record: Any) -> bool:
    """Returns True if `record` is a sealed record whose seal matches its content."""
    if not isinstance(record, dict) or "record_sha256" not in record:
        return False
    body = {k: v for k, v in record.items() if k != "record_sha256"}
    digest = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    return digest == record["record_sha256"]


def read_store(path: Path) -> tuple[dict[str, dict[str, Any]], list[str]]:
    """Returns the latest intact record per course of a JSONL store, and one warning a bad line."""
    records: dict[str, dict[str, Any]] = {}
    warnings: list[str] = []
    if not path.exists():
        return records, warnings
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            record = None
        if not intact(record):
            warnings.append(f"{path}: line {n}: corrupt or truncated record; its course reruns")
            continue
        records[record["course"]] = record
    return records, warnings


def append_record(path: Path, record: dict[str, Any]) -> None:
    """Appends one JSON line and fsyncs it (a crash loses at most the line being written)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    line = json.dumps(record, sort_keys=True) + "\n"
    with open(path, "a") as f:
        # A previous crash may have left a partial line: start on a fresh one.
        if f.tell() > 0:
            with open(path, "rb") as r:
                r.seek(-1, os.SEEK_END)
                if r.read(1) != b"\n":
                    line = "\n" + line
        f.write(line)
        f.flush()
        os.fsync(f.fileno())


def write_json_atomic(path: Path, obj: dict[str, Any]) -> None:
    """Writes `obj` with its sha256 (of the sorted JSON without it) via a temp file."""
    body = json.dumps(obj, sort_keys=True)
    sealed = {**obj, "sha256": hashlib.sha256(body.encode()).hexdigest()}
    write_atomic(path, json.dumps(sealed, indent=2, sort_keys=True))
