//! Shared set-up of the plant tests (the sandbox's plant tests include this file by path).

use rns_control::{Configuration, Model};
use rns_plant::PlantSettings;

pub fn model() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf"))
        .expect("assets/hoap2.urdf loads")
}

/// The project's initial posture (the shipped config's `robot.initial_posture`), base at the origin.
pub fn q_init(model: &Model) -> Configuration {
    crate::posture::wiping_posture(model)
}

/// Free-floating, no gravity, no wall: for comparing the plant with the model.
#[allow(dead_code)] // not every test binary uses every helper
pub fn free_settings() -> PlantSettings {
    let mut s = PlantSettings { feet_fixed: false, gravity: 0.0, ..PlantSettings::default() };
    s.wall.enabled = false;
    s
}
