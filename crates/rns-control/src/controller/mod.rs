//! The RNS motion/force controller (paper eqs. 5–15).
//!
//! State in (base pose and twist, θ, θ̇, measured hand forces), joint torques out; no simulator.
//! See [`RnsController::step`] for the order of the computation and `docs/conventions.md` for
//! frames and signs.

mod contact_qp;
mod distribution;
mod error;
mod gains;
pub mod linalg;
mod report;
mod rns;
mod sections;

pub use contact_qp::{ContactQp, ContactQpInput, ContactQpOutput, Relaxation};
pub use distribution::{Distribution, QpSettings, TorsionModel};
pub use error::ControllerError;
pub use gains::{FrictionCompensation, Gains, HandGains, FRICTION_MODEL_SPEED, MIN_PINV_RTOL};
pub use report::{QpStepReport, StepReport};
pub use rns::{internal_force_map, MeasuredState, RnsController};
pub use sections::ControllerSections;
