"""`floatgrasp.Hand` against the `grasp hand` report, finite differences of its own
fingertip poses, an IK round trip, and (when installed) pinocchio."""

import json

import numpy as np
import pytest

import floatgrasp
from conftest import THIRD_PARTY


@pytest.fixture(scope="module")
def hand():
    return floatgrasp.Hand.dexmart_like()


def test_structure(hand):
    assert hand.palm_link
    names = [f["name"] for f in hand.fingers]
    assert len(names) == 5 and "index" in names and "thumb" in names
    n = len(hand.joint_names)
    lo, hi = hand.joint_limits
    assert lo.shape == hi.shape == (n,) and np.all(lo <= hi)
    for f in hand.fingers:
        assert f["joints"] and all(0 <= i < n for i in f["q_indices"])
    assert "Hand(" in repr(hand)


def test_poses_and_jacobians_match_the_cli(hand, grasp_cli):
    code, out, err = grasp_cli("hand", "--mid")
    assert code == 0, err
    report = json.loads(out)
    q = hand.mid_configuration()
    poses = hand.fingertip_poses(q)
    jac = hand.jacobians(q)
    assert len(poses) == len(jac) == len(report["fingers"])
    names = hand.joint_names
    for f, rf in enumerate(report["fingers"]):
        assert poses[f].shape == (4, 4) and jac[f].shape == (6, len(q))
        np.testing.assert_allclose(poses[f][:3, 3], rf["tip_position"], atol=1e-12)
        np.testing.assert_allclose(poses[f][:3, :3], rf["tip_rotation"], atol=1e-12)
        reported = np.asarray(rf["jacobian_actuated"])
        for c, joint in enumerate(rf["actuated_joints"]):
            np.testing.assert_allclose(jac[f][:, names.index(joint)], reported[:, c], atol=1e-12)
        others = [i for i, n in enumerate(names) if n not in rf["actuated_joints"]]
        assert np.all(jac[f][:, others] == 0.0)


def test_jacobian_is_the_derivative_of_the_poses(hand):
    q = hand.mid_configuration()
    jac = hand.jacobians(q)
    h = 1e-6
    for k in range(len(q)):
        dq = np.zeros_like(q)
        dq[k] = h
        plus, minus = hand.fingertip_poses(q + dq), hand.fingertip_poses(q - dq)
        for f in range(len(plus)):
            dp = (plus[f][:3, 3] - minus[f][:3, 3]) / (2 * h)
            np.testing.assert_allclose(jac[f][:3, k], dp, atol=1e-7)
            # Angular velocity: the skew part of dR R^T.
            dr = (plus[f][:3, :3] - minus[f][:3, :3]) / (2 * h)
            w = dr @ hand.fingertip_poses(q)[f][:3, :3].T
            omega = np.array([w[2, 1], w[0, 2], w[1, 0]])
            np.testing.assert_allclose(jac[f][3:, k], omega, atol=1e-7)


def test_ik_round_trip(hand):
    q_goal = hand.mid_configuration()
    f = [x["name"] for x in hand.fingers].index("index")
    i = hand.fingers[f]["q_indices"][1]
    q_goal[i] += 0.25
    target = hand.fingertip_poses(q_goal)[f][:3, 3]
    q, converged = hand.ik("index", target, hand.mid_configuration())
    assert converged
    np.testing.assert_allclose(hand.fingertip_poses(q)[f][:3, 3], target, atol=1e-7)
    far = target + np.array([1.0, 0.0, 0.0])
    _, converged = hand.ik(f, far, hand.mid_configuration())
    assert not converged


def test_bad_input_raises_with_the_fix(hand, tmp_path):
    with pytest.raises(floatgrasp.FloatgraspError, match="configuration"):
        hand.fingertip_poses([0.0])
    with pytest.raises(floatgrasp.FloatgraspError, match="no finger `pinky`"):
        hand.ik("pinky", [0, 0, 0], hand.mid_configuration())
    with pytest.raises(floatgrasp.FloatgraspError):
        floatgrasp.Hand.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(floatgrasp.FloatgraspError):
        floatgrasp.Hand.from_urdf(bad)


def test_third_party_hand_loads():
    h = floatgrasp.Hand.from_urdf(THIRD_PARTY / "allegro_hand_right.urdf")
    assert len(h.fingers) == 4
    q = h.mid_configuration()
    assert all(j.shape == (6, len(q)) for j in h.jacobians(q))


def test_against_pinocchio():
    pin = pytest.importorskip("pinocchio")

    urdf = str(THIRD_PARTY / "allegro_hand_right.urdf")
    h = floatgrasp.Hand.from_urdf(urdf)
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    q = h.mid_configuration()
    qp = pin.neutral(model)
    for name, value in zip(h.joint_names, q):
        qp[model.joints[model.getJointId(name)].idx_q] = value
    pin.forwardKinematics(model, data, qp)
    pin.computeJointJacobians(model, data, qp)
    pin.updateFramePlacements(model, data)
    palm = model.getFrameId(h.palm_link)
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    # The palm does not move with q (no joint above it), so palm-frame velocities are the
    # world-aligned ones rotated into the palm's axes.
    assert np.allclose(pin.getFrameJacobian(model, data, palm, world), 0.0)
    r_palm = data.oMf[palm].rotation
    for f, pose, jac in zip(h.fingers, h.fingertip_poses(q), h.jacobians(q)):
        tip = model.getFrameId(f["tip_link"])
        rel = data.oMf[palm].inverse() * data.oMf[tip]
        np.testing.assert_allclose(pose[:3, 3], rel.translation, atol=1e-9)
        np.testing.assert_allclose(pose[:3, :3], rel.rotation, atol=1e-9)
        jp = pin.getFrameJacobian(model, data, tip, world)
        for c, name in enumerate(h.joint_names):
            v = model.joints[model.getJointId(name)].idx_v
            np.testing.assert_allclose(jac[:3, c], r_palm.T @ jp[:3, v], atol=1e-9)
            np.testing.assert_allclose(jac[3:, c], r_palm.T @ jp[3:, v], atol=1e-9)
