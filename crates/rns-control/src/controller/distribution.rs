//! Which foot-wrench distribution the controller uses, and the settings of the contact QP.
//!
//! `pseudo-inverse` is the paper's eqs. (13)(14). `qp` starts from the same wrenches and moves
//! the two foot wrenches to the closest ones (in a weighted norm) that a floor can exert: see
//! [`ContactQp`](super::ContactQp) for the problem, the constraints and the relaxation order.

use serde::{Deserialize, Serialize};

use super::ControllerError;

/// How the end-link wrenches are distributed (`controller.distribution`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// The paper's pseudo-inverse with internal forces, eqs. (13)(14).
    #[default]
    PseudoInverse,
    /// Eqs. (13)(14), then the contact QP on the two foot wrenches (unilateral contact,
    /// friction, centre of pressure inside the soles).
    Qp,
}

impl Distribution {
    /// The config spelling (`"pseudo-inverse"`, `"qp"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Distribution::PseudoInverse => "pseudo-inverse",
            Distribution::Qp => "qp",
        }
    }
}

/// The torsional friction limit of the contact QP (`controller.qp.torsion_model`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorsionModel {
    /// The yaw rows of the contact wrench cone of the sole polygon's bounding rectangle, with
    /// point friction at its corners ([`crate::sole::rectangle_torsion_rows`], pyramid μ/√2
    /// inscribed in the cone): the yaw capacity shrinks to zero as the CoP nears a corner.
    #[default]
    Rectangle,
    /// `|n_z| ≤ torsion_coefficient · f_n` about the sole frame origin, whatever the CoP.
    Coefficient,
}

/// `[controller.qp]`: the contact constraints and weights of the QP distribution. Used only with
/// `distribution = "qp"`, checked always.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QpSettings {
    /// Coulomb friction coefficient μ of the friction cone `‖f_t‖ ≤ μ f_n` (exact second-order
    /// cone, not a pyramid), dimensionless, 0 < μ ≤ 10.
    pub friction_coefficient: f64,
    /// Smallest normal force `f_min` of each sole, N, 0 ≤ f_min ≤ 1000. The default 1e-3 N is
    /// the laboratory's later QP: "touching" rather than "pushing".
    pub min_normal_force: f64,
    /// The sole polygons are shrunk by this distance before the CoP must lie inside, m,
    /// 0 ≤ margin < the polygon's inradius (31.5 mm for HOAP-2).
    pub cop_margin: f64,
    /// Enforce a torsional friction limit on each sole's yaw moment (see `torsion_model`).
    pub torsional_friction: bool,
    /// Which torsional limit: the contact wrench cone of the sole's rectangle (the default), or
    /// a fixed `|n_z| ≤ torsion_coefficient · f_n` about the sole frame origin.
    pub torsion_model: TorsionModel,
    /// The torsional friction length of the `coefficient` model, m, ≥ 0.
    pub torsion_coefficient: f64,
    /// Weight of a foot force change in the objective, 1/N², > 0.
    pub force_weight: f64,
    /// Weight of a foot moment change in the objective, 1/(N·m)², > 0. The default 400 =
    /// 1/(0.05 m)² prices a moment like the force that gives it at 5 cm, about half a sole.
    pub moment_weight: f64,
    /// When the momentum rate itself must be relaxed (last resort): the factor on the weighted
    /// squared residual of the impressed wrench, relative to the objective, > 0.
    pub momentum_weight: f64,
    /// Right sole polygon override: vertices `[x, y]` in the right sole frame, m, in order
    /// around the sole. Empty: the footprint of the sole link's URDF collision box.
    pub right_sole: Vec<[f64; 2]>,
    /// Left sole polygon override, as `right_sole`.
    pub left_sole: Vec<[f64; 2]>,
}

impl Default for QpSettings {
    fn default() -> Self {
        Self {
            friction_coefficient: 0.5,
            min_normal_force: 1e-3,
            cop_margin: 0.005,
            torsional_friction: true,
            torsion_model: TorsionModel::Rectangle,
            torsion_coefficient: 0.01,
            force_weight: 1.0,
            moment_weight: 400.0,
            momentum_weight: 1e4,
            right_sole: Vec::new(),
            left_sole: Vec::new(),
        }
    }
}

impl QpSettings {
    /// Checks the ranges documented on each field; the error names the key
    /// (`controller.qp.friction_coefficient`, ...). The polygon-dependent checks (a valid
    /// override, a margin below the inradius) are made when the controller is built.
    pub fn validate(&self) -> Result<(), ControllerError> {
        let bad = |key: &str, value: f64, allowed: &'static str| {
            Err(ControllerError::BadQpSetting { key: format!("controller.qp.{key}"), value, allowed })
        };
        let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        if !(finite_in(self.friction_coefficient, 0.0, 10.0) && self.friction_coefficient > 0.0) {
            return bad("friction_coefficient", self.friction_coefficient, "0 < μ ≤ 10");
        }
        if !finite_in(self.min_normal_force, 0.0, 1000.0) {
            return bad("min_normal_force", self.min_normal_force, "0 ≤ f_min ≤ 1000 N");
        }
        if !finite_in(self.cop_margin, 0.0, 1.0) {
            return bad("cop_margin", self.cop_margin, "0 ≤ margin < the sole polygon's inradius (m)");
        }
        if !finite_in(self.torsion_coefficient, 0.0, 1.0) {
            return bad("torsion_coefficient", self.torsion_coefficient, "0 ≤ torsion_coefficient ≤ 1 m");
        }
        for (key, v) in [
            ("force_weight", self.force_weight),
            ("moment_weight", self.moment_weight),
            ("momentum_weight", self.momentum_weight),
        ] {
            if !(finite_in(v, 0.0, 1e12) && v > 0.0) {
                return bad(key, v, "0 < weight ≤ 1e12");
            }
        }
        Ok(())
    }
}
