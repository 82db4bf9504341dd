//! The wiping posture of the scenario, read from the shipped `assets/sandbox.toml`
//! (`[robot.initial_posture]`), so that it is written once: rns-control's tests, examples and
//! benchmarks and rns-plant's tests (which include this file by path) all start from it.

use rns_control::{Configuration, Model};

/// The shipped `robot.initial_posture`: the reference standing legs, the right hand raised in
/// front against the wall, the left arm hanging; base at the origin.
pub fn wiping_posture(model: &Model) -> Configuration {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{path}: {e}"));
    let posture = doc["robot"]["initial_posture"].as_table().expect("[robot.initial_posture] in the shipped config");
    let mut q = Configuration::neutral(model);
    let mut j = 0;
    for limb in ["right_leg", "left_leg", "right_arm", "left_arm"] {
        for angle in posture[limb].as_array().unwrap_or_else(|| panic!("{path}: robot.initial_posture.{limb}")) {
            q.joints[j] = angle.as_float().unwrap_or_else(|| panic!("{path}: robot.initial_posture.{limb}"));
            j += 1;
        }
    }
    assert_eq!(j, model.n_joints(), "{path}: robot.initial_posture has one angle per joint");
    q
}
