"""`floatgrasp.plan` and `reconstruct` against the `grasp` command line on a real mesh."""

import json

import pytest

import floatgrasp
from conftest import THIRD_PARTY, load_json

BOTTLE = THIRD_PARTY / "ycb_006_mustard_bottle.obj"


def test_lock_step_plan_is_the_cli_grasp(grasp_cli, tmp_path):
    py = floatgrasp.plan(BOTTLE, feed="lock-step", out=tmp_path / "py")
    code, out, err = grasp_cli(
        "plan", "--object", BOTTLE, "--feed", "lock-step", "--out", tmp_path / "cli"
    )
    assert code in (0, 3), err
    cli = json.loads(out)
    assert py["status"] == cli["status"]
    assert py["contacts"] == cli["contacts"]
    assert py["quality"] == cli["quality"]
    assert (tmp_path / "py" / "grasp.json").exists()
    assert load_json(tmp_path / "py" / "grasp.json")["contacts"] == py["contacts"]


def test_free_running_plan_accepts_a_grasp_on_an_unseen_object():
    g = floatgrasp.plan(THIRD_PARTY / "koala_low_resolution.obj", fit_size=0.14)
    assert g["status"] == "ok", g["reasons"]
    assert len(g["contacts"]) == 3 and g["quality"]["q3_epsilon"] >= 0.1


def test_bad_input_raises_before_any_work(tmp_path):
    with pytest.raises(floatgrasp.FloatgraspError, match="fingers 9: expected 3 ..= 5"):
        floatgrasp.plan(BOTTLE, fingers=9)
    with pytest.raises(floatgrasp.FloatgraspError, match="kcm"):
        floatgrasp.plan(BOTTLE, kcm=float("nan"))
    with pytest.raises(floatgrasp.FloatgraspError, match="missing.obj"):
        floatgrasp.plan(tmp_path / "missing.obj")
    with pytest.raises(floatgrasp.FloatgraspError, match="approach"):
        floatgrasp.plan(BOTTLE, approach="diagonal")
    # A mesh in millimetres: the size check names the fix.
    with pytest.raises(floatgrasp.FloatgraspError, match="fit-size|fit_size"):
        floatgrasp.plan(BOTTLE, fit_size=1.9)


def test_reconstruct_reports_what_the_cli_reports(grasp_cli, tmp_path):
    r = floatgrasp.reconstruct(BOTTLE, points=800, out=tmp_path / "py")
    code, out, err = grasp_cli(
        "reconstruct", "--object", BOTTLE, "--points", 800, "--out", tmp_path / "cli"
    )
    assert code == 0, err
    cli = json.loads(out)
    for key in ("points", "iterations", "converged", "chamfer_mm", "hausdorff_mm", "views"):
        assert r[key] == cli[key], key
    assert (tmp_path / "py" / "surface.ply").exists()
    assert r["chamfer_mm"] < 3.0
