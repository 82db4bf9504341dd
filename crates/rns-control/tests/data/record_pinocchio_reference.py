#!/usr/bin/env python3
"""Records crates/rns-control/tests/data/pinocchio_reference.json: Pinocchio's M, C + G, C, G,
CoM, CoM Jacobian, frame poses and frame Jacobians of Unitree G1 and PAL Talos at random states,
converted into rns-control's conventions (docs/conventions.md). Read by
crates/rns-control/tests/pinocchio_reference.rs. Not part of CI.

Run from the repository root (about a second):

    python3 -m venv target/pinocchio-venv        # once, at the repository root
    target/pinocchio-venv/bin/pip install "pin==3.4.0" "cmeel-eigen==3.4.0.2" \
        "cmeel-urdfdom==4.0.1" "cmeel-tinyxml2==10.0.0"
    target/pinocchio-venv/bin/python crates/rns-control/tests/data/record_pinocchio_reference.py

Versions (recorded 2026-12-20): Python 3.11, pin 3.4.0 (Pinocchio 3.4.0) with numpy 2.3; the pins
are those of bench/pinocchio/run.sh, which says why (pip otherwise resolves urdfdom 6 while the
wheel links urdfdom 4, and the module fails to import). The output depends only on Pinocchio, the
URDFs and the seed; the JSON names Pinocchio's version.

Conventions and the conversion (the same is written in the test's doc comment):
  * Pinocchio's free-flyer q = [r_B; quaternion x, y, z, w; θ in Pinocchio's joint order]; the
    project's q = (r_B, quaternion [i, j, k, w], θ in URDF order of appearance). Same quaternion
    (Hamilton, base → world), so only θ is permuted (by joint name).
  * Pinocchio's free-flyer velocity is the base twist in the base (local) frame, linear first:
    v_pin = [Rᵀ v_B; Rᵀ ω_B; Π θ̇] = T ν with T = diag(Rᵀ, Rᵀ, Π), ν = [v_B; ω_B; θ̇] the project's
    (world axes, linear velocity of the base origin), Π the joint permutation.
  * Generalized forces are dual to velocities (τ_pin · v_pin = τ · ν): τ = Tᵀ τ_pin.
    M = Tᵀ M_pin T.
  * Accelerations: a_pin = d/dt v_pin = T ν̇ + Ṫ ν with Ṫ ν = [Rᵀ (v_B × ω_B); 0; 0]. The
    project's C is RNEA at ν̇ = 0 (the base origin's classical acceleration zero), which is
    a_pin = Ṫ ν, not a_pin = 0: C + G = Tᵀ rnea_pin(q, v_pin, Ṫ ν) = Tᵀ (nle_pin + M_pin Ṫ ν).
    G = Tᵀ g_pin (no velocity, no difference).
  * Jacobians: rns-control's frame_jacobian gives [v_o; ω] of the frame origin in world axes,
    Pinocchio's LOCAL_WORLD_ALIGNED Jacobian the same quantity per v_pin: J = J_lwa T. Likewise
    the CoM Jacobian J_c = J_c,pin T.
  * Gravity (0, 0, -9.81) in both (rns-control's default, set explicitly on Pinocchio's model);
    armature 0 in both (Pinocchio reads none from a URDF; the URDFs carry no rns:armature).

States: per robot K seeded random states: θ uniform within the URDF limits, r_B uniform in
±0.1 m per axis, R_B uniform on SO(3) (a normalized Gaussian quaternion), ν uniform in ±1 per
entry (m/s, rad/s). Floats are written with Python's repr (shortest round-trip), so the test reads
exactly the doubles computed here. M is written as its upper triangle, row by row (Pinocchio's
CRBA fills only that triangle; the matrix is symmetric).
"""

import json
import pathlib
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parents[4]
OUT = pathlib.Path(__file__).resolve().parent / "pinocchio_reference.json"
SEED = 20261220
K = 6
GRAVITY = np.array([0.0, 0.0, -9.81])

ROBOTS = [
    {
        "name": "g1",
        "urdf": "assets/robots/g1/g1_29dof_rev_1_0.urdf",
        "frames": ["left_ankle_roll_link", "right_ankle_roll_link", "left_wrist_yaw_link", "right_wrist_yaw_link"],
    },
    {
        "name": "talos",
        "urdf": "assets/robots/talos/talos_reduced.urdf",
        "frames": ["left_sole_link", "right_sole_link", "gripper_left_base_link", "gripper_right_base_link"],
    },
]


def movable_joints_in_file_order(urdf_path):
    """(name, lower, upper) of the movable joints in URDF order of appearance (rns-control's DOF
    order)."""
    root = ET.parse(urdf_path).getroot()
    out = []
    for j in root.findall("joint"):
        kind = j.get("type")
        if kind == "fixed":
            continue
        if kind not in ("revolute", "prismatic"):
            sys.exit(f"{urdf_path}: joint {j.get('name')} of type {kind} is not handled by this script")
        lim = j.find("limit")
        out.append((j.get("name"), float(lim.get("lower")), float(lim.get("upper"))))
    return out


def skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def quat_to_matrix(x, y, z, w):
    """Hamilton unit quaternion → rotation matrix (nalgebra's UnitQuaternion::to_rotation_matrix)."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def floats(a):
    """A flat list of Python floats (row-major for matrices)."""
    return [float(x) for x in np.asarray(a).reshape(-1)]


def upper_triangle(m):
    n = m.shape[0]
    return [float(m[i, j]) for i in range(n) for j in range(i, n)]


def record_robot(spec, rng):
    urdf = ROOT / spec["urdf"]
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(np.concatenate([GRAVITY, np.zeros(3)]))
    data = model.createData()
    model0 = model.copy()
    model0.gravity = pin.Motion(np.zeros(6))
    data0 = model0.createData()
    assert np.all(model.armature == 0.0), "Pinocchio read an armature from the URDF"

    joints = movable_joints_in_file_order(urdf)
    n = len(joints)
    nv = 6 + n
    assert model.nv == nv and model.nq == nv + 1, (model.nq, model.nv, n)
    # Π: Pinocchio velocity index of each project DOF.
    pin_idx = []
    for name, _, _ in joints:
        jid = model.getJointId(name)
        assert jid < model.njoints, f"Pinocchio has no joint {name}"
        assert model.joints[jid].nq == 1 and model.joints[jid].nv == 1, name
        pin_idx.append(model.joints[jid].idx_v)
    perm = np.zeros((n, n))
    for i, k in enumerate(pin_idx):
        perm[k - 6, i] = 1.0
    frame_ids = []
    for f in spec["frames"]:
        assert model.existFrame(f), f"Pinocchio has no frame {f}"
        frame_ids.append(model.getFrameId(f))

    states = []
    for _ in range(K):
        theta = np.array([rng.uniform(lo, hi) for _, lo, hi in joints])
        r_b = rng.uniform(-0.1, 0.1, 3)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)  # [x, y, z, w]
        nu = rng.uniform(-1.0, 1.0, nv)

        rot = quat_to_matrix(*quat)
        t = np.zeros((nv, nv))
        t[0:3, 0:3] = rot.T
        t[3:6, 3:6] = rot.T
        t[6:, 6:] = perm
        q_pin = np.concatenate([r_b, quat, perm @ theta])
        v_pin = t @ nu
        a_conv = np.zeros(nv)  # Ṫ ν
        a_conv[0:3] = rot.T @ np.cross(nu[0:3], nu[3:6])

        pin.forwardKinematics(model, data, q_pin, v_pin)
        pin.updateFramePlacements(model, data)
        assert np.allclose(data.oMi[1].rotation, rot, rtol=0, atol=1e-15), "quaternion convention"

        m_pin = pin.crba(model, data, q_pin)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        nle_pin = pin.nonLinearEffects(model, data, q_pin, v_pin)
        b_pin = pin.rnea(model, data, q_pin, v_pin, a_conv)
        assert np.allclose(b_pin, nle_pin + m_pin @ a_conv, rtol=0, atol=1e-10 * np.abs(b_pin).max())
        c_pin = pin.rnea(model0, data0, q_pin, v_pin, a_conv)
        g_pin = pin.computeGeneralizedGravity(model, data, q_pin)
        com = pin.centerOfMass(model, data, q_pin)
        jc = pin.jacobianCenterOfMass(model, data, q_pin)

        m = t.T @ m_pin @ t
        frames = {}
        pin.computeJointJacobians(model, data, q_pin)
        pin.updateFramePlacements(model, data)
        for name, fid in zip(spec["frames"], frame_ids):
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED) @ t
            pose = data.oMf[fid]
            frames[name] = {
                "position": floats(pose.translation),
                "rotation": floats(pose.rotation),
                "jacobian": floats(jac),
            }
        states.append(
            {
                "base_position": floats(r_b),
                "base_quaternion_ijkw": floats(quat),
                "joints": floats(theta),
                "velocity": floats(nu),
                "mass_matrix_upper": upper_triangle(m),
                "nle": floats(t.T @ b_pin),
                "c": floats(t.T @ c_pin),
                "g": floats(t.T @ g_pin),
                "com": floats(com),
                "com_jacobian": floats(jc @ t),
                "frames": frames,
            }
        )
    return {
        "name": spec["name"],
        "urdf": spec["urdf"],
        "pinocchio_version": pin.__version__,
        "total_mass": float(pin.computeTotalMass(model)),
        "nv": nv,
        "joint_names": [name for name, _, _ in joints],
        "frame_names": spec["frames"],
        "states": states,
    }


def main():
    rng = np.random.default_rng(SEED)
    out = {
        "what": "Pinocchio reference for crates/rns-control/tests/pinocchio_reference.rs, written by record_pinocchio_reference.py (see its header)",
        "seed": SEED,
        "gravity": floats(GRAVITY),
        "robots": [record_robot(spec, rng) for spec in ROBOTS],
    }
    OUT.write_text(json.dumps(out, separators=(",", ":")) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)} ({OUT.stat().st_size} bytes), Pinocchio {pin.__version__}")


if __name__ == "__main__":
    main()
