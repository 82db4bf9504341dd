use nalgebra::{DVector, Vector3, Vector6};

use super::Relaxation;

/// What the contact QP did at one step (all default with the pseudo-inverse distribution).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QpStepReport {
    /// The constraint the step had to relax (`None` when every constraint held).
    pub relaxed: Relaxation,
    /// False when the paper's wrenches were already feasible (then no solve).
    pub solved: bool,
    /// Interior-point iterations, over every relaxation stage tried.
    pub iterations: u32,
    /// Achieved minus reference impressed wrench: zero unless the momentum rate was relaxed;
    /// then the acceleration references (5) are those of `𝓛̇^ref + wrench_residual`.
    pub wrench_residual: Vector6<f64>,
}

/// What one controller step computed: everything the plant logs and plots.
/// Index 0 is the right limb, 1 the left one. World axes, SI units.
#[derive(Clone, Debug)]
pub struct StepReport {
    /// Time of the step, s.
    pub t: f64,
    /// `𝓛̇^ref = [ṗ^ref; l̇_b^ref]` of eqs. (8)(9), in the equation-of-motion sense (conventions).
    pub momentum_rate_ref: Vector6<f64>,
    /// `[V̇_B^ref; θ̈^ref]` of eq. (5), length nv.
    pub acceleration_ref: DVector<f64>,
    /// `[V̇_Bn^ref; θ̈_n^ref]` of eq. (12), length nv.
    pub null_space_acceleration: DVector<f64>,
    /// `V̇_H^ref` of eq. (11), translational, per hand.
    pub hand_acceleration_ref: [Vector3<f64>; 2],
    /// The angular rows of `V̇_H^ref` of eq. (11) with `axes = "pose"`,
    /// `K_Hw (0 − ω) + K_Ho e_o`, rad/s², per hand; zero for a `position` hand.
    pub hand_angular_acceleration_ref: [Vector3<f64>; 2],
    /// `𝓕_imp = 𝓛̇^ref + G_B`, the resultant end-link wrench on B.
    pub impressed_wrench: Vector6<f64>,
    /// Foot reference wrenches `𝓕_F^ref` (on the robot, `[f; n]`, at the sole frames) used by
    /// (15): the paper's (13)(14), or the contact QP's.
    pub foot_wrench_ref: [Vector6<f64>; 2],
    /// The paper's foot wrenches of (13)(14), before any QP (equal to `foot_wrench_ref` with the
    /// pseudo-inverse distribution).
    pub foot_wrench_paper: [Vector6<f64>; 2],
    /// What the contact QP did.
    pub qp: QpStepReport,
    /// Hand reference forces after distribution (on the robot).
    pub hand_force_ref: [Vector3<f64>; 2],
    /// `f_H^ref = f_H^des + K_Hf (f_H^des − f_H)` of eq. (14), on the robot, before selection.
    pub hand_force_feedback: [Vector3<f64>; 2],
    /// The friction compensation added to the motion axes of `f_H^ref` (on the robot, N; zero
    /// with `friction_compensation = "off"`).
    pub hand_friction_compensation: [Vector3<f64>; 2],
    /// Internal forces `f_I` (virtual-linkage tensions, N) of eq. (14).
    pub internal_forces: Vector6<f64>,
    /// Internal moments `m_I` of eq. (14): right foot, left foot (the hands get none).
    pub internal_moments: [Vector3<f64>; 2],
    /// `τ^ref` of eq. (15), length n.
    pub tau_ref: DVector<f64>,
    /// Desired CoM position, m.
    pub com_desired: Vector3<f64>,
    /// Current CoM position, m.
    pub com: Vector3<f64>,
    /// `r_c^err = r_c^des − r_c`, m.
    pub com_error: Vector3<f64>,
    /// Angular momentum about the CoM `l_c` (desired 0, so `l_c^err = −l_c`).
    pub angular_momentum_com: Vector3<f64>,
    /// Desired hand positions, m.
    pub hand_position_desired: [Vector3<f64>; 2],
    /// Current hand positions, m.
    pub hand_position: [Vector3<f64>; 2],
    /// `X_H^err` per hand, m.
    pub hand_position_error: [Vector3<f64>; 2],
    /// Orientation error per hand, `e_o = log(R_H(0) R_Hᵀ)`: the rotation vector (rad, world
    /// axes) that turns the hand from its current orientation back to the one at t = 0. Computed
    /// for both modes; only `axes = "pose"` feeds it back.
    pub hand_orientation_error: [Vector3<f64>; 2],
    /// Desired push force of each hand on the environment, N.
    pub hand_push_force_desired: [Vector3<f64>; 2],
    /// Measured push force of each hand on the environment, N.
    pub hand_push_force: [Vector3<f64>; 2],
    /// Push-force error, desired − measured, N.
    pub hand_force_error: [Vector3<f64>; 2],
}

impl StepReport {
    pub(crate) fn new(nv: usize, n: usize) -> Self {
        let z3 = Vector3::zeros();
        Self {
            t: 0.0,
            momentum_rate_ref: Vector6::zeros(),
            acceleration_ref: DVector::zeros(nv),
            null_space_acceleration: DVector::zeros(nv),
            hand_acceleration_ref: [z3; 2],
            hand_angular_acceleration_ref: [z3; 2],
            impressed_wrench: Vector6::zeros(),
            foot_wrench_ref: [Vector6::zeros(); 2],
            foot_wrench_paper: [Vector6::zeros(); 2],
            qp: QpStepReport::default(),
            hand_force_ref: [z3; 2],
            hand_force_feedback: [z3; 2],
            hand_friction_compensation: [z3; 2],
            internal_forces: Vector6::zeros(),
            internal_moments: [z3; 2],
            tau_ref: DVector::zeros(n),
            com_desired: z3,
            com: z3,
            com_error: z3,
            angular_momentum_com: z3,
            hand_position_desired: [z3; 2],
            hand_position: [z3; 2],
            hand_position_error: [z3; 2],
            hand_orientation_error: [z3; 2],
            hand_push_force_desired: [z3; 2],
            hand_push_force: [z3; 2],
            hand_force_error: [z3; 2],
        }
    }
}
