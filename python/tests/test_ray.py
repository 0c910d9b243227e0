"""The Ray example on a local cluster: six objects, one task's worker killed while it
plans and one queued task cancelled; the rerun completes the dataset with nothing lost or
duplicated."""

import importlib.util
import json
import time

import pytest

from conftest import REPO, MESHES

ray = pytest.importorskip("ray")


def load_example():
    path = REPO / "python" / "examples" / "ray_plan_dataset.py"
    spec = importlib.util.spec_from_file_location("ray_plan_dataset", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_killed_worker_then_rerun_completes_the_dataset(local_ray, mesh_dir, tmp_path):
    example = load_example()
    out = tmp_path / "out"

    killed = {}

    def sabotage(pending):
        refs = list(pending)
        first = pending[refs[0]]
        # Wait until the first task is planning (its grasp folder exists), then force-cancel
        # it: Ray kills the worker process running it. The last task waits behind the
        # others (2 CPUs, 2 per task): it is cancelled before it starts.
        folder = out / "objects" / first.key
        deadline = time.monotonic() + 120
        while not folder.exists() and time.monotonic() < deadline:
            time.sleep(0.005)
        killed["running"] = folder.exists() and not (out / "part-ray.jsonl").read_text()
        ray.cancel(refs[0], force=True)
        ray.cancel(refs[-1], force=True)
        killed["keys"] = {first.key, pending[refs[-1]].key}

    first = example.plan_dataset(
        str(mesh_dir), str(out), fit_size=0.14, feed="lock-step", on_submitted=sabotage
    )
    assert killed["running"], "the first task was not seen planning"
    lost = {x["key"] for x in first["lost"]}
    assert lost == killed["keys"], first
    assert sorted(first["missing"]) == sorted(lost), first
    assert first["objects"] == len(MESHES) - 2

    second = example.plan_dataset(str(mesh_dir), str(out), fit_size=0.14, feed="lock-step")
    assert second["lost"] == [] and second["missing"] == [], second
    assert second["planned"] == 2
    assert second["objects"] == len(MESHES) and second["duplicates"] == 0

    rows = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    keys = [r["key"] for r in rows]
    assert sorted(keys) == sorted(example.mesh_id(m) for m in MESHES)
    assert len(set(keys)) == len(keys)
    for r in rows:
        assert r["status"] in ("ok", "failed"), r["reasons"]
        assert (out / r["folder"] / "grasp.json").exists()
    ok = sum(r["status"] == "ok" for r in rows)
    assert ok >= 4, [(r["key"], r["reasons"]) for r in rows]

    # Idempotent: a third run plans nothing and the results are the same.
    third = example.plan_dataset(str(mesh_dir), str(out), fit_size=0.14, feed="lock-step")
    assert third["planned"] == 0 and third["objects"] == len(MESHES)
    again = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    assert again == rows
