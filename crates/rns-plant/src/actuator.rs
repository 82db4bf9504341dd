//! Actuator limits shared by every plant: `simulation.torque_limits = "monitor" | "saturate"`.
//!
//! A plant's `step` passes the commanded torque through a [`TorqueLimiter`] and applies what it
//! returns: unchanged when monitoring, `clamp(τ_j, −τ_max,j, +τ_max,j)` when saturating. The
//! limiter counts the steps at which at least one joint was clamped.

use nalgebra::DVector;

use super::PlantError;

/// What a plant does with a torque beyond a joint's effort limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TorqueLimitMode {
    /// Apply it as commanded (the paper: unlimited torques); the feasibility report flags it.
    #[default]
    Monitor,
    /// Apply `clamp(τ, ±τ_max)` and count the steps at which a joint was clamped.
    Saturate,
}

/// Clamps commanded torques to the effort limits and counts the saturated steps. Allocation
/// free after [`TorqueLimiter::new`].
#[derive(Clone, Debug)]
pub struct TorqueLimiter {
    mode: TorqueLimitMode,
    limits: Vec<f64>,
    applied: DVector<f64>,
    saturated_steps: u64,
    saturated_joints: u32,
}

impl TorqueLimiter {
    /// A limiter for `limits.len()` joints, `limits[j] = τ_max,j` in N·m (`INFINITY` = none).
    ///
    /// # Errors
    /// A limit that is NaN or not > 0 ([`PlantError::Setting`] on `robot.effort_limits`).
    pub fn new(mode: TorqueLimitMode, limits: Vec<f64>) -> Result<Self, PlantError> {
        if let Some(&bad) = limits.iter().find(|l| l.is_nan() || **l <= 0.0) {
            return Err(PlantError::Setting {
                key: "robot.effort_limits",
                value: bad,
                allowed: "an effort limit > 0 N·m per joint (inf for none)",
            });
        }
        let n = limits.len();
        Ok(Self { mode, limits, applied: DVector::zeros(n), saturated_steps: 0, saturated_joints: 0 })
    }

    /// The limiter a plant of `model` applies: [`PlantSettings::torque_limits`](crate::PlantSettings::torque_limits) with
    /// [`PlantSettings::effort_limits`](crate::PlantSettings::effort_limits), or the model's URDF `effort` when those are empty.
    ///
    /// # Errors
    /// Effort limits of the wrong length ([`PlantError::Configuration`]) or out of range.
    pub fn for_model(model: &rns_control::Model, settings: &super::PlantSettings) -> Result<Self, PlantError> {
        let n = model.n_joints();
        let effort = if settings.effort_limits.is_empty() {
            model.effort_limits().to_vec()
        } else if settings.effort_limits.len() == n {
            settings.effort_limits.clone()
        } else {
            return Err(PlantError::Configuration(format!(
                "{} effort limits given, model {} has {n} joints",
                settings.effort_limits.len(),
                model.source()
            )));
        };
        Self::new(settings.torque_limits, effort)
    }

    /// The mode.
    pub fn mode(&self) -> TorqueLimitMode {
        self.mode
    }

    /// `τ_max` per joint, N·m.
    pub fn limits(&self) -> &[f64] {
        &self.limits
    }

    /// Passes one step's commanded torque through the limits and returns the torque to apply
    /// (also kept as [`applied`](Self::applied)). Counts the step as saturated when the mode is
    /// [`TorqueLimitMode::Saturate`] and some `|τ_j| > τ_max,j`.
    ///
    /// # Panics
    /// If `tau` does not have one entry per joint.
    pub fn apply(&mut self, tau: &DVector<f64>) -> &DVector<f64> {
        assert_eq!(tau.len(), self.limits.len(), "TorqueLimiter::apply: one torque per joint");
        self.applied.copy_from(tau);
        self.saturated_joints = 0;
        if self.mode == TorqueLimitMode::Saturate {
            for (t, &lim) in self.applied.iter_mut().zip(&self.limits) {
                if t.abs() > lim {
                    *t = t.clamp(-lim, lim);
                    self.saturated_joints += 1;
                }
            }
            if self.saturated_joints > 0 {
                self.saturated_steps += 1;
            }
        }
        &self.applied
    }

    /// The torque of the last [`apply`](Self::apply), N·m.
    pub fn applied(&self) -> &DVector<f64> {
        &self.applied
    }

    /// Steps at which at least one joint was clamped, since construction.
    pub fn saturated_steps(&self) -> u64 {
        self.saturated_steps
    }

    /// Joints clamped at the last [`apply`](Self::apply).
    pub fn saturated_joints(&self) -> u32 {
        self.saturated_joints
    }

    /// Forgets the count (after a plant's settling phase, which is not part of the run).
    pub fn reset_count(&mut self) {
        self.saturated_steps = 0;
        self.saturated_joints = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturate_clamps_each_joint_and_counts_steps() {
        let mut l = TorqueLimiter::new(TorqueLimitMode::Saturate, vec![10.0, 2.0, f64::INFINITY]).unwrap();
        let out = l.apply(&DVector::from_vec(vec![12.5, -3.0, 1e6])).clone();
        assert_eq!(out.as_slice(), &[10.0, -2.0, 1e6]);
        assert_eq!((l.saturated_steps(), l.saturated_joints()), (1, 2));
        // On the limit is not beyond it.
        let out = l.apply(&DVector::from_vec(vec![10.0, -2.0, 0.0])).clone();
        assert_eq!(out.as_slice(), &[10.0, -2.0, 0.0]);
        assert_eq!((l.saturated_steps(), l.saturated_joints()), (1, 0));
        l.apply(&DVector::from_vec(vec![0.0, 2.5, 0.0]));
        assert_eq!(l.saturated_steps(), 2);
        l.reset_count();
        assert_eq!(l.saturated_steps(), 0);
    }

    #[test]
    fn monitor_passes_everything_and_counts_nothing() {
        let mut l = TorqueLimiter::new(TorqueLimitMode::Monitor, vec![1.0, 1.0]).unwrap();
        let tau = DVector::from_vec(vec![5.0, -7.0]);
        assert_eq!(l.apply(&tau), &tau);
        assert_eq!((l.saturated_steps(), l.saturated_joints()), (0, 0));
    }

    #[test]
    fn limits_must_be_positive() {
        for bad in [0.0, -1.0, f64::NAN] {
            let e = TorqueLimiter::new(TorqueLimitMode::Saturate, vec![1.0, bad]).unwrap_err();
            assert!(e.to_string().contains("effort limit > 0"), "{e}");
        }
    }
}
