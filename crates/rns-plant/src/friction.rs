//! Joint friction of a plant: Coulomb (dry) plus viscous, per joint. The law is written once
//! here, for every plant.
//!
//! # The law (velocity level, one step `dt`)
//! The friction torque `τ_f = τ_c − b θ̇⁺` of a joint acts on its end-of-step velocity `θ̇⁺`
//! (implicit, as a constraint, so that it never injects energy and never chatters at zero
//! speed): the viscous part `−b θ̇⁺` is implicit Euler, the Coulomb part is the torque
//! `τ_c ∈ [−F_c, F_c]` that brings `θ̇⁺` closest to zero (sticking when it can stop the joint,
//! sliding against the motion with `|τ_c| = F_c` otherwise). This is MuJoCo's `frictionloss` plus
//! `damping`.
//!
//! # How each plant applies it
//! - [`RapierPlant`](super::RapierPlant) hands it to Rapier 0.36's own multibody joint friction:
//!   `Multibody::frictions_mut` (a dry-friction velocity constraint per DOF whose impulse is bounded
//!   by `F_c dt`, solved with every other constraint, the foot welds included) and
//!   `Multibody::damping_mut` (implicit damping, `dt b` on the diagonal of the mass matrix). That is
//!   this law, coupled over all joints by the solver.
//! - A plant that integrates the dynamics itself calls [`friction_torque`] for each joint with the
//!   velocity the joint would have at the end of the step without friction and the joint's
//!   effective inverse inertia (the diagonal entry of `M⁻¹`, projected on the foot constraints),
//!   and adds the result to the joint torque of that step. The decoupled form is exact for one
//!   joint with friction and a good approximation while the joints' friction impulses are
//!   small against their coupling.

/// The friction of one joint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointFriction {
    /// Coulomb (dry) friction torque `F_c`, N·m (≥ 0).
    pub coulomb: f64,
    /// Viscous coefficient `b`, N·m·s/rad (≥ 0).
    pub viscous: f64,
}

impl JointFriction {
    /// No friction.
    pub const NONE: JointFriction = JointFriction { coulomb: 0.0, viscous: 0.0 };

    /// True when both coefficients are zero.
    pub fn is_none(&self) -> bool {
        self.coulomb == 0.0 && self.viscous == 0.0
    }

    /// Both coefficients finite and ≥ 0.
    pub fn is_valid(&self) -> bool {
        self.coulomb.is_finite() && self.coulomb >= 0.0 && self.viscous.is_finite() && self.viscous >= 0.0
    }
}

/// The friction torque of one joint over one step of `dt` (see the module docs): `v_free` is the
/// joint velocity at the end of the step without friction, `inv_inertia` the joint's effective
/// inverse inertia `w` (rad/s per N·m·s), so that a torque `τ` held over the step adds `dt w τ`
/// to the velocity. Returns `τ_f = τ_c − b θ̇⁺` with `θ̇⁺ = (v_free + dt w τ_c) / (1 + dt w b)`
/// and `τ_c = clamp(−v_free / (dt w), −F_c, F_c)`.
///
/// A non-positive or non-finite `w` (a joint that cannot be accelerated) gets the sliding law
/// `−F_c sign(v_free) − b v_free`.
#[inline]
pub fn friction_torque(f: &JointFriction, v_free: f64, inv_inertia: f64, dt: f64) -> f64 {
    let g = dt * inv_inertia;
    if !(g.is_finite() && g > 0.0) {
        let c = if v_free == 0.0 { 0.0 } else { -f.coulomb * v_free.signum() };
        return c - f.viscous * v_free;
    }
    let tau_c = (-v_free / g).clamp(-f.coulomb, f.coulomb);
    let v_next = (v_free + g * tau_c) / (1.0 + g * f.viscous);
    tau_c - f.viscous * v_next
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One joint of inertia `i` under a constant torque, integrated with the law.
    fn simulate(f: JointFriction, i: f64, tau: f64, v0: f64, steps: usize) -> Vec<f64> {
        let dt = 1e-3;
        let mut v = v0;
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            let v_free = v + dt * tau / i;
            let w = 1.0 / i;
            let tf = friction_torque(&f, v_free, w, dt);
            v = v_free + (dt * w) * tf;
            out.push(v);
        }
        out
    }

    #[test]
    fn sticks_below_the_coulomb_torque_without_chatter() {
        let f = JointFriction { coulomb: 0.2, viscous: 0.0 };
        let v = simulate(f, 1e-3, 0.19, 0.0, 2000);
        assert!(v.iter().all(|&x| x.abs() < 1e-15), "a joint held below F_c never moves: {:?}", &v[..5]);
    }

    #[test]
    fn slides_with_the_torque_minus_the_coulomb_torque() {
        let (i, tau, fc) = (2e-3, 0.5, 0.2);
        let v = simulate(JointFriction { coulomb: fc, viscous: 0.0 }, i, tau, 0.0, 1000);
        let want = (tau - fc) / i * 1.0;
        assert!((v[999] - want).abs() < 1e-9 * want, "{} vs {want}", v[999]);
    }

    #[test]
    fn a_moving_joint_stops_in_the_step_the_coulomb_torque_can_stop_it() {
        let (i, fc) = (1e-3, 0.1);
        // Deceleration F_c / I = 100 rad/s²: 0.05 rad/s stops after 0.5 ms, i.e. within one step.
        let v = simulate(JointFriction { coulomb: fc, viscous: 0.0 }, i, 0.0, 0.05, 3);
        assert_eq!(v, vec![0.0; 3]);
        // 1 rad/s takes 10 ms: decreasing linearly, never reversing.
        let v = simulate(JointFriction { coulomb: fc, viscous: 0.0 }, i, 0.0, 1.0, 12);
        assert!((v[4] - 0.5).abs() < 1e-12, "{}", v[4]);
        assert!(v[9].abs() < 1e-15, "{}", v[9]);
        assert!(v[11].abs() < 1e-15, "{}", v[11]);
        assert!(v.iter().all(|&x| x >= -1e-15), "never reverses: {v:?}");
    }

    #[test]
    fn viscous_part_is_implicit_euler() {
        let (i, b, dt) = (1e-3, 0.5, 1e-3);
        let v = simulate(JointFriction { coulomb: 0.0, viscous: b }, i, 0.0, 1.0, 100);
        // v_{k+1} = v_k / (1 + dt b / I), stable for any b.
        let want = (1.0 + dt * b / i).powi(-100);
        assert!((v[99] - want).abs() < 1e-12, "{} vs {want}", v[99]);
        let stiff = simulate(JointFriction { coulomb: 0.0, viscous: 1e6 }, i, 0.0, 1.0, 3);
        assert!(stiff.iter().all(|x| (0.0..1e-5).contains(x)), "{stiff:?}");
    }

    #[test]
    fn degenerate_inertia_slides() {
        let f = JointFriction { coulomb: 0.3, viscous: 0.1 };
        assert_eq!(friction_torque(&f, 2.0, 0.0, 1e-3), -0.3 - 0.2);
        assert_eq!(friction_torque(&f, 0.0, f64::NAN, 1e-3), 0.0);
        assert!(JointFriction::NONE.is_none() && JointFriction::NONE.is_valid());
        assert!(!JointFriction { coulomb: -1.0, viscous: 0.0 }.is_valid());
    }
}
