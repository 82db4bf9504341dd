//! Gains of the RNS controller (paper eqs. 8, 9, 11, 12, 14), as data.
//!
//! Every gain of the paper is a parameter. Matrix gains are diagonal and given as three numbers
//! (one per world axis x, y, z). Defaults make the paper's scenario converge in the Rapier plant.

use serde::{Deserialize, Serialize};

/// Smallest meaningful [`Gains::pinv_rtol`] (see its doc).
pub const MIN_PINV_RTOL: f64 = 1e-7;

/// Gains of one hand. The translational ones act always; the orientation ones only with the
/// hand task's `axes = "pose"` (see the point-contact interpretation for `"position"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandGains {
    /// `K_Hp` of eq. (11), position gain per axis, 1/s².
    pub k_hp: [f64; 3],
    /// `K_Hv` of eq. (11), velocity gain per axis, 1/s.
    pub k_hv: [f64; 3],
    /// The rotational block of `K_Hp` in eq. (11) with `axes = "pose"`: gain on the orientation
    /// error `e_o = log(R_des Rᵀ)` (rotation vector, rad, world axes x, y, z), 1/s². Unused with
    /// `axes = "position"`.
    pub k_ho: [f64; 3],
    /// The rotational block of `K_Hv` in eq. (11) with `axes = "pose"`: gain on the angular
    /// velocity error `0 − ω` (world axes), 1/s. Unused with `axes = "position"`.
    pub k_hw: [f64; 3],
    /// `K_Hf` of eq. (14), force feedback gain per axis, dimensionless.
    pub k_hf: [f64; 3],
    /// Diagonal of the selection matrix `S_H`: 1 = force-controlled axis, 0 = motion-controlled.
    pub force_axes: [u8; 3],
    /// Compensation of the friction between the hand and the surface it slides on, on the
    /// motion-controlled axes of the hand wrench of eq. (14) (docs/controller.md, "Friction
    /// compensation"). Off: the paper.
    pub friction_compensation: FrictionCompensation,
    /// `μ̂`, the friction coefficient the `"model"` compensation expects (dimensionless, ≥ 0).
    pub friction_coefficient: f64,
}

/// What the controller adds for the friction on a hand's motion-controlled axes
/// (`controller.<hand>.friction_compensation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionCompensation {
    /// Nothing (the paper): the motion axes of `f_H^ref` are zero.
    #[default]
    Off,
    /// Feed-forward of the expected friction `−μ̂ F_n^des û` on the hand, `û` the desired
    /// sliding direction (the desired hand velocity on the motion axes, over
    /// [`FRICTION_MODEL_SPEED`] below it), `F_n^des` the desired push on the force axes.
    Model,
    /// The measured force on the hand along the motion axes (the sensor's reading of this step,
    /// the contact force of the last plant step) fed into `f_H^ref`.
    Measured,
}

impl FrictionCompensation {
    /// The config spelling (`"off"`, `"model"`, `"measured"`).
    pub fn as_str(self) -> &'static str {
        match self {
            FrictionCompensation::Off => "off",
            FrictionCompensation::Model => "model",
            FrictionCompensation::Measured => "measured",
        }
    }
}

/// The desired sliding speed below which the `"model"` friction compensation scales down
/// linearly (`û = v_des / max(|v_des|, FRICTION_MODEL_SPEED)`), m/s: the expected friction goes
/// through zero with the desired velocity at the stroke's start, reversal and end instead of
/// jumping by `2 μ̂ F_n`. 1 mm/s is a tenth of the shipped stroke's peak speed (30 mm in 5 s).
pub const FRICTION_MODEL_SPEED: f64 = 1e-3;

/// All gains of the controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gains {
    /// `K_pv` of eq. (8), CoM position gain per axis, 1/s².
    pub k_pv: [f64; 3],
    /// `K_dv` of eq. (8), CoM velocity gain per axis, 1/s.
    pub k_dv: [f64; 3],
    /// `K_dω` of eq. (9), gain on the angular momentum about the CoM per axis, 1/s.
    pub k_domega: [f64; 3],
    /// `K_d` of eq. (12), joint damper (same for every joint), 1/s.
    pub k_d: f64,
    /// Right hand gains (`RARMEE`).
    pub right_hand: HandGains,
    /// Left hand gains (`LARMEE`).
    pub left_hand: HandGains,
    /// Relative singular-value threshold of every pseudo-inverse: singular values below
    /// `pinv_rtol · σ_max` are treated as zero. At least [`MIN_PINV_RTOL`]: the pseudo-inverses
    /// go through the Gram matrix, which resolves singular values down to `√ε · σ_max ≈ 1.5e-8`.
    pub pinv_rtol: f64,
    /// The end-link wrench distribution: the paper's pseudo-inverse (13)(14) or the contact QP.
    pub distribution: super::Distribution,
    /// Settings of the contact QP (`[controller.qp]`), used with `distribution = "qp"`.
    pub qp: super::QpSettings,
}

impl Default for HandGains {
    fn default() -> Self {
        Self {
            k_hp: [400.0; 3],
            k_hv: [40.0; 3],
            k_ho: [400.0; 3],
            k_hw: [40.0; 3],
            k_hf: [1.0; 3],
            force_axes: [0, 0, 0],
            friction_compensation: FrictionCompensation::Off,
            friction_coefficient: 0.3,
        }
    }
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            k_pv: [100.0; 3],
            k_dv: [20.0; 3],
            k_domega: [10.0; 3],
            k_d: 10.0,
            // No position/velocity feedback on the force-controlled axis: its position error is the
            // wall penetration, which (11) would couple into the motion axes through M_H.
            right_hand: HandGains {
                k_hp: [0.0, 400.0, 400.0],
                k_hv: [0.0, 40.0, 40.0],
                k_ho: [400.0; 3],
                k_hw: [40.0; 3],
                k_hf: [1.0; 3],
                force_axes: [1, 0, 0],
                friction_compensation: FrictionCompensation::Off,
                friction_coefficient: 0.3,
            },
            left_hand: HandGains::default(),
            pinv_rtol: 1e-6,
            distribution: super::Distribution::PseudoInverse,
            qp: super::QpSettings::default(),
        }
    }
}

impl Gains {
    /// Checks every gain: finite and ≥ 0; selections 0 or 1; `0 < pinv_rtol < 1`; the QP settings
    /// ([`QpSettings::validate`](super::QpSettings::validate)). The error names
    /// the config key (`controller.k_pv[1]`, `controller.right_hand.force_axes[0]`, ...).
    pub fn validate(&self) -> Result<(), super::ControllerError> {
        use super::ControllerError;
        fn check(key: &str, values: &[f64]) -> Result<(), ControllerError> {
            for (i, &v) in values.iter().enumerate() {
                if !v.is_finite() || v < 0.0 {
                    let key =
                        if values.len() > 1 { format!("controller.{key}[{i}]") } else { format!("controller.{key}") };
                    return Err(ControllerError::BadGain { key, value: v });
                }
            }
            Ok(())
        }
        check("k_pv", &self.k_pv)?;
        check("k_dv", &self.k_dv)?;
        check("k_domega", &self.k_domega)?;
        check("k_d", &[self.k_d])?;
        for (name, h) in [("right_hand", &self.right_hand), ("left_hand", &self.left_hand)] {
            check(&format!("{name}.k_hp"), &h.k_hp)?;
            check(&format!("{name}.k_hv"), &h.k_hv)?;
            check(&format!("{name}.k_ho"), &h.k_ho)?;
            check(&format!("{name}.k_hw"), &h.k_hw)?;
            check(&format!("{name}.k_hf"), &h.k_hf)?;
            check(&format!("{name}.friction_coefficient"), &[h.friction_coefficient])?;
            for (i, &s) in h.force_axes.iter().enumerate() {
                if s > 1 {
                    return Err(ControllerError::BadSelection {
                        key: format!("controller.{name}.force_axes[{i}]"),
                        value: s,
                    });
                }
            }
        }
        if !(self.pinv_rtol >= MIN_PINV_RTOL && self.pinv_rtol < 1.0) {
            return Err(ControllerError::BadTolerance { value: self.pinv_rtol });
        }
        self.qp.validate()
    }
}
