//! rns-plant's integration tests, in one binary so that they link once.

mod plant_common;
#[path = "../../rns-control/examples/support/posture.rs"]
mod posture;

mod plant_model;
mod plant_saturation;
mod plant_step;
mod rapier_patch;
