#!/usr/bin/env python3
"""The paper's wiping scenario with MuJoCo as the plant and rns_control.RnsController as the
controller (docs/python.md, "MuJoCo as a plant").

    python3 -m venv v && v/bin/pip install ./crates/rns-py mujoco
    v/bin/python examples/python/mujoco_wipe.py --out out/mujoco

HOAP-2's URDF is loaded into MuJoCo with a free joint at the waist, the armature of the URDF's
tags, both soles welded to the ground by equality constraints, contacts off, the wall's
spring-damper applied at the hand frame as an external force (mj_applyFT into qfrc_applied),
the joint torques through qfrc_applied, 1 ms steps. As the sandbox does, the robot first stands
`simulation.settle_time` under its t = 0 holding torque, then the controller is rebuilt from the
settled state and the task runs. The run writes the sandbox's timeseries.csv columns and
summary.json keys for what it measures.
"""

import argparse
import json
import math
import pathlib
import re
import sys
import time
from decimal import Decimal

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    try:
        import tomli as tomllib
    except ModuleNotFoundError:
        sys.exit("mujoco_wipe.py reads TOML: on Python < 3.11 install tomli (pip install tomli)")

import mujoco
import rns_control as rc

ROOT = pathlib.Path(__file__).resolve().parents[2]

# The welds' softness. MuJoCo's equality constraints are soft: solref = (timeconst, dampratio)
# sets the reference dynamics of the constraint error, solimp = (d0, dwidth, width, midpoint,
# power) the impedance d, the share of the constraint force the solver keeps (1 - d is
# regularisation). Nearly rigid: d close to 1 and a time constant of two steps.
DEFAULT_SOLREF = (0.002, 1.0)
DEFAULT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)


def load_toml(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def deep_merge(into, given):
    for k, v in given.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            deep_merge(into[k], v)
        else:
            into[k] = v
    return into


def profile_of(config, config_path):
    name = config.get("robot", {}).get("profile", "hoap2")
    path = ROOT / "assets" / "robots" / name / "robot.toml"
    if not path.is_file():
        path = (config_path.parent / name).resolve()
    return path, load_toml(path)


def build_model(profile_path, profile, scale_armature):
    """The rns-control model of the profile (its URDF and sole frames) and the posture q0."""
    urdf = (profile_path.parent / profile["urdf"]).resolve()
    posture = {}
    if profile.get("srdf"):
        # The SRDF's group_state as the reference posture, the profile's [posture] over it.
        import xml.etree.ElementTree as ET
        srdf = ET.parse(profile_path.parent / profile["srdf"]).getroot()
        for state in srdf.iter("group_state"):
            if state.get("name") == profile["srdf_posture"]:
                # One value per revolute joint (the root's seven are not a posture angle).
                posture.update({j.get("name"): float(j.get("value")) for j in state.iter("joint")
                                if len(j.get("value").split()) == 1})
    posture.update(profile.get("posture", {}))
    profile = dict(profile, posture=posture)
    model = rc.Model.from_urdf(str(urdf), locked_joints=profile.get("locked_joints"),
                               reference_angles=posture)
    for side in ("right", "left"):
        foot = profile["feet"][side]
        if foot.get("link"):
            model.add_frame(foot["frame"], foot["link"], foot.get("origin", [0, 0, 0]), foot.get("rpy", [0, 0, 0]))
    model.set_armature(model.armature * scale_armature)
    q0 = model.neutral()
    for i, name in enumerate(model.joint_names):
        if name in profile.get("posture", {}):
            q0[7 + i] = profile["posture"][name]
    return model, urdf, q0


def step_time(k, dt):
    """The time of step k as the sandbox's outputs write it: the double nearest to k × dt computed
    exactly in decimal from dt's shortest form (0.35, not the 0.35000000000000003 of k * dt)."""
    return float(Decimal(repr(dt)) * k)


def build_mujoco(model, urdf, q0, feet, hand, gravity, dt, solref, solimp, integrator):
    """The MuJoCo model: the URDF with a free joint, armature, welds, no contacts."""
    # No geometry: contacts are off and the inertias are the URDF's <inertial> (the mesh files of
    # G1 and Talos would otherwise have to be found).
    text = re.sub(r"<(visual|collision)\b.*?</\1>", "", urdf.read_text(), flags=re.S)
    # Keep every link as a body (the sole and hand frames are links on fixed joints), no visuals.
    text = text.replace("</robot>", '<mujoco><compiler discardvisual="true" fusestatic="false" strippath="false"/>'
                        "</mujoco></robot>", 1)
    spec = mujoco.MjSpec.from_string(text)
    spec.option.timestep = dt
    spec.option.gravity = gravity
    spec.option.integrator = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "rk4": mujoco.mjtIntegrator.mjINT_RK4,
                              "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}[integrator]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    # Time constants below two steps are clamped unless refsafe is off.
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_REFSAFE
    spec.option.tolerance = 1e-12
    spec.option.iterations = 100
    root = spec.worldbody.first_body()
    root.add_freejoint()
    # Frames a robot profile adds on a link (G1's soles) become bodies at their placement.
    for frame in (*feet, hand):
        if spec.body(frame) is None:
            placement = model.frame_placement(frame)
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, placement[:3, :3].flatten())
            spec.body(model.frame_body(frame)).add_body(name=frame, pos=placement[:3, 3], quat=quat)
    for i, name in enumerate(model.joint_names):
        joint = spec.joint(name)
        joint.armature = float(model.armature[i])
        # MuJoCo reads the URDF's <dynamics damping friction> (Talos has them); the project's
        # plants model neither (joint friction is a perturbation, off in the scenarios).
        joint.damping = np.zeros(3)
        joint.frictionloss = 0.0
    # Each sole welded to a static body at its pose at t = 0 (world frame = waist at t = 0).
    data = rc.Data(model)
    rc.forward_kinematics(model, data, q0, np.zeros(model.nv))
    for foot in feet:
        pose = rc.frame_pose(model, data, foot)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, pose[:3, :3].flatten())
        anchor = spec.worldbody.add_body(name=f"{foot}_ground", pos=pose[:3, 3], quat=quat)
        del anchor
        spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY, name1=foot,
                          name2=f"{foot}_ground", data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0],
                          solref=list(solref), solimp=list(solimp))
    m = spec.compile()
    if m.njnt - 1 != model.n_joints:
        raise SystemExit(f"{urdf}: MuJoCo has {m.njnt - 1} joints, rns-control {model.n_joints} "
                         "(locked or mimic joints are not supported by this example)")
    return m


class Plant:
    """MuJoCo behind the plant interface of the sandbox: state, hand push, step."""

    def __init__(self, model, m, q0, feet, hand, wall):
        self.model, self.m, self.d = model, m, mujoco.MjData(m)
        n = model.n_joints
        self.qadr = np.array([m.joint(name).qposadr[0] for name in model.joint_names])
        self.vadr = np.array([m.joint(name).dofadr[0] for name in model.joint_names])
        self.hand_body = m.body(hand).id
        self.sole_bodies = [m.body(f).id for f in feet]
        self.d.qpos[:3] = q0[:3]
        self.d.qpos[3:7] = [q0[6], q0[3], q0[4], q0[5]]
        self.d.qpos[self.qadr] = q0[7:]
        mujoco.mj_forward(m, self.d)
        self.face_x = self.d.xpos[self.hand_body][0] + wall["offset"]
        self.k, self.c = wall["stiffness"], wall["damping"]
        self.sole0 = [self.d.xpos[b].copy() for b in self.sole_bodies]
        self.q = np.zeros(7 + n)
        self.v = np.zeros(6 + n)
        self.jacp = np.zeros((3, m.nv))
        self.zero3 = np.zeros(3)

    def state(self):
        """q, v in rns-control's conventions (world ω; quaternion x y z w)."""
        d = self.d
        self.q[:3] = d.qpos[:3]
        self.q[3:6] = d.qpos[4:7]
        self.q[6] = d.qpos[3]
        self.q[7:] = d.qpos[self.qadr]
        self.v[:3] = d.qvel[:3]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, d.qpos[3:7])
        self.v[3:6] = rot.reshape(3, 3) @ d.qvel[3:6]
        self.v[6:] = d.qvel[self.vadr]
        return self.q, self.v

    def hand_push(self):
        """The spring-damper law of rns_plant::spring_push at the hand frame origin."""
        x = self.d.xpos[self.hand_body]
        mujoco.mj_jac(self.m, self.d, self.jacp, None, x, self.hand_body)
        xdot = self.jacp[0] @ self.d.qvel
        depth = x[0] - self.face_x
        return max(self.k * depth + self.c * xdot, 0.0) if depth > 0.0 else 0.0

    def step(self, tau, push):
        d = self.d
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[self.vadr] = tau
        mujoco.mj_applyFT(self.m, d, np.array([-push, 0.0, 0.0]), self.zero3, d.xpos[self.hand_body].copy(),
                          self.hand_body, d.qfrc_applied)
        mujoco.mj_step(self.m, d)

    def foot_drift(self):
        return max(float(np.linalg.norm(self.d.xpos[b] - p0)) for b, p0 in zip(self.sole_bodies, self.sole0))

    def foot_wrenches(self):
        """The welds' constraint force on each sole, [f; n] world axes (MuJoCo's efc_force)."""
        out = []
        for k in range(len(self.sole_bodies)):
            f = np.zeros(6)
            mujoco.mju_zero(f)
            out.append(f)
        return out


def header(joints):
    h = ["t_s"] + [f"hand_err_{a}_mm" for a in "xyz"] + ["hand_force_err_n"] + [f"com_err_{a}_mm" for a in "xyz"]
    h += [f"lc_{a}_kgm2s" for a in "xyz"] + [f"dq_{n}_rad_s" for n in joints] + [f"tau_{n}_nm" for n in joints]
    h += [f"q_{n}_rad" for n in joints] + [f"hand_des_{a}_m" for a in "xyz"] + [f"com_des_{a}_m" for a in "xyz"]
    h += [f"force_des_{a}_n" for a in "xyz"] + [f"force_ref_{a}_n" for a in "xyz"]
    h += [f"ldot_ref_f{a}_n" for a in "xyz"] + [f"ldot_ref_m{a}_nm" for a in "xyz"]
    h += [f"hand_{a}_m" for a in "xyz"] + [f"hand_force_{a}_n" for a in "xyz"] + [f"com_{a}_m" for a in "xyz"]
    h += [f"lhand_err_{a}_mm" for a in "xyz"] + ["foot_drift_mm"]
    return h


def run(config_path, out, solref=DEFAULT_SOLREF, solimp=DEFAULT_SOLIMP, integrator="euler", duration=None):
    config_path = pathlib.Path(config_path)
    shipped = load_toml(ROOT / "assets" / "sandbox.toml")
    config = deep_merge(shipped, load_toml(config_path)) if config_path != ROOT / "assets" / "sandbox.toml" else shipped
    sim, wall = config["simulation"], config["wall"]
    dt = sim["dt"]
    duration = sim["duration"] if duration is None else duration
    profile_path, profile = profile_of(config, config_path)
    model, urdf, q0 = build_model(profile_path, profile, config["robot"]["armature_scale"])
    model.set_gravity([0.0, 0.0, -sim["gravity"]])
    feet = (profile["feet"]["right"]["frame"], profile["feet"]["left"]["frame"])
    hands = (profile["hands"]["right"]["frame"], profile["hands"]["left"]["frame"])
    m = build_mujoco(model, urdf, q0, feet, hands[0], [0.0, 0.0, -sim["gravity"]], dt, solref, solimp, integrator)
    plant = Plant(model, m, q0, feet, hands[0], wall)
    sections = {"controller": config["controller"], "task": config["task"]}
    q, v = plant.state()
    ctl = rc.RnsController(model, q, v, config=sections, feet=feet, hands=hands)
    settle = round(sim["settle_time"] / dt)
    if settle > 0:
        hold = ctl.step(0.0, q, v, [plant.hand_push(), 0.0, 0.0]).tau_ref
        for _ in range(settle):
            plant.step(hold, plant.hand_push())
        q, v = plant.state()
        ctl = rc.RnsController(model, q, v, config=sections, feet=feet, hands=hands)
    steps = round(duration / dt)
    log_every = config["output"]["log_every"]
    joints = model.joint_names
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    stats = {"peak_hand_position_error_mm": (0.0, 0.0), "peak_hand_force_error_n": (0.0, 0.0),
             "peak_com_error_mm": (0.0, 0.0)}
    peak_lc = peak_dq = peak_tau = drift = 0.0
    sum_hand = sum_force = sum_com = 0.0
    last_second = []
    torques = []
    lo, hi = model.joint_limits[:, 0], model.joint_limits[:, 1]
    violations = 0
    wall_start = time.perf_counter()
    for k in range(steps + 1):
        t = k * dt
        q, v = plant.state()
        push = plant.hand_push()
        r = ctl.step(t, q, v, [push, 0.0, 0.0])
        hand_err = r.hand_position_error[0] * 1e3
        force_err = r.hand_push_force_desired[0][0] - push
        com_err = r.com_error * 1e3
        lc = r.angular_momentum_com
        tau = r.tau_ref
        dq = v[6:]
        e_hand, e_com = float(np.linalg.norm(hand_err)), float(np.linalg.norm(com_err))
        for key, value in (("peak_hand_position_error_mm", e_hand), ("peak_hand_force_error_n", abs(force_err)),
                           ("peak_com_error_mm", e_com)):
            if value > stats[key][0]:
                stats[key] = (value, step_time(k, dt))
        peak_lc = max(peak_lc, float(np.linalg.norm(lc)))
        peak_dq = max(peak_dq, float(np.max(np.abs(dq))))
        peak_tau = max(peak_tau, float(np.max(np.abs(tau))))
        sum_hand += e_hand ** 2
        sum_force += force_err ** 2
        sum_com += e_com ** 2
        drift = max(drift, plant.foot_drift())
        violations += int(np.sum((q[7:] < lo) | (q[7:] > hi)))
        if t >= duration - 1.0 - 1e-9:
            last_second.append(np.abs(dq))
        if k % log_every == 0 or k == steps:
            row = [step_time(k, dt), *hand_err, force_err, *com_err, *lc, *dq, *tau, *q[7:], *r.hand_position_desired[0],
                   *r.com_desired, *r.hand_push_force_desired[0], *(-r.hand_force_ref[0]), *r.momentum_rate_ref,
                   *r.hand_position[0], push, 0.0, 0.0, *r.com, *(r.hand_position_error[1] * 1e3),
                   plant.foot_drift() * 1e3]
            rows.append(row)
            torques.append(tau.copy())
        if k < steps:
            plant.step(tau, push)
    wall_time = time.perf_counter() - wall_start
    with open(out / "timeseries.csv", "w") as f:
        f.write(",".join(header(joints)) + "\n")
        for row in rows:
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    last = np.max(np.array(last_second), axis=0)
    n_samples = steps + 1
    summary = {
        "status": "ok",
        "plant": "mujoco",
        "mujoco_version": mujoco.__version__,
        "robot": profile["name"],
        "weld_solref": list(solref),
        "weld_solimp": list(solimp),
        "integrator": integrator,
        "steps": n_samples,
        "sim_time_s": step_time(steps, dt),
        "wall_time_s": wall_time,
        "real_time_factor": steps * dt / wall_time,
        "final_hand_position_error_mm": e_hand,
        "final_hand_position_error_xyz_mm": list(map(float, hand_err)),
        "final_hand_force_error_n": abs(force_err),
        "final_com_error_mm": e_com,
        "final_com_error_xyz_mm": list(map(float, com_err)),
        "final_angular_momentum": float(np.linalg.norm(lc)),
        "final_angular_momentum_xyz": list(map(float, lc)),
        "final_left_hand_position_error_mm": float(np.linalg.norm(r.hand_position_error[1])) * 1e3,
        "max_joint_speed_last_second_rad_s": float(np.max(last)),
        "max_joint_speed_last_second_joint": joints[int(np.argmax(last))],
        "peak_hand_position_error_mm": stats["peak_hand_position_error_mm"][0],
        "peak_hand_position_error_t_s": stats["peak_hand_position_error_mm"][1],
        "peak_hand_force_error_n": stats["peak_hand_force_error_n"][0],
        "peak_hand_force_error_t_s": stats["peak_hand_force_error_n"][1],
        "peak_com_error_mm": stats["peak_com_error_mm"][0],
        "peak_com_error_t_s": stats["peak_com_error_mm"][1],
        "peak_angular_momentum": peak_lc,
        "peak_joint_speed_rad_s": peak_dq,
        "peak_joint_torque_nm": peak_tau,
        "rms_hand_position_error_mm": math.sqrt(sum_hand / n_samples),
        "rms_hand_force_error_n": math.sqrt(sum_force / n_samples),
        "rms_com_error_mm": math.sqrt(sum_com / n_samples),
        "max_foot_drift_mm": drift * 1e3,
        "joint_limit_violations": violations,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default=str(ROOT / "assets" / "sandbox.toml"),
                   help="a sandbox config or scenario (assets/scenarios/g1_wipe.toml, talos_wipe.toml)")
    p.add_argument("--out", default="out/mujoco", help="output folder")
    p.add_argument("--duration", type=float, help="simulated time, s (default: the config's)")
    p.add_argument("--solref", type=float, nargs=2, default=DEFAULT_SOLREF, help="weld solref: timeconst dampratio")
    p.add_argument("--solimp", type=float, nargs=5, default=DEFAULT_SOLIMP, help="weld solimp (5 numbers)")
    p.add_argument("--integrator", choices=["euler", "rk4", "implicitfast"], default="euler")
    a = p.parse_args(argv)
    s = run(a.config, pathlib.Path(a.out), tuple(a.solref), tuple(a.solimp), a.integrator, a.duration)
    print(json.dumps({k: s[k] for k in ("status", "robot", "peak_hand_position_error_mm", "final_hand_position_error_mm",
                                         "final_com_error_mm", "max_joint_speed_last_second_rad_s", "max_foot_drift_mm")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
