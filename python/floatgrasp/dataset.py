"""Whole object datasets, written exactly as ``grasp batch`` writes them.

An output folder holds one result log per writer (``part-shard-I-of-N.jsonl`` for a
``grasp batch`` shard, ``part-ray.jsonl`` for the Ray example), one JSON line per object
flushed to disk as soon as the object is done; ``objects/KEY/`` holds each object's grasp
folder; :func:`merge` joins every log into ``results.jsonl`` and ``results.parquet``, one
result per object in manifest order. A killed run loses at most the objects it was
planning: a rerun skips every object some log holds (:func:`done_keys`).

A manifest is JSON Lines, one object per line: ``mesh`` (relative paths from the
manifest's folder) and optional ``fit_size``, ``hand``, ``fingers``, ``kcm``,
``approach``, ``feed``, ``points``, ``id``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, NamedTuple, Optional, Set, Union

from . import _native

PathLike = Union[str, "os.PathLike[str]"]

ResultLog = _native.ResultLog


class Entry(NamedTuple):
    """One object of a manifest: its index, the index of the first line with the same key
    (``first_index == index`` unless the line repeats an earlier object, which is planned
    once), its key and its line (JSON) as written."""

    index: int
    first_index: int
    key: str
    line: str


def read_manifest(path: PathLike) -> List[Entry]:
    """The objects of the manifest at ``path`` (a bad line raises, naming it)."""
    return [Entry(*e) for e in _native.manifest_entries(os.fspath(path))]


def write_manifest(path: PathLike, objects: List[Dict[str, Any]]) -> None:
    """Writes ``objects`` (dicts with ``mesh`` and the optional fields) as a manifest."""
    with open(path, "w", encoding="utf-8") as f:
        for o in objects:
            f.write(json.dumps(o) + "\n")


def plan_entry(entry: Entry, base_dir: PathLike, out: PathLike) -> str:
    """Plans one manifest entry into ``out/objects/KEY`` and returns its result line (JSON).

    Never raises for the object itself: an object that cannot be planned gives a result
    with status ``"error"`` and its reason.
    """
    return _native.plan_manifest_line(entry.line, entry.index, os.fspath(base_dir), os.fspath(out))


def done_keys(out: PathLike) -> Set[str]:
    """The keys of every object some result log of ``out`` holds."""
    return set(_native.done_keys(os.fspath(out)))


def merge(out: PathLike, manifest: Optional[PathLike] = None) -> Dict[str, Any]:
    """Joins the result logs of ``out`` into ``results.jsonl`` and ``results.parquet``.

    Returns the summary (``objects``, ``ok``, ``failed``, ``errors``, ``duplicates``, and
    with ``manifest`` the ``missing`` keys).
    """
    m = None if manifest is None else os.fspath(manifest)
    return json.loads(_native.merge_json(os.fspath(out), m))


def read_results(path: PathLike) -> List[Dict[str, Any]]:
    """The result lines of a JSON Lines file (``results.jsonl`` or a log), complete lines
    only."""
    rows = []
    with open(path, "rb") as f:
        data = f.read()
    end = data.rfind(b"\n") + 1
    for line in data[:end].decode("utf-8").splitlines():
        if line.strip():
            rows.append(json.loads(line))
    return rows
