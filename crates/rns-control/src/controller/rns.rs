//! The Reaction Null-Space motion/force controller step (paper eqs. 5–15).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, Vector3, Vector6};

use super::linalg::{cholesky_in_place, cholesky_solve_in_place, pinv_6xn, sym_pinv_6, Mat6xN, MatNx6};
use super::{ControllerError, Gains, StepReport};
use crate::task::{TaskSpec, TaskTimeline};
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
    minv_jht: DMatrix<f64>,
    nu_n: DVector<f64>,
    nu_ref: DVector<f64>,
    m_nu: DVector<f64>,
    p_f: Mat6xN,
    p_f_pinv: MatNx6,
    hand_map: Mat6xN,
    hand_map_pinv: MatNx6,
}

/// The RNS controller: gains, the task timeline, the end-link frames, the initial targets and a
/// workspace. `step` allocates nothing.
pub struct RnsController {
    gains: Gains,
    timeline: TaskTimeline,
    /// RF, LF, RH, LH.
    frames: [FrameId; 4],
    /// CoM at t = 0 (task offsets are added to it).
    com0: Vector3<f64>,
    /// Hand positions at t = 0.
    hand0: [Vector3<f64>; 2],
    /// Diagonal of `S_H` per hand (1 = force axis).
    select: [Vector3<f64>; 2],
    ws: Workspace,
    report: StepReport,
}

fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    r.cross_matrix()
}

impl RnsController {
    /// Builds the controller for `model` from validated gains and a task, taking the initial CoM
    /// and hand positions from `initial` (the state at t = 0, which is also written into `data`).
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
        update_all(model, data, initial_q, initial_v);
        let com0 = data.com;
        let hand0 = [
            data.frame_pose[frames[RH].index()].translation.vector,
            data.frame_pose[frames[LH].index()].translation.vector,
        ];
        let sel = |a: [u8; 3]| Vector3::new(a[0] as f64, a[1] as f64, a[2] as f64);
        let select = [sel(gains.right_hand.force_axes), sel(gains.left_hand.force_axes)];
        let ws = Workspace {
            jac: std::array::from_fn(|_| Mat6xN::zeros(nv)),
            m_bbl: Mat6xN::zeros(nv),
            m_bbl_pinv: MatNx6::zeros(nv),
            ml_chol: DMatrix::zeros(n, n),
            minv_jht: DMatrix::zeros(n, 6),
            nu_n: DVector::zeros(nv),
            nu_ref: DVector::zeros(nv),
            m_nu: DVector::zeros(nv),
            p_f: Mat6xN::zeros(12),
            p_f_pinv: MatNx6::zeros(12),
            hand_map: Mat6xN::zeros(12),
            hand_map_pinv: MatNx6::zeros(12),
        };
        Ok(Self { gains, timeline, frames, com0, hand0, select, ws, report: StepReport::new(nv, n) })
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

    /// The report of the last step.
    pub fn report(&self) -> &StepReport {
        &self.report
    }

    /// The last computed `τ^ref`.
    pub fn torques(&self) -> &DVector<f64> {
        &self.report.tau_ref
    }

    /// One control step at time `t`: updates `data` with the measured state (kinematics, dynamics,
    /// CoM, momentum), then computes in the paper's order 𝓛̇^ref (8)(9), the acceleration
    /// references (5) with the null-space vector (11)(12), the end-link wrench distribution
    /// (13)(14) and the joint torques (15). Allocates nothing.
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
        let v = state.v;
        let v_b = Vector3::new(v[0], v[1], v[2]);
        let r_b = state.q.base.translation.vector;

        // --- (8)(9): momentum-rate references -------------------------------------------------
        let m = model.total_mass();
        let p = data.momentum.fixed_rows::<3>(0).into_owned();
        let rc_des = self.com0 + d.com.position;
        let e_c = rc_des - data.com;
        let de_c = d.com.velocity - data.com_velocity;
        let k = |a: [f64; 3]| Vector3::from(a);
        let pdot_ref = m * (d.com.acceleration + k(g.k_dv).component_mul(&de_c) + k(g.k_pv).component_mul(&e_c));
        // Interpretation (SUMMARY.md): r̈_c in (9) is the reference CoM acceleration ṗ^ref / m.
        let rc_ddot = pdot_ref / m;
        let drbc = data.com_velocity - v_b;
        let l_c = data.angular_momentum_com;
        // l_c^des = 0 and l̇_c^des = 0 (section 4).
        let mut ldot_b_ref =
            k(g.k_domega).component_mul(&(-l_c)) + m * drbc.cross(&data.com_velocity) + m * data.r_bc.cross(&rc_ddot);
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

        // --- (11): hand motion in the null space -------------------------------------------------
        // M_l (with armature) → Cholesky; M_l⁻¹ J_Hᵀ with J_H the translational rows of both hands.
        ws.ml_chol.copy_from(&data.mass_matrix.view((6, 6), (n, n)));
        if !cholesky_in_place(&mut ws.ml_chol) {
            return Err(ControllerError::SingularInertia { t });
        }
        for h in 0..2 {
            let jac = &ws.jac[RH + h];
            for row in 0..3 {
                for j in 0..n {
                    ws.minv_jht[(j, 3 * h + row)] = jac[(row, 6 + j)];
                }
            }
        }
        // Λ⁻¹ = J_H M_l⁻¹ J_Hᵀ needs J_H, so form it before solving in place.
        let mut lambda_inv = Matrix6::<f64>::zeros();
        {
            // Solve a copy column by column: minv_jht currently holds J_Hᵀ.
            cholesky_solve_in_place(&ws.ml_chol, &mut ws.minv_jht);
            for a in 0..6 {
                let (ha, ra) = (a / 3, a % 3);
                for b in 0..6 {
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
        let m_h = sym_pinv_6(&lambda_inv, g.pinv_rtol);
        let mut vdot_h = Vector6::zeros();
        for h in 0..2 {
            let hg = if h == 0 { &g.right_hand } else { &g.left_hand };
            let des = &d.hands[h];
            let x_des = self.hand0[h] + des.position;
            let x = data.frame_pose[self.frames[RH + h].index()].translation.vector;
            let vel = ws.jac[RH + h].fixed_rows::<3>(0) * v;
            let e_x = x_des - x;
            let acc =
                des.acceleration + k(hg.k_hv).component_mul(&(des.velocity - vel)) + k(hg.k_hp).component_mul(&e_x);
            vdot_h.fixed_rows_mut::<3>(3 * h).copy_from(&acc);
            r.hand_acceleration_ref[h] = acc;
            r.hand_position_desired[h] = x_des;
            r.hand_position[h] = x;
            r.hand_position_error[h] = e_x;
        }
        let mut s_perp = Vector6::zeros();
        for h in 0..2 {
            for a in 0..3 {
                s_perp[3 * h + a] = 1.0 - self.select[h][a];
            }
        }
        // θ̈_nH^ref = M_l⁻¹ J_Hᵀ S_H^⊥ M_H V̇_H^ref
        let w = s_perp.component_mul(&(m_h * vdot_h));
        // --- (12): null-space vector with the joint damper ---------------------------------------
        ws.nu_n.fixed_rows_mut::<6>(0).fill(0.0);
        for j in 0..n {
            let mut s = 0.0;
            for b in 0..6 {
                s += ws.minv_jht[(j, b)] * w[b];
            }
            ws.nu_n[6 + j] = s - g.k_d * v[6 + j];
        }
        r.null_space_acceleration.copy_from(&ws.nu_n);

        // --- (5): acceleration references ------------------------------------------------------
        ws.m_bbl.copy_from(&data.mass_matrix.rows(0, 6));
        pinv_6xn(&ws.m_bbl, g.pinv_rtol, &mut ws.m_bbl_pinv);
        let c_b = data.bias_velocity.fixed_rows::<6>(0).into_owned();
        // F_B = 0: nothing acts directly on the waist in this scenario.
        let rhs = ldot_ref - c_b - &ws.m_bbl * &ws.nu_n;
        ws.nu_ref.copy_from(&ws.nu_n);
        ws.nu_ref.gemv(1.0, &ws.m_bbl_pinv, &rhs, 1.0);
        r.acceleration_ref.copy_from(&ws.nu_ref);

        // --- (13)(14): end-link wrench distribution ---------------------------------------------
        let mut pos = [Vector3::zeros(); 4];
        for (e, p_e) in pos.iter_mut().enumerate() {
            *p_e = data.frame_pose[self.frames[e].index()].translation.vector - r_b;
        }
        for (e, p_e) in pos.iter().enumerate() {
            ws.p_f.fixed_view_mut::<3, 3>(0, 3 * e).copy_from(&Matrix3::identity());
            ws.p_f.fixed_view_mut::<3, 3>(3, 3 * e).copy_from(&skew(p_e));
        }
        pinv_6xn(&ws.p_f, g.pinv_rtol, &mut ws.p_f_pinv);
        let f_imp = ldot_ref + data.bias_gravity.fixed_rows::<6>(0);
        r.impressed_wrench = f_imp;
        let f0: SMatrix<f64, 12, 1> =
            SMatrix::from_iterator((0..12).map(|i| ws.p_f_pinv.row(i).dot(&f_imp.transpose())));
        let e_mat = internal_force_map(&pos);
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
            let f_ref = f_des + k(hg.k_hf).component_mul(&(f_des - f_meas));
            r.hand_force_feedback[h] = f_ref;
            r.hand_push_force_desired[h] = push_des;
            r.hand_push_force[h] = state.hand_push_force[h];
            r.hand_force_error[h] = push_des - state.hand_push_force[h];
            for a in 0..3 {
                rhs_h[3 * h + a] = self.select[h][a] * f_ref[a] - f0[6 + 3 * h + a];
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

        // --- (15): joint torques ------------------------------------------------------------------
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
        Ok(&self.report)
    }
}

/// `E` of eq. (13): the virtual linkage of Williams & Khatib (the paper's ref. [14]). Column k is a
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
