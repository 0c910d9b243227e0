#!/usr/bin/env python3
"""Batch grasp quality: `grasp quality --batch` beside the numpy + scipy (qhull) path, in one run.

Both evaluate the same random 4-contact hard-finger grasps (contacts on a 5 cm sphere,
outward normals, mu = 0.5, 8-edge cones, centre at the origin) for Q1, Q2, Q3 and force
closure, with floatgrasp's conventions (docs/conventions.md): unit-column grasp matrix,
cone edges -n + mu t, torques scaled by 1/rho (rho the largest contact distance from the
centre), Q3 the smallest distance from the origin to a facet of the hull of the primitive
wrenches (0 when the origin is not strictly inside). The script checks that both agree,
then prints a Markdown table of grasps per second.

    pip install numpy scipy
    cargo build --release -p grasp-cli
    python3 bench/quality_batch_vs_scipy.py [--grasps 20000] [--workers 2]

The scipy path runs in `--workers` processes (default: every core), as the Rust batch uses
every core.
"""

import argparse
import json
import math
import multiprocessing
import os
import random
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.spatial import ConvexHull, QhullError

MU = 0.5
EDGES = 8
RADIUS = 0.05


def random_grasps(count, seed):
    rng = random.Random(seed)
    grasps = []
    for _ in range(count):
        contacts = []
        for _ in range(4):
            z = rng.uniform(-1.0, 1.0)
            t = rng.uniform(0.0, 2.0 * math.pi)
            r = math.sqrt(1.0 - z * z)
            n = [r * math.cos(t), r * math.sin(t), z]
            contacts.append({"position": [RADIUS * x for x in n], "normal": n})
        grasps.append(contacts)
    return grasps


def skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def tangent_frame(p, n, centre, centroid):
    """floatgrasp's cone tangents: the direction to the contact from the centre (else from
    the contacts' centroid) projected on the tangent plane."""
    for d in (p - centre, p - centroid):
        t = d - n * d.dot(n)
        length = np.linalg.norm(t)
        if length > 1e-6 * np.linalg.norm(d) and length > 0.0:
            t1 = t / length
            return t1, np.cross(n, t1)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def scipy_quality(contacts):
    p = np.array([c["position"] for c in contacts])
    n = np.array([c["normal"] for c in contacts])
    n /= np.linalg.norm(n, axis=1)[:, None]
    centre = np.zeros(3)
    scale = 1.0 / np.max(np.linalg.norm(p - centre, axis=1))
    centroid = p.mean(axis=0)
    columns, wrenches = [], []
    for pi, ni in zip(p, n):
        t1, t2 = tangent_frame(pi, ni, centre, centroid)
        s = skew(pi - centre) * scale
        for f in (-ni, t1, t2):
            columns.append(np.concatenate([f, s @ f]))
        for j in range(EDGES):
            th = 2.0 * math.pi * j / EDGES
            f = (t1 * math.cos(th) + t2 * math.sin(th)) * MU - ni
            wrenches.append(np.concatenate([f, s @ f]))
    g = np.array(columns).T
    sv = np.linalg.svd(g, compute_uv=False)
    q1 = sv[-1]
    q2 = math.sqrt(max(np.linalg.det(g @ g.T), 0.0))
    try:
        hull = ConvexHull(np.array(wrenches))
        distance = -hull.equations[:, -1]
        q3 = float(distance.min()) if distance.min() > 0.0 else 0.0
    except QhullError:
        q3 = 0.0
    return q1, q2, q3, q3 > 0.0


def scipy_chunk(grasps):
    return [scipy_quality(c) for c in grasps]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grasps", type=int, default=20000)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--grasp-bin", default=os.path.join("target", "release", "grasp"))
    args = ap.parse_args()
    if not os.path.exists(args.grasp_bin):
        sys.exit(f"{args.grasp_bin} not found: cargo build --release -p grasp-cli first")

    grasps = random_grasps(args.grasps, args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "grasps.jsonl")
        with open(path, "w") as f:
            for contacts in grasps:
                f.write(json.dumps({"contacts": contacts, "contact_model": "hard_finger",
                                    "friction": MU, "cone_edges": EDGES}) + "\n")
        cmd = [args.grasp_bin, "quality", "--input", path, "--batch",
               "--measures", "q1,q2,q3,force_closure"]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        rust_s = time.perf_counter() - t0
    rust = [json.loads(line) for line in out.splitlines()]

    chunks = [grasps[i::args.workers] for i in range(args.workers)]
    t0 = time.perf_counter()
    with multiprocessing.Pool(args.workers) as pool:
        parts = pool.map(scipy_chunk, chunks)
    py_s = time.perf_counter() - t0
    py = [None] * len(grasps)
    for w, part in enumerate(parts):
        for k, r in enumerate(part):
            py[w + k * args.workers] = r

    dq1 = max(abs(r["q1_min_singular_value"] - s[0]) for r, s in zip(rust, py))
    dq2 = max(abs(r["q2_ellipsoid_volume"] - s[1]) / max(s[1], 1e-12) for r, s in zip(rust, py))
    dq3 = max(abs(r["q3_epsilon"] - s[2]) for r, s in zip(rust, py))
    agree = sum(r["force_closure"] == s[3] for r, s in zip(rust, py))
    n = len(grasps)
    print(f"{n} random 4-contact hard-finger grasps (mu = {MU}, {EDGES}-edge cones, 6-D), "
          f"Q1, Q2, Q3 and force closure; {args.workers} worker(s) each side.\n")
    print("| path | time (s) | grasps/s |")
    print("|---|---|---|")
    print(f"| `grasp quality --batch --measures q1,q2,q3,force_closure` | {rust_s:.2f} | "
          f"{n / rust_s:,.0f} |")
    print(f"| numpy + scipy.spatial.ConvexHull (qhull), {args.workers} processes | {py_s:.2f} | "
          f"{n / py_s:,.0f} |")
    print(f"\nfloatgrasp / scipy throughput: **{py_s / rust_s:.1f}×**. Agreement: largest "
          f"|ΔQ1| {dq1:.1e}, largest relative ΔQ2 {dq2:.1e}, largest |ΔQ3| {dq3:.1e}; force "
          f"closure the same on {agree} of {n}.")


if __name__ == "__main__":
    main()
