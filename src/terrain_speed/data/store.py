"""The store: Parquet tables written atomically with their metadata and a checksum.

A reader of a sweep or label file gets the rows the writer wrote or a `StoreError` naming the
file, never a truncated or corrupt table.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from terrain_speed.artifacts import ProblemError, temp_path

META_PREFIX = "terrain_speed."


class StoreError(ProblemError):
    """A sweep or label file that is missing, truncated, corrupt or from another sweep."""


def canonical_json(obj: Any) -> bytes:
    """Returns the canonical JSON bytes of `obj` (sorted keys, no spaces), for hashing."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()


def _table_digest(table: pa.Table, meta: dict[str, str]) -> str:
    """Returns sha256 over the rows (canonical JSON) and the metadata, checksum excluded."""
    h = hashlib.sha256()
    h.update(canonical_json({k: v for k, v in sorted(meta.items()) if k != "sha256"}))
    h.update(canonical_json(table.schema.names))
    for row in table.to_pylist():
        h.update(canonical_json([row[c] for c in table.schema.names]))
    return h.hexdigest()


def write_table(path: Path, table: pa.Table, meta: dict[str, Any]) -> None:
    """Writes `table` atomically with `meta` (JSON-encoded) and a sha256 in its metadata."""
    str_meta = {
        k: v if isinstance(v, str) else json.dumps(v, sort_keys=True) for k, v in meta.items()
    }
    str_meta["sha256"] = _table_digest(table, str_meta)
    table = table.replace_schema_metadata({META_PREFIX + k: v for k, v in str_meta.items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    pq.write_table(table, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_table(path: Path) -> tuple[pa.Table, dict[str, str]]:
    """Reads a table written by `write_table`, verifying its checksum; returns (table, meta)."""
    path = Path(path)
    if not path.exists():
        raise StoreError(f"{path}: (file): no such file")
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as err:
        raise StoreError(f"{path}: (file): unreadable or truncated Parquet: {err}") from None
    raw = table.schema.metadata or {}
    meta = {
        k.decode()[len(META_PREFIX) :]: v.decode()
        for k, v in raw.items()
        if k.decode().startswith(META_PREFIX)
    }
    if "sha256" not in meta:
        raise StoreError(f"{path}: (metadata): no sha256 checksum; not written by terrain-speed")
    table = table.replace_schema_metadata(None)
    if _table_digest(table, meta) != meta["sha256"]:
        raise StoreError(f"{path}: (file): checksum mismatch; the file is corrupt")
    return table, meta


def load_sweep(directory: Path, kind: str) -> tuple[pa.Table, dict[str, Any]]:
    """Reads `DIR/<kind>.parquet` (verified); returns (table, metadata with JSON decoded)."""
    table, meta = read_table(Path(directory) / f"{kind}.parquet")
    decoded: dict[str, Any] = {}
    for k, v in meta.items():
        try:
            decoded[k] = json.loads(v)
        except json.JSONDecodeError:
            decoded[k] = v
    return table, decoded
