//! The configuration `q = (base pose, θ)` and its integration by a velocity ν
//! (`docs/conventions.md`).

use nalgebra::{DVector, Isometry3, UnitQuaternion, Vector3};

use crate::model::Model;

/// Configuration of the floating-base robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    /// Waist pose in the world: translation `r_B`, rotation `R_B` (base → world).
    pub base: Isometry3<f64>,
    /// Joint coordinates θ in DOF order (file order of the movable joints).
    pub joints: DVector<f64>,
}

impl Configuration {
    /// Base at the world origin with identity rotation, every joint at 0 (clamped into its
    /// limits when 0 lies outside them).
    pub fn neutral(model: &Model) -> Self {
        let joints =
            DVector::from_iterator(model.n_joints(), model.joint_limits().iter().map(|&(lo, hi)| 0.0f64.clamp(lo, hi)));
        Self { base: Isometry3::identity(), joints }
    }

    /// Moves the configuration along the velocity `v = [v_B; ω_B; θ̇]` for `dt` seconds:
    /// `r_B += v_B dt`, `R_B ← exp(ω_B dt) R_B` (world ω, left multiplication), `θ += θ̇ dt`.
    /// Exact for a constant twist of the base expressed at its own origin, allocation free.
    ///
    /// # Panics
    /// If `v.len() != 6 + joints.len()`.
    pub fn integrate(&mut self, v: &DVector<f64>, dt: f64) {
        assert_eq!(v.len(), 6 + self.joints.len(), "Configuration::integrate: velocity has the wrong length");
        self.base.translation.vector += Vector3::new(v[0], v[1], v[2]) * dt;
        let dr = UnitQuaternion::from_scaled_axis(Vector3::new(v[3], v[4], v[5]) * dt);
        // Renormalise: products of unit quaternions drift off the unit sphere by rounding.
        self.base.rotation = UnitQuaternion::new_normalize(*(dr * self.base.rotation).quaternion());
        for (q, w) in self.joints.iter_mut().zip(v.iter().skip(6)) {
            *q += w * dt;
        }
    }
}
