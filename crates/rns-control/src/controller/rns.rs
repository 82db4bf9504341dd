//! The Reaction Null-Space motion/force controller step (paper eqs. 5–15).

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, UnitQuaternion, Vector3, Vector6};

use super::linalg::{cholesky_in_place, cholesky_solve_in_place, pinv_6xn, Mat6xN, MatNx6, SymPinv};
use super::{
    ContactQp, ContactQpInput, ControllerError, Distribution, FrictionCompensation, Gains, QpStepReport, Relaxation,
    StepReport, FRICTION_MODEL_SPEED,
};
use crate::task::{HandAxes, TaskDesired, TaskSpec, TaskTimeline};
use crate::SolePolygon;
use crate::{frame_jacobian, update_all, Configuration, Data, FrameId, Model};

/// End links in the order of the paper's 12-vectors: right foot, left foot, right hand, left hand.
const RF: usize = 0;
const LF: usize = 1;
const RH: usize = 2;
const LH: usize = 3;

/// The measured state handed to the controller every step.
#[derive(Clone, Copy, Debug)]
pub struct MeasuredState<'a> {
    /// Base pose and joint angles θ.
    pub q: &'a Configuration,
    /// `ν = [v_B; ω_B; θ̇]` (conventions).
    pub v: &'a DVector<f64>,
    /// Force each hand applies to the environment (right, left), N, world axes. The wrench on the
    /// robot is its negative.
    pub hand_push_force: [Vector3<f64>; 2],
}

/// Preallocated buffers of one step.
struct Workspace {
    jac: [Mat6xN; 4],
    m_bbl: Mat6xN,
    m_bbl_pinv: MatNx6,
    ml_chol: DMatrix<f64>,
    /// `M_l⁻¹ J_Hᵀ`, n × m with m = 6, 9 or 12 hand rows (3 per `position` hand, 6 per `pose`
    /// hand, right hand first), sized at construction.
    minv_jht: DMatrix<f64>,
    nu_n: DVector<f64>,
    nu_ref: DVector<f64>,
    m_nu: DVector<f64>,
    p_f: Mat6xN,
    p_f_pinv: MatNx6,
    hand_map: Mat6xN,
    hand_map_pinv: MatNx6,
    /// End-link positions relative to the waist origin, world axes (RF, LF, RH, LH).
    pos: [Vector3<f64>; 4],
}

/// The RNS controller: gains, the task timeline, the end-link frames, the initial targets, a
/// workspace and, with `distribution = "qp"`, the contact QP. `step` allocates nothing with the
/// pseudo-inverse distribution.
pub struct RnsController {
    gains: Gains,
    timeline: TaskTimeline,
    /// RF, LF, RH, LH.
    frames: [FrameId; 4],
    /// CoM at t = 0 (task offsets are added to it).
    com0: Vector3<f64>,
    /// Hand positions and orientations at t = 0, and the rows of each hand.
    hands: Hands,
    /// Diagonal of `S_H` per hand (1 = force axis).
    select: [Vector3<f64>; 2],
    ws: Workspace,
    report: StepReport,
    /// The contact QP (`distribution = "qp"`).
    qp: Option<ContactQp>,
}

/// The hands' targets at t = 0 and their rows (`task.*_hand.axes`).
struct Hands {
    /// Positions at t = 0 (the task's offsets are added to them).
    position0: [Vector3<f64>; 2],
    /// Orientations at t = 0 (held with `axes = "pose"`; the orientation error is reported for
    /// both modes).
    rotation0: [UnitQuaternion<f64>; 2],
    /// Rows per hand in `J_H`, `M_H`, `V̇_H`: 3 (`position`) or 6 (`pose`).
    rows: [usize; 2],
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    r.cross_matrix()
}

/// The movable joints between the model's root and `frame`, root first: the columns of the
/// frame's Jacobian that can be non-zero besides the base's.
fn chain_joints(model: &Model, frame: FrameId) -> Vec<&str> {
    let bodies = model.bodies();
    let mut link = Some(model.frame(frame).body);
    let mut names = Vec::new();
    while let Some(l) = link {
        let body = &bodies[l.index()];
        if let Some(j) = body.dof {
            names.push(model.joint_names()[j.index()].as_str());
        }
        link = body.parent;
    }
    names.reverse();
    names
}

impl RnsController {
    /// Builds the controller for `model` from validated gains and a task, taking the initial CoM
    /// and hand poses from `initial` (the state at t = 0, which is also written into `data`).
    /// A hand task with `axes = "pose"` on fewer than six joints is refused
    /// ([`ControllerError::PoseNeedsSixJoints`]).
    pub fn new(
        model: &Model,
        data: &mut Data,
        gains: Gains,
        task: &TaskSpec,
        initial_q: &Configuration,
        initial_v: &DVector<f64>,
    ) -> Result<Self, ControllerError> {
        gains.validate()?;
        let timeline = TaskTimeline::from_spec(task).map_err(|e| ControllerError::Task(e.to_string()))?;
        let frame = |key: &str, name: &str| {
            model.frame_id(name).ok_or_else(|| ControllerError::UnknownFrame {
                key: key.to_string(),
                frame: name.to_string(),
                known: model.frames().iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", "),
            })
        };
        let frames = [
            frame("task.feet[0]", &task.feet[0])?,
            frame("task.feet[1]", &task.feet[1])?,
            frame("task.right_hand.frame", &task.right_hand.frame)?,
            frame("task.left_hand.frame", &task.left_hand.frame)?,
        ];
        let (nv, n) = (model.nv(), model.n_joints());
        if initial_q.joints.len() != n {
            return Err(ControllerError::StateSize { what: "joint angles", got: initial_q.joints.len(), expected: n });
        }
        if initial_v.len() != nv {
            return Err(ControllerError::StateSize { what: "velocity", got: initial_v.len(), expected: nv });
        }
        let axes = [task.right_hand.axes, task.left_hand.axes];
        for (h, key) in ["task.right_hand", "task.left_hand"].into_iter().enumerate() {
            let joints = chain_joints(model, frames[RH + h]);
            // Six rows need six independent joint columns: with fewer, J_H M_l⁻¹ J_Hᵀ is singular
            // and the pseudo-inverse would silently give up on some pose directions.
            if axes[h] == HandAxes::Pose && joints.len() < 6 {
                return Err(ControllerError::PoseNeedsSixJoints {
                    key: format!("{key}.axes"),
                    frame: model.frame(frames[RH + h]).name.clone(),
                    joints: joints.len(),
                    names: joints.join(", "),
                });
            }
        }
        update_all(model, data, initial_q, initial_v);
        let com0 = data.com;
        let pose = |k: usize| data.frame_pose[frames[k].index()];
        let hands = Hands {
            position0: [pose(RH).translation.vector, pose(LH).translation.vector],
            rotation0: [pose(RH).rotation, pose(LH).rotation],
            rows: [axes[0].rows(), axes[1].rows()],
        };
        let sel = |a: [u8; 3]| Vector3::new(a[0] as f64, a[1] as f64, a[2] as f64);
        let select = [sel(gains.right_hand.force_axes), sel(gains.left_hand.force_axes)];
        let ws = Workspace {
            jac: std::array::from_fn(|_| Mat6xN::zeros(nv)),
            m_bbl: Mat6xN::zeros(nv),
            m_bbl_pinv: MatNx6::zeros(nv),
            ml_chol: DMatrix::zeros(n, n),
            minv_jht: DMatrix::zeros(n, hands.rows[0] + hands.rows[1]),
            nu_n: DVector::zeros(nv),
            nu_ref: DVector::zeros(nv),
            m_nu: DVector::zeros(nv),
            p_f: Mat6xN::zeros(12),
            p_f_pinv: MatNx6::zeros(12),
            hand_map: Mat6xN::zeros(12),
            hand_map_pinv: MatNx6::zeros(12),
            pos: [Vector3::zeros(); 4],
        };
        let qp = match gains.distribution {
            Distribution::PseudoInverse => None,
            Distribution::Qp => Some(build_contact_qp(model, data, &gains, &frames, initial_q)?),
        };
        Ok(Self { gains, timeline, frames, com0, hands, select, ws, report: StepReport::new(nv, n), qp })
    }

    /// The contact QP, with `distribution = "qp"`.
    pub fn contact_qp(&self) -> Option<&ContactQp> {
        self.qp.as_ref()
    }

    /// The gains in use.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The task timeline in use.
    pub fn timeline(&self) -> &TaskTimeline {
        &self.timeline
    }

    /// End-link frames: right foot, left foot, right hand, left hand.
    pub fn frames(&self) -> [FrameId; 4] {
        self.frames
    }

    /// Rows of each hand (right, left) in `J_H`, `M_H` and `V̇_H`: 3 with `axes = "position"`,
    /// 6 with `axes = "pose"`.
    pub fn hand_rows(&self) -> [usize; 2] {
        self.hands.rows
    }

    /// The report of the last step.
    pub fn report(&self) -> &StepReport {
        &self.report
    }

    /// The last computed `τ^ref`.
    pub fn torques(&self) -> &DVector<f64> {
        &self.report.tau_ref
    }

    /// One control step at time `t`: updates `data` with the measured state (kinematics, dynamics,
    /// CoM, momentum), then runs the paper's equation groups in order, each its own function:
    /// `momentum_rate_references` (8)(9), `null_space_motion` (11)(12),
    /// `acceleration_references` (5), `wrench_distribution` (13)(14), then, with
    /// `distribution = "qp"`, `contact_distribution` on the foot wrenches, and
    /// `joint_torques` (15). Allocates nothing with the pseudo-inverse distribution.
    pub fn step(
        &mut self,
        model: &Model,
        data: &mut Data,
        t: f64,
        state: &MeasuredState,
    ) -> Result<&StepReport, ControllerError> {
        let (nv, n) = (model.nv(), model.n_joints());
        if state.q.joints.len() != n {
            return Err(ControllerError::StateSize { what: "joint angles", got: state.q.joints.len(), expected: n });
        }
        if state.v.len() != nv {
            return Err(ControllerError::StateSize { what: "velocity", got: state.v.len(), expected: nv });
        }
        check_finite(t, state)?;
        update_all(model, data, state.q, state.v);
        let ws = &mut self.ws;
        for (k, jac) in ws.jac.iter_mut().enumerate() {
            frame_jacobian(model, data, self.frames[k], jac);
        }
        let g = &self.gains;
        let r = &mut self.report;
        r.t = t;
        let d = self.timeline.desired(t);
        momentum_rate_references(model, data, g, &self.com0, &d, state, r);
        let hands = HandRows { frames: &self.frames, hands: &self.hands, select: &self.select };
        // The hand block is 6, 9 or 12 rows (fixed when the controller was built); each size is
        // its own fixed-size instance, so that two `position` hands compute exactly what the
        // 3-row form always did.
        match ws.minv_jht.ncols() {
            6 => null_space_motion::<6>(data, g, &hands, &d, state, ws, r)?,
            9 => null_space_motion::<9>(data, g, &hands, &d, state, ws, r)?,
            _ => null_space_motion::<12>(data, g, &hands, &d, state, ws, r)?,
        }
        acceleration_references(data, g.pinv_rtol, &r.momentum_rate_ref, ws);
        r.acceleration_ref.copy_from(&ws.nu_ref);
        let ends = EndLinks { frames: &self.frames, select: &self.select };
        wrench_distribution(data, g, &ends, &d, state, ws, r);
        r.foot_wrench_paper = r.foot_wrench_ref;
        if let Some(qp) = &mut self.qp {
            contact_distribution(qp, data, &self.frames, ws, r);
            if r.qp.relaxed == Relaxation::MomentumRate {
                // The feet cannot give 𝓕_imp: (5) again for the momentum rate they do give, so that
                // the references still satisfy eq. (1).
                let achieved = r.momentum_rate_ref + r.qp.wrench_residual;
                acceleration_particular_solution(data, &achieved, ws);
                r.acceleration_ref.copy_from(&ws.nu_ref);
            }
        }
        joint_torques(data, n, ws, r);
        Ok(&self.report)
    }
}

/// The hands as [`null_space_motion`] needs them.
struct HandRows<'a> {
    /// RF, LF, RH, LH.
    frames: &'a [FrameId; 4],
    hands: &'a Hands,
    /// Diagonal of `S_H` per hand (translational axes; rotational axes are motion-controlled).
    select: &'a [Vector3<f64>; 2],
}

/// The end-link frames and the hand selections, as [`wrench_distribution`] needs them.
struct EndLinks<'a> {
    /// RF, LF, RH, LH.
    frames: &'a [FrameId; 4],
    /// Diagonal of `S_H` per hand.
    select: &'a [Vector3<f64>; 2],
}

fn gain(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

/// Eqs. (8)(9): the momentum-rate reference `𝓛̇^ref = [ṗ^ref; l̇_b^ref]`,
/// `ṗ^ref = m r̈_c^des + m K_dv ṙ_c^err + m K_pv r_c^err` and
/// `l̇_b^ref = l̇_c^des + K_dω l_c^err + m ṙ_bc × ṙ_c + m r_bc × r̈_c`, with `r̈_c = ṗ^ref / m`
/// and `l_c^des = l̇_c^des = 0`; `v_B × p` is added so that `𝓛̇^ref` is the momentum rate in the
/// sense of eq. (4) (docs/conventions.md). Writes `momentum_rate_ref` and the CoM and `l_c` fields.
fn momentum_rate_references(
    model: &Model,
    data: &Data,
    g: &Gains,
    com0: &Vector3<f64>,
    d: &TaskDesired,
    state: &MeasuredState,
    r: &mut StepReport,
) {
    let v = state.v;
    let v_b = Vector3::new(v[0], v[1], v[2]);
    let m = model.total_mass();
    let p = data.momentum.fixed_rows::<3>(0).into_owned();
    let rc_des = com0 + d.com.position;
    let e_c = rc_des - data.com;
    let de_c = d.com.velocity - data.com_velocity;
    let pdot_ref = m * (d.com.acceleration + gain(g.k_dv).component_mul(&de_c) + gain(g.k_pv).component_mul(&e_c));
    // Interpretation (SUMMARY.md): r̈_c in (9) is the reference CoM acceleration ṗ^ref / m.
    let rc_ddot = pdot_ref / m;
    let drbc = data.com_velocity - v_b;
    let l_c = data.angular_momentum_com;
    // l_c^des = 0 and l̇_c^des = 0 (section 4).
    let mut ldot_b_ref =
        gain(g.k_domega).component_mul(&(-l_c)) + m * drbc.cross(&data.com_velocity) + m * data.r_bc.cross(&rc_ddot);
    // (9) is the true time derivative of l_b about the moving waist origin; the momentum rate of
    // the equation of motion (eq. 4) adds v_B × p (docs/conventions.md).
    ldot_b_ref += v_b.cross(&p);
    let mut ldot_ref = Vector6::zeros();
    ldot_ref.fixed_rows_mut::<3>(0).copy_from(&pdot_ref);
    ldot_ref.fixed_rows_mut::<3>(3).copy_from(&ldot_b_ref);
    r.momentum_rate_ref = ldot_ref;
    r.com_desired = rc_des;
    r.com = data.com;
    r.com_error = e_c;
    r.angular_momentum_com = l_c;
}

/// Eqs. (11)(12): the null-space vector `[V̇_Bn^ref; θ̈_n^ref] = [0; θ̈_nH^ref − K_d θ̇]` with
/// `θ̈_nH^ref = M_l⁻¹ J_Hᵀ S_H^⊥ M_H V̇_H^ref`, `M_H = (J_H M_l⁻¹ J_Hᵀ)⁺` and
/// `V̇_H^ref = V̇_H^des + K_Hv V_H^err + K_Hp X_H^err` over the `M` hand rows: the translational
/// rows of each hand, and with `axes = "pose"` its angular rows too, right hand first. The
/// angular rows of `V̇_H^ref` are `K_Hw (0 − ω) + K_Ho e_o` with `e_o = log(R_H(0) R_Hᵀ)` (the
/// orientation is held at its value at t = 0); they are motion-controlled (`S_H^⊥ = 1`).
/// Writes `ws.nu_n`, `null_space_acceleration` and the hand fields; fails when `M_l` is not
/// positive definite.
fn null_space_motion<const M: usize>(
    data: &Data,
    g: &Gains,
    hands: &HandRows,
    d: &TaskDesired,
    state: &MeasuredState,
    ws: &mut Workspace,
    r: &mut StepReport,
) -> Result<(), ControllerError>
where
    SMatrix<f64, M, M>: SymPinv,
{
    let v = state.v;
    let n = ws.ml_chol.nrows();
    let rows = hands.hands.rows;
    debug_assert_eq!(rows[0] + rows[1], M);
    // Hand row a of J_H: (hand, row of its frame Jacobian), rows 0..3 linear, 3..6 angular.
    let row_of = |a: usize| if a < rows[0] { (0, a) } else { (1, a - rows[0]) };
    // Where hand h's rows start.
    let offset = [0, rows[0]];
    // M_l (with armature) → Cholesky; M_l⁻¹ J_Hᵀ with J_H the hand rows (joint columns).
    ws.ml_chol.copy_from(&data.mass_matrix.view((6, 6), (n, n)));
    if !cholesky_in_place(&mut ws.ml_chol) {
        return Err(ControllerError::SingularInertia { t: r.t });
    }
    for a in 0..M {
        let (h, row) = row_of(a);
        for j in 0..n {
            ws.minv_jht[(j, a)] = ws.jac[RH + h][(row, 6 + j)];
        }
    }
    // Λ⁻¹ = J_H M_l⁻¹ J_Hᵀ needs J_H, so form it before solving in place.
    let mut lambda_inv = SMatrix::<f64, M, M>::zeros();
    {
        // Solve a copy column by column: minv_jht currently holds J_Hᵀ.
        cholesky_solve_in_place(&ws.ml_chol, &mut ws.minv_jht);
        for a in 0..M {
            let (ha, ra) = row_of(a);
            for b in 0..M {
                let mut s = 0.0;
                for j in 0..n {
                    s += ws.jac[RH + ha][(ra, 6 + j)] * ws.minv_jht[(j, b)];
                }
                lambda_inv[(a, b)] = s;
            }
        }
    }
    // M_H = (J_H M_l⁻¹ J_Hᵀ)⁻¹, as a pseudo-inverse so that an arm singularity drops only the
    // direction it loses.
    let m_h = lambda_inv.sym_pinv_with_path(g.pinv_rtol).0;
    let mut vdot_h = SVector::<f64, M>::zeros();
    let mut s_perp = SVector::<f64, M>::zeros();
    for h in 0..2 {
        let hg = if h == 0 { &g.right_hand } else { &g.left_hand };
        let des = &d.hands[h];
        let pose = data.frame_pose[hands.frames[RH + h].index()];
        let x_des = hands.hands.position0[h] + des.position;
        let x = pose.translation.vector;
        let vel = ws.jac[RH + h].fixed_rows::<3>(0) * v;
        let e_x = x_des - x;
        let acc =
            des.acceleration + gain(hg.k_hv).component_mul(&(des.velocity - vel)) + gain(hg.k_hp).component_mul(&e_x);
        vdot_h.fixed_rows_mut::<3>(offset[h]).copy_from(&acc);
        for a in 0..3 {
            s_perp[offset[h] + a] = 1.0 - hands.select[h][a];
        }
        r.hand_acceleration_ref[h] = acc;
        r.hand_position_desired[h] = x_des;
        r.hand_position[h] = x;
        r.hand_position_error[h] = e_x;
        // Orientation error, world axes: the rotation vector of R_des Rᵀ (R_des = R(0)), i.e.
        // the rotation that takes the current orientation to the desired one.
        let e_o = (hands.hands.rotation0[h] * pose.rotation.inverse()).scaled_axis();
        r.hand_orientation_error[h] = e_o;
        r.hand_angular_acceleration_ref[h] = if rows[h] == 6 {
            let omega = ws.jac[RH + h].fixed_rows::<3>(3) * v;
            let alpha = gain(hg.k_hw).component_mul(&(-omega)) + gain(hg.k_ho).component_mul(&e_o);
            vdot_h.fixed_rows_mut::<3>(offset[h] + 3).copy_from(&alpha);
            // Rotational axes are motion-controlled (S_H stays on the translational axes).
            s_perp.fixed_rows_mut::<3>(offset[h] + 3).fill(1.0);
            alpha
        } else {
            Vector3::zeros()
        };
    }
    // θ̈_nH^ref = M_l⁻¹ J_Hᵀ S_H^⊥ M_H V̇_H^ref
    let w = s_perp.component_mul(&(m_h * vdot_h));
    // (12): null-space vector with the joint damper.
    ws.nu_n.fixed_rows_mut::<6>(0).fill(0.0);
    for j in 0..n {
        let mut s = 0.0;
        for b in 0..M {
            s += ws.minv_jht[(j, b)] * w[b];
        }
        ws.nu_n[6 + j] = s - g.k_d * v[6 + j];
    }
    r.null_space_acceleration.copy_from(&ws.nu_n);
    Ok(())
}

/// Eq. (5): `[V̇_B^ref; θ̈^ref] = M_BBl⁺ (𝓛̇^ref − C_B + F_B) + (I − M_BBl⁺ M_BBl) [V̇_Bn; θ̈_n]`
/// with `F_B = 0`, written as `ν_n + M_BBl⁺ (𝓛̇^ref − C_B − M_BBl ν_n)`. Forms `M_BBl⁺` and writes
/// `ws.nu_ref`.
fn acceleration_references(data: &Data, pinv_rtol: f64, ldot_ref: &Vector6<f64>, ws: &mut Workspace) {
    ws.m_bbl.copy_from(&data.mass_matrix.rows(0, 6));
    pinv_6xn(&ws.m_bbl, pinv_rtol, &mut ws.m_bbl_pinv);
    acceleration_particular_solution(data, ldot_ref, ws);
}

/// The solve of eq. (5) with the `M_BBl⁺` already in `ws` (see [`acceleration_references`]).
fn acceleration_particular_solution(data: &Data, ldot_ref: &Vector6<f64>, ws: &mut Workspace) {
    let c_b = data.bias_velocity.fixed_rows::<6>(0).into_owned();
    // F_B = 0: nothing acts directly on the waist in this scenario.
    let rhs = ldot_ref - c_b - &ws.m_bbl * &ws.nu_n;
    ws.nu_ref.copy_from(&ws.nu_n);
    ws.nu_ref.gemv(1.0, &ws.m_bbl_pinv, &rhs, 1.0);
}

/// Eqs. (13)(14): `𝓕_imp = 𝓛̇^ref + G_B` distributed over the four end links by `P_f⁺` plus the
/// internal forces `f_I` (virtual linkage `E`) and the internal foot moments `m_I`, chosen so that
/// the hands get `S_H f_H^ref`, `f_H^ref = f_H^des + K_Hf (f_H^des − f_H)`. Writes the foot
/// wrenches, hand forces, internal forces and moments, `𝓕_imp`, the force fields and `ws.pos`.
///
/// A `pose` hand's wrench has a moment too. Its rows of (14) are `m_I,H = S_H,m n_H^ref` (the
/// second block row of (13) is `m_FH = m_I`), with `S_H,m = 0` (rotational axes motion-controlled)
/// and `n_H^ref = 0`: the hand moment is exactly zero, so its columns `−P_f⁺ P_m` add nothing to
/// the forces and the remaining rows are the force rows solved here. The 6-row hand wrench
/// therefore distributes exactly as the 3-row one, and (15) gets `J_H,ωᵀ · 0`.
fn wrench_distribution(
    data: &Data,
    g: &Gains,
    ends: &EndLinks,
    d: &TaskDesired,
    state: &MeasuredState,
    ws: &mut Workspace,
    r: &mut StepReport,
) {
    let r_b = state.q.base.translation.vector;
    for (e, p_e) in ws.pos.iter_mut().enumerate() {
        *p_e = data.frame_pose[ends.frames[e].index()].translation.vector - r_b;
    }
    for (e, p_e) in ws.pos.iter().enumerate() {
        ws.p_f.fixed_view_mut::<3, 3>(0, 3 * e).copy_from(&Matrix3::identity());
        ws.p_f.fixed_view_mut::<3, 3>(3, 3 * e).copy_from(&skew(p_e));
    }
    pinv_6xn(&ws.p_f, g.pinv_rtol, &mut ws.p_f_pinv);
    let f_imp = r.momentum_rate_ref + data.bias_gravity.fixed_rows::<6>(0);
    r.impressed_wrench = f_imp;
    let f0: SMatrix<f64, 12, 1> = SMatrix::from_iterator((0..12).map(|i| ws.p_f_pinv.row(i).dot(&f_imp.transpose())));
    let e_mat = internal_force_map(&ws.pos);
    // −P_f⁺ P_m restricted to the foot moments (no internal moment at the point-contact
    // hands): every P_m block is [0; I], so each foot's columns are −P_f⁺[:, 3..6].
    let mut pm_cols = SMatrix::<f64, 12, 3>::zeros();
    for i in 0..12 {
        for c in 0..3 {
            pm_cols[(i, c)] = -ws.p_f_pinv[(i, 3 + c)];
        }
    }
    // [E  −P_f⁺P_m]_H: the six hand rows.
    for row in 0..6 {
        for c in 0..6 {
            ws.hand_map[(row, c)] = e_mat[(6 + row, c)];
        }
        for c in 0..3 {
            ws.hand_map[(row, 6 + c)] = pm_cols[(6 + row, c)];
            ws.hand_map[(row, 9 + c)] = pm_cols[(6 + row, c)];
        }
    }
    pinv_6xn(&ws.hand_map, g.pinv_rtol, &mut ws.hand_map_pinv);
    let mut rhs_h = Vector6::zeros();
    for h in 0..2 {
        let hg = if h == 0 { &g.right_hand } else { &g.left_hand };
        let push_des = d.hands[h].push_force;
        let f_des = -push_des;
        let f_meas = -state.hand_push_force[h];
        let f_ref = f_des + gain(hg.k_hf).component_mul(&(f_des - f_meas));
        r.hand_force_feedback[h] = f_ref;
        r.hand_push_force_desired[h] = push_des;
        r.hand_push_force[h] = state.hand_push_force[h];
        r.hand_force_error[h] = push_des - state.hand_push_force[h];
        for a in 0..3 {
            rhs_h[3 * h + a] = ends.select[h][a] * f_ref[a] - f0[6 + 3 * h + a];
        }
        // Friction compensation on the motion axes S_H^⊥ of the hand wrench (off: the paper,
        // and nothing is added).
        if hg.friction_compensation != FrictionCompensation::Off {
            let s_perp = Vector3::repeat(1.0) - ends.select[h];
            let f_comp = match hg.friction_compensation {
                FrictionCompensation::Off => Vector3::zeros(),
                FrictionCompensation::Model => {
                    let normal = ends.select[h].component_mul(&push_des).norm();
                    let u = s_perp.component_mul(&d.hands[h].velocity);
                    -u * (hg.friction_coefficient * normal / u.norm().max(FRICTION_MODEL_SPEED))
                }
                FrictionCompensation::Measured => s_perp.component_mul(&f_meas),
            };
            r.hand_friction_compensation[h] = f_comp;
            for a in 0..3 {
                rhs_h[3 * h + a] += f_comp[a];
            }
        }
    }
    let mut sol = [0.0; 12];
    for (i, s) in sol.iter_mut().enumerate() {
        *s = ws.hand_map_pinv.row(i).dot(&rhs_h.transpose());
    }
    let f_i = Vector6::from_column_slice(&sol[0..6]);
    let m_r = Vector3::from_column_slice(&sol[6..9]);
    let m_l = Vector3::from_column_slice(&sol[9..12]);
    let f_fh = f0 + e_mat * f_i + pm_cols * (m_r + m_l);
    r.internal_forces = f_i;
    r.internal_moments = [m_r, m_l];
    for (foot, m_foot) in [(RF, m_r), (LF, m_l)] {
        let mut w6 = Vector6::zeros();
        w6.fixed_rows_mut::<3>(0).copy_from(&f_fh.fixed_rows::<3>(3 * foot));
        w6.fixed_rows_mut::<3>(3).copy_from(&m_foot);
        r.foot_wrench_ref[foot] = w6;
    }
    for h in 0..2 {
        r.hand_force_ref[h] = f_fh.fixed_rows::<3>(6 + 3 * h).into_owned();
    }
}

/// The contact QP after (13)(14) ([`ContactQp`]): the same `𝓕_imp` and hand forces, the foot
/// wrenches closest to the paper's that satisfy the contact constraints. Writes
/// `foot_wrench_ref` and `qp`.
fn contact_distribution(qp: &mut ContactQp, data: &Data, frames: &[FrameId; 4], ws: &Workspace, r: &mut StepReport) {
    let mut feet_wrench = r.impressed_wrench;
    for h in 0..2 {
        let f = r.hand_force_ref[h];
        let n = ws.pos[RH + h].cross(&f);
        feet_wrench -= Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
    }
    let rotation = |k: usize| *data.frame_pose[frames[k].index()].rotation.to_rotation_matrix().matrix();
    let input = ContactQpInput {
        sole_rotation: [rotation(RF), rotation(LF)],
        sole_offset: [ws.pos[RF], ws.pos[LF]],
        feet_wrench,
        target: r.foot_wrench_ref,
    };
    let out = qp.distribute(&input);
    r.foot_wrench_ref = out.foot_wrench;
    r.qp = QpStepReport {
        relaxed: out.relaxed,
        solved: out.solved,
        iterations: out.iterations,
        wrench_residual: out.wrench_residual,
    };
}

/// Eq. (15): `τ^ref = M_Blᵀ V̇_B^ref + M_l θ̈^ref + c_l + g_l − J_Fᵀ 𝓕_F^ref − J_Hᵀ f_H^ref`.
fn joint_torques(data: &Data, n: usize, ws: &mut Workspace, r: &mut StepReport) {
    // M_Blᵀ V̇_B^ref + M_l θ̈^ref = the joint rows of M ν̇^ref.
    ws.m_nu.gemv(1.0, &data.mass_matrix, &ws.nu_ref, 0.0);
    for j in 0..n {
        let mut tau = ws.m_nu[6 + j] + data.bias_velocity[6 + j] + data.bias_gravity[6 + j];
        for (foot, wrench) in [(RF, r.foot_wrench_ref[0]), (LF, r.foot_wrench_ref[1])] {
            tau -= ws.jac[foot].column(6 + j).dot(&wrench);
        }
        for h in 0..2 {
            tau -= ws.jac[RH + h].fixed_view::<3, 1>(0, 6 + j).dot(&r.hand_force_ref[h]);
        }
        r.tau_ref[j] = tau;
    }
}

/// The contact QP of a controller: the sole polygons from the config override or the URDF
/// collision boxes of the task's sole frames, the solvers scaled for the initial posture with
/// each foot carrying half the weight.
fn build_contact_qp(
    model: &Model,
    data: &Data,
    gains: &Gains,
    frames: &[FrameId; 4],
    initial_q: &Configuration,
) -> Result<ContactQp, ControllerError> {
    let s = &gains.qp;
    let polygon = |k: usize, key: &str, given: &[[f64; 2]]| {
        let key = format!("controller.qp.{key}");
        if given.is_empty() {
            model.sole_polygon(frames[k]).map_err(|e| ControllerError::SolePolygon {
                key,
                message: format!("is empty, so the polygon comes from the URDF, but: {e}"),
            })
        } else {
            SolePolygon::from_vertices(given).map_err(|e| ControllerError::SolePolygon { key, message: e.to_string() })
        }
    };
    let polygons = [polygon(RF, "right_sole", &s.right_sole)?, polygon(LF, "left_sole", &s.left_sole)?];
    let r_b = initial_q.base.translation.vector;
    let pose = |k: usize| data.frame_pose[frames[k].index()];
    let half = 0.5 * model.total_mass() * model.gravity().norm();
    let mut nominal = ContactQpInput {
        sole_rotation: [
            *pose(RF).rotation.to_rotation_matrix().matrix(),
            *pose(LF).rotation.to_rotation_matrix().matrix(),
        ],
        sole_offset: [pose(RF).translation.vector - r_b, pose(LF).translation.vector - r_b],
        feet_wrench: Vector6::zeros(),
        target: [Vector6::zeros(); 2],
    };
    for k in 0..2 {
        let f = nominal.sole_rotation[k] * Vector3::new(0.0, 0.0, half);
        nominal.target[k] = Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
        let n = nominal.sole_offset[k].cross(&f);
        nominal.feet_wrench += Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
    }
    ContactQp::new(s, polygons, &nominal)
}

/// `E` of eq. (13): the virtual linkage of Williams & Khatib (the paper's ref. \[14\]). Column k is a
/// unit tension between one pair of end links (RF–LF, RF–RH, RF–LH, LF–RH, LF–LH, RH–LH): force
/// `+u` on the first and `−u` on the second along the line joining them, so the pair exerts no
/// net force and no net moment on B (`P_f E = 0`), and `f_I` are the six pair tensions in N.
pub fn internal_force_map(pos: &[Vector3<f64>; 4]) -> SMatrix<f64, 12, 6> {
    const PAIRS: [(usize, usize); 6] = [(RF, LF), (RF, RH), (RF, LH), (LF, RH), (LF, LH), (RH, LH)];
    let mut e = SMatrix::<f64, 12, 6>::zeros();
    for (c, &(a, b)) in PAIRS.iter().enumerate() {
        let d = pos[b] - pos[a];
        let u = d / d.norm().max(f64::MIN_POSITIVE);
        // Tension pulls each end link toward the other.
        e.fixed_view_mut::<3, 1>(3 * a, c).copy_from(&u);
        e.fixed_view_mut::<3, 1>(3 * b, c).copy_from(&(-u));
    }
    e
}

fn check_finite(t: f64, s: &MeasuredState) -> Result<(), ControllerError> {
    let bad = |what| Err(ControllerError::NonFiniteState { t, what });
    if !t.is_finite() {
        return bad("time");
    }
    let b = &s.q.base;
    if !b.translation.vector.iter().all(|x| x.is_finite()) || !b.rotation.coords.iter().all(|x| x.is_finite()) {
        return bad("base pose");
    }
    if !s.q.joints.iter().all(|x| x.is_finite()) {
        return bad("joint angles");
    }
    if !s.v.iter().all(|x| x.is_finite()) {
        return bad("velocity");
    }
    if !s.hand_push_force.iter().all(|f| f.iter().all(|x| x.is_finite())) {
        return bad("hand force");
    }
    Ok(())
}
