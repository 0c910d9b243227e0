"""The dataset helpers: the same output as `grasp batch`, resumable, merged with Parquet."""

import json
import os

import pytest

import floatgrasp
from floatgrasp import dataset


def test_plan_a_manifest_resume_and_merge(mesh_dir, tmp_path, grasp_cli):
    manifest = mesh_dir / "objects.jsonl"
    objects = [{"mesh": m, "fit_size": 0.14} for m in sorted(os.listdir(mesh_dir))]
    objects.append({"mesh": "missing.obj", "id": "missing"})
    dataset.write_manifest(manifest, objects[:3] + objects[-1:])
    out = tmp_path / "out"
    entries = dataset.read_manifest(manifest)
    assert [e.index for e in entries] == [0, 1, 2, 3] and entries[3].key == "missing"

    log = dataset.ResultLog(out, "py")
    for e in entries[:2]:
        log.append_line(dataset.plan_entry(e, mesh_dir, out))
    log.close()
    # A torn last line (a writer killed mid-write) is not counted, and is cut off.
    with open(out / "part-py.jsonl", "a") as f:
        f.write('{"index": 2, "key": "tor')
    assert len(dataset.done_keys(out)) == 2
    log = dataset.ResultLog(out, "py")
    assert len(log.keys) == 2
    for e in entries:
        if e.key not in dataset.done_keys(out):
            log.append_line(dataset.plan_entry(e, mesh_dir, out))
    log.close()

    s = dataset.merge(out, manifest)
    assert s["objects"] == 4 and s["missing"] == [] and s["duplicates"] == 0
    assert s["errors"] == 1 and s["ok"] + s["failed"] == 3
    rows = dataset.read_results(out / "results.jsonl")
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    assert rows[3]["status"] == "error" and "missing.obj" in rows[3]["reasons"][0]["message"]
    assert rows[0]["mesh"] == objects[0]["mesh"] and rows[0]["fit_size"] == 0.14
    assert (out / rows[0]["folder"] / "grasp.json").exists()

    # `grasp batch merge` reads the same folder to the same results.
    code, text, err = grasp_cli("batch", "merge", "--out", out)
    assert code == 0, err
    assert json.loads(text)["objects"] == 4

    pq = pytest.importorskip("pyarrow.parquet")
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 4
    assert table.column("key").to_pylist() == [r["key"] for r in rows]
    assert table.column("status").to_pylist()[3] == "error"
    ok = [i for i, r in enumerate(rows) if r["status"] == "ok"]
    q3 = table.column("q3").to_pylist()
    assert all(q3[i] == rows[i]["grasp"]["quality"]["q3_epsilon"] for i in ok)


def test_a_held_log_is_busy(tmp_path):
    log = dataset.ResultLog(tmp_path, "w")
    with pytest.raises(floatgrasp.FloatgraspError, match="another run"):
        dataset.ResultLog(tmp_path, "w")
    log.close()
    dataset.ResultLog(tmp_path, "w").close()
    with pytest.raises(floatgrasp.FloatgraspError, match="not a result line"):
        log = dataset.ResultLog(tmp_path, "w")
        log.append_line('{"not": "a result"}')
