//! The perturbation layer: a sensor/actuator model between the plant and the controller
//! (`[perturbation]`, docs/perturbations.md).
//!
//! ```text
//!  plant ──state──▶ Sensor (noise, quantisation, force low-pass, k-step delay) ──▶ controller
//!    ▲                                                                    (its own model)
//!    └──τ── Actuator (k'-step delay) ◀───────────────────────── τ^ref ──────────┘
//! ```
//!
//! Neither the controller nor the plant knows about it: the runner
//! ([`crate::scenario`]) reads the plant, passes the state through [`Sensor::measure`], gives the
//! result to the controller (built on [`Perturbation::controller_model`]), and passes the
//! controller's torques through [`Actuator::apply`] to the plant. Joint friction is a property of
//! the plant ([`rns_plant::JointFriction`]); this module only turns its config into the
//! plant's per-joint values ([`joint_friction`]).
//!
//! Every random draw comes from the config's `perturbation.seed`, one stream per perturbation
//! ([`noise::Stream`]), so a run is a pure function of its config. With every perturbation off
//! the layer is the identity: the controller gets the plant's state itself, the plant gets
//! `τ^ref` itself, and the run is bit-identical to one without the layer.
//!
//! What the logs report is the truth ([`TaskTruth`], computed by [`TruthModel`] from the plant's
//! state on the true model), not the controller's belief.

mod actuator;
mod model_error;
pub mod noise;
mod sensor;
mod truth;

use std::sync::Arc;

use nalgebra::DVector;
use rns_control::{Configuration, FrameId, Model, ModelError};

pub use actuator::Actuator;
pub use model_error::controller_model;
pub use sensor::{Measurement, Sensor};
pub use truth::{TaskTruth, TruthModel};

use crate::config::{FrictionConfig, PerturbationConfig};
use rns_plant::JointFriction;

/// The layer of one run: the controller's model, the sensor, the actuator and, when the
/// controller's view differs from the plant, the truth model for the logs.
pub struct Perturbation {
    controller_model: Option<Arc<Model>>,
    sensor: Sensor,
    actuator: Actuator,
    truth: Option<TruthModel>,
}

/// Mutable access to the parts of a [`Perturbation`] at one step.
pub struct Parts<'a> {
    /// The sensor model.
    pub sensor: &'a mut Sensor,
    /// The actuator model.
    pub actuator: &'a mut Actuator,
    /// The truth model, when the controller's view is not the plant's.
    pub truth: Option<&'a mut TruthModel>,
}

impl Perturbation {
    /// The layer of `cfg` for a plant on `model` starting at `q0`, `v0` (with `dt` the control
    /// step), given the controller's model (from [`controller_model`], `None` = the plant's)
    /// and the two hand frames `[right, left]` whose true positions are logged.
    pub fn new(
        cfg: &PerturbationConfig,
        dt: f64,
        model: &Model,
        controller_model: Option<Arc<Model>>,
        q0: &Configuration,
        v0: &DVector<f64>,
        hands: [FrameId; 2],
    ) -> Self {
        let sensor = Sensor::new(&cfg.sensing, cfg.latency.sensor_steps as usize, cfg.seed, dt, q0, v0);
        let actuator = Actuator::new(model.n_joints(), cfg.latency.actuator_steps as usize);
        let truth = (controller_model.is_some() || !sensor.is_exact()).then(|| TruthModel::new(model, q0, v0, hands));
        Self { controller_model, sensor, actuator, truth }
    }

    /// The controller's model when it differs from the plant's.
    pub fn controller_model(&self) -> Option<&Arc<Model>> {
        self.controller_model.as_ref()
    }

    /// True when the controller sees the plant exactly, on its model, and its torques act at once.
    pub fn is_identity(&self) -> bool {
        self.controller_model.is_none() && self.sensor.is_exact() && self.actuator.is_exact()
    }

    /// The parts, borrowed separately.
    pub fn parts(&mut self) -> Parts<'_> {
        Parts { sensor: &mut self.sensor, actuator: &mut self.actuator, truth: self.truth.as_mut() }
    }
}

/// The controller's model of `cfg` as a shared model (see [`controller_model`]).
pub fn shared_controller_model(truth: &Model, cfg: &PerturbationConfig) -> Result<Option<Arc<Model>>, ModelError> {
    Ok(controller_model(truth, &cfg.model, cfg.seed)?.map(Arc::new))
}

/// The plant's joint friction of `cfg` for the joints of `joint_names` (DOF order); empty when
/// every joint is frictionless.
pub fn joint_friction(cfg: &FrictionConfig, joint_names: &[String]) -> Vec<JointFriction> {
    let per = cfg.per_joint(joint_names);
    if per.iter().all(|&(c, v)| c == 0.0 && v == 0.0) {
        return Vec::new();
    }
    per.into_iter().map(|(coulomb, viscous)| JointFriction { coulomb, viscous }).collect()
}
