"""The dynamics through Python against the Rust results on the same random states."""

import numpy as np
import pytest

import rns_control as rc

# The same code on the same numbers gives the same bits; 1e-12 relative to each quantity's size
# leaves room only for a different order of floating-point operations, which there must not be.
TOL = 1e-12


def close(a, b):
    scale = max(1.0, float(np.max(np.abs(b))))
    return float(np.max(np.abs(a - b))) <= TOL * scale


def test_update_all_matches_rust(hoap2, reference):
    data = rc.Data(hoap2)
    assert len(reference["states"]) == 5
    for s in reference["states"]:
        rc.update_all(hoap2, data, s["q"], s["v"])
        assert data.mass_matrix.shape == (hoap2.nv, hoap2.nv)
        assert close(data.mass_matrix, s["mass_matrix"])
        assert close(data.bias_velocity, s["bias_velocity"])
        assert close(data.bias_gravity, s["bias_gravity"])
        assert close(data.com, s["com"])
        assert close(data.momentum, s["momentum"])
        assert close(data.angular_momentum_com, s["angular_momentum_com"])
        for frame, jac in s["jacobians"].items():
            j = rc.frame_jacobian(hoap2, data, frame)
            assert j.shape == (6, hoap2.nv)
            assert close(j, jac), frame


def test_single_algorithms_give_what_update_all_gives(hoap2, reference):
    s = reference["states"][2]
    data = rc.Data(hoap2)
    rc.forward_kinematics(hoap2, data, s["q"], s["v"])
    m = rc.mass_matrix(hoap2, data)
    c, g = rc.bias_terms(hoap2, data)
    assert close(m, s["mass_matrix"]) and close(c, s["bias_velocity"]) and close(g, s["bias_gravity"])
    assert close(rc.gravity_terms(hoap2, data), s["bias_gravity"])
    assert close(rc.center_of_mass(hoap2, data), s["com"])
    assert close(rc.momentum(hoap2, data), s["momentum"])
    # M is symmetric positive definite with the armature on the joint diagonal.
    assert np.array_equal(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_gravity_terms_are_the_weight(hoap2, reference):
    """G's base force row is the weight m g (eq. 1): an independent check of the numbers."""
    data = rc.Data(hoap2)
    s = reference["states"][0]
    rc.update_all(hoap2, data, s["q"], np.zeros(hoap2.nv))
    assert data.bias_gravity[:3] == pytest.approx([0.0, 0.0, 9.81 * hoap2.total_mass], abs=1e-12)
    assert np.max(np.abs(data.bias_velocity)) == 0.0


def test_model_description(hoap2):
    assert hoap2.n_joints == 20 and hoap2.nv == 26 and hoap2.nq == 27
    assert hoap2.joint_names[:2] == ["RLEG1", "RLEG2"] and hoap2.joint_names[-1] == "LARM4"
    assert {"RLEGEE", "LLEGEE", "RARMEE", "LARMEE"} <= set(hoap2.frame_names)
    assert hoap2.joint_limits.shape == (20, 2) and np.all(hoap2.joint_limits[:, 0] < hoap2.joint_limits[:, 1])
    assert hoap2.effort_limits.shape == (20,) and hoap2.armature.shape == (20,)
    assert hoap2.total_mass == pytest.approx(6.2431648, abs=1e-6)
    poly = hoap2.sole_polygon("RLEGEE")
    # The footprint of the sole box: x in [-0.040, 0.058], y in [-0.0315, 0.0315] m.
    assert poly.min(axis=0) == pytest.approx([-0.040, -0.0315], abs=1e-9)
    assert poly.max(axis=0) == pytest.approx([0.058, 0.0315], abs=1e-9)
    q = hoap2.neutral()
    assert q.shape == (27,) and q[6] == 1.0


def test_frame_pose_and_velocity(hoap2, reference):
    s = reference["states"][1]
    data = rc.Data(hoap2)
    rc.update_all(hoap2, data, s["q"], s["v"])
    pose = rc.frame_pose(hoap2, data, "RARMEE")
    assert pose.shape == (4, 4) and np.allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    twist = rc.frame_velocity(hoap2, data, "RARMEE")
    assert close(twist, s["jacobians"]["RARMEE"] @ s["v"]) or np.allclose(twist, s["jacobians"]["RARMEE"] @ s["v"], atol=1e-12)
