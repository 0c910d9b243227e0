#!/usr/bin/env python3
"""Plan the grasp of every mesh of a folder as Ray tasks, resumably.

Each mesh (``.obj``, ``.stl``) becomes one line of ``OUT/manifest.jsonl`` (its ``id`` the
file's name, ``fit_size``, ``fingers`` and ``feed`` as given) and one Ray task that calls the
bindings (``floatgrasp.dataset.plan_entry``) and returns the object's result line. Only the
driver writes: it appends each result to ``OUT/part-ray.jsonl`` as soon as it arrives
(flushed to disk), so a crashed worker, a cancelled task or a killed driver loses at most
the objects in flight, and rerunning the same command plans only what is missing (the
objects some result log of ``OUT`` holds are skipped — also those a ``grasp batch`` shard
wrote). At the end the logs are merged into ``OUT/results.jsonl`` and
``OUT/results.parquet``, the same files as ``grasp batch merge``.

    pip install ./python ray
    python python/examples/ray_plan_dataset.py fixtures/third_party out/ --fit-size 0.14

``--address auto`` joins a running Ray cluster (``ray start --head`` on one machine,
``ray start --address HEAD:6379`` on the others; the meshes and ``OUT`` on a shared file
system); without it a local cluster of ``--num-cpus`` CPUs is started. Each task takes 2
CPUs (a grasp runs reconstruction and planning on two threads).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from typing import Any, Callable, Dict, List, Optional

import ray

from floatgrasp import dataset

MESH_SUFFIXES = (".obj", ".stl")
WRITER = "ray"


def mesh_id(file_name: str) -> str:
    """The object id of a mesh file: its name, with what an id may not hold replaced by
    ``_`` (an id names the object's result folder)."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", file_name)[:128]


def build_manifest(
    mesh_dir: str, out: str, fit_size: Optional[float], fingers: int, feed: str
) -> str:
    """Writes ``out/manifest.jsonl``, one line per mesh of ``mesh_dir`` (sorted by name)."""
    meshes = sorted(f for f in os.listdir(mesh_dir) if f.lower().endswith(MESH_SUFFIXES))
    if not meshes:
        raise SystemExit(f"{mesh_dir}: no .obj or .stl meshes")
    objects: List[Dict[str, Any]] = []
    for m in meshes:
        o: Dict[str, Any] = {
            "mesh": os.path.abspath(os.path.join(mesh_dir, m)),
            "fingers": fingers,
            "feed": feed,
            "id": mesh_id(m),
        }
        if fit_size is not None:
            o["fit_size"] = fit_size
        objects.append(o)
    path = os.path.join(out, "manifest.jsonl")
    dataset.write_manifest(path, objects)
    return path


@ray.remote(num_cpus=2, max_retries=0)
def plan_task(entry: tuple, base_dir: str, out: str) -> str:
    """One object: its result line (never raises for the object itself)."""
    from floatgrasp import dataset as ds

    return ds.plan_entry(ds.Entry(*entry), base_dir, out)


def plan_dataset(
    mesh_dir: str,
    out: str,
    *,
    fit_size: Optional[float] = 0.14,
    fingers: int = 3,
    feed: str = "free-running",
    on_submitted: Optional[Callable[[Dict[Any, dataset.Entry]], None]] = None,
) -> Dict[str, Any]:
    """Plans every mesh of ``mesh_dir`` not yet in ``out`` (Ray must be initialised);
    returns the merge summary with ``planned`` (this run) and ``lost`` (tasks that ended
    without a result: a crashed worker or a cancelled task; a rerun plans them)."""
    os.makedirs(out, exist_ok=True)
    manifest = build_manifest(mesh_dir, out, fit_size, fingers, feed)
    log = dataset.ResultLog(out, WRITER)
    lost = []
    planned = 0
    try:
        done = dataset.done_keys(out)
        # A repeated object (first_index != index) is planned once, by its first line.
        todo = [
            e
            for e in dataset.read_manifest(manifest)
            if e.first_index == e.index and e.key not in done
        ]
        base = os.path.dirname(manifest)
        pending = {plan_task.remote(tuple(e), base, out): e for e in todo}
        if on_submitted is not None:
            on_submitted(pending)
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            entry = pending.pop(ready[0])
            try:
                line = ray.get(ready[0])
            except (ray.exceptions.RayError,) as err:
                lost.append({"key": entry.key, "error": type(err).__name__})
                continue
            log.append_line(line)
            planned += 1
    finally:
        log.close()
    summary = dataset.merge(out, manifest)
    summary["planned"] = planned
    summary["lost"] = lost
    return summary


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh_dir")
    ap.add_argument("out")
    ap.add_argument("--fit-size", type=float, default=None,
                    help="scale each mesh to this largest side (m), e.g. 0.14")
    ap.add_argument("--fingers", type=int, default=3)
    ap.add_argument("--feed", default="free-running", choices=["free-running", "lock-step"])
    ap.add_argument("--address", default=None, help="a Ray cluster to join (e.g. auto)")
    ap.add_argument("--num-cpus", type=int, default=None,
                    help="CPUs of the local cluster (default: every core)")
    args = ap.parse_args(argv)
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.num_cpus)
    summary = plan_dataset(
        args.mesh_dir, args.out, fit_size=args.fit_size, fingers=args.fingers, feed=args.feed
    )
    print(json.dumps(summary, indent=2))
    return 0 if not summary["lost"] and not summary.get("missing") else 1


if __name__ == "__main__":
    sys.exit(main())
