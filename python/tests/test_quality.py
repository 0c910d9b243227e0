"""`floatgrasp.quality` and `quality_batch` against analytic values, the `grasp quality`
command line, and (when installed) scipy's qhull."""

import json
import math
import sys

import numpy as np
import pytest

import floatgrasp
from conftest import REPO


def equilateral(radius=1.0):
    a = np.array([0.0, 2 * math.pi / 3, 4 * math.pi / 3])
    return radius * np.stack([np.cos(a), np.sin(a), np.zeros(3)], axis=1)


def random_sphere_grasps(b, k, seed, radius=0.05):
    rng = np.random.default_rng(seed)
    n = rng.normal(size=(b, k, 3))
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return radius * n, n


def test_planar_frictionless_equilateral_is_analytic():
    # Three frictionless contacts pushing at the centre of a unit circle: the planar grasp
    # matrix has rows (n_x, n_y, 0) per contact, so G G^T = diag(3/2, 3/2, 0) -> Q1 = 0
    # (no torque about z), and the grasp is not force closure.
    p = equilateral()
    r = floatgrasp.quality(p, p, center=[0, 0, 0], contact_model="frictionless", planar=True)
    assert r["q1_min_singular_value"] == pytest.approx(0.0, abs=1e-12)
    assert r["force_closure"] is False
    assert r["q3_epsilon"] == 0.0


def test_hard_finger_equilateral_is_force_closure_with_the_cli_values(grasp_cli, tmp_path):
    p = equilateral(0.05)
    r = floatgrasp.quality(p, p, center=[0, 0, 0], friction=0.5)
    assert r["force_closure"] is True and r["q3_epsilon"] > 0
    request = {
        "contacts": [{"position": list(pi), "normal": list(pi)} for pi in p],
        "contact_model": "hard_finger",
        "friction": 0.5,
        "cone_edges": 8,
        "center": [0, 0, 0],
    }
    path = tmp_path / "r.json"
    path.write_text(json.dumps(request))
    code, out, err = grasp_cli("quality", "--input", path)
    assert code == 0, err
    assert json.loads(out) == r


@pytest.mark.parametrize("name", ["box_four_frictionless.json", "planar_equilateral.json"])
def test_committed_requests_match_the_cli(grasp_cli, name):
    path = REPO / "fixtures" / "quality" / name
    request = json.loads(path.read_text())
    p = np.array([c["position"] for c in request["contacts"]])
    n = np.array([c["normal"] for c in request["contacts"]])
    keys = ("contact_model", "friction", "cone_edges", "planar", "plane_normal",
            "torsional_friction", "object_radius", "torque_scale", "linf")
    options = {k: request[k] for k in keys if k in request}
    r = floatgrasp.quality(p, n, center=request.get("center", [0, 0, 0]), **options)
    code, out, err = grasp_cli("quality", "--input", path)
    assert code == 0, err
    assert json.loads(out) == r


def test_batch_equals_one_at_a_time_and_reports_bad_rows():
    p, n = random_sphere_grasps(200, 4, seed=3)
    n[7] = 0.0  # a zero normal: invalid
    b = floatgrasp.quality_batch(p, n, center=[0, 0, 0])
    assert set(b) >= {"q1_min_singular_value", "q2_ellipsoid_volume", "q3_epsilon",
                      "force_closure", "valid", "errors"}
    assert "gws_volume" not in b  # not asked for
    assert b["valid"].dtype == bool and not b["valid"][7] and b["valid"].sum() == 199
    assert "normal" in b["errors"][7] and b["errors"][0] == ""
    assert math.isnan(b["q3_epsilon"][7]) and not b["force_closure"][7]
    for g in (0, 1, 50, 199):
        one = floatgrasp.quality(p[g], n[g], center=[0, 0, 0])
        assert b["q1_min_singular_value"][g] == one["q1_min_singular_value"]
        assert b["q2_ellipsoid_volume"][g] == one["q2_ellipsoid_volume"]
        assert b["q3_epsilon"][g] == one["q3_epsilon"]
        assert bool(b["force_closure"][g]) == one["force_closure"]
    with pytest.raises(floatgrasp.FloatgraspError):
        floatgrasp.quality_batch(p, n, center=[0, 0, 0], measures=["q4"])
    with pytest.raises(ValueError):
        floatgrasp.quality_batch(p[:, :, :2], n, center=[0, 0, 0])


def test_errors_carry_the_rust_message():
    p = equilateral()
    with pytest.raises(floatgrasp.FloatgraspError, match="friction"):
        floatgrasp.quality(p, p, center=[0, 0, 0], friction=-1.0)
    with pytest.raises(ValueError, match="contact_model"):
        floatgrasp.quality(p, p, center=[0, 0, 0], contact_model="sticky")


def test_q3_agrees_with_scipy_qhull():
    pytest.importorskip("scipy")
    sys.path.insert(0, str(REPO / "bench"))
    import quality_batch_vs_scipy as peer

    p, n = random_sphere_grasps(300, 4, seed=11)
    b = floatgrasp.quality_batch(p, n, center=[0, 0, 0])
    for g in range(len(p)):
        contacts = [{"position": list(pi), "normal": list(ni)} for pi, ni in zip(p[g], n[g])]
        q1, q2, q3, fc = peer.scipy_quality(contacts)
        assert b["q1_min_singular_value"][g] == pytest.approx(q1, rel=1e-9, abs=1e-12)
        assert b["q2_ellipsoid_volume"][g] == pytest.approx(q2, rel=1e-7, abs=1e-12)
        assert b["q3_epsilon"][g] == pytest.approx(q3, rel=1e-7, abs=1e-9)
        if q3 > 1e-9:
            assert bool(b["force_closure"][g]) == fc


def test_batch_columns_follow_the_measures_asked_for():
    empty = floatgrasp.quality_batch(np.zeros((0, 4, 3)), np.zeros((0, 4, 3)), center=[0, 0, 0])
    assert {"q1_min_singular_value", "q3_epsilon", "force_closure"} <= set(empty)
    assert len(empty["q3_epsilon"]) == 0 and empty["errors"] == []
    p, n = random_sphere_grasps(5, 4, seed=5)
    bad = floatgrasp.quality_batch(p, np.zeros_like(n), center=[0, 0, 0], measures="q3,gws_volume")
    assert set(bad) == {"q3_epsilon", "gws_volume", "valid", "errors"}
    assert np.isnan(bad["gws_volume"]).all() and not bad["valid"].any()
