//! The wiping posture of the scenario, read from the shipped HOAP-2 robot profile
//! (`assets/robots/hoap2/robot.toml`, `[posture]`), so that it is written once: rns-control's
//! tests, examples and benchmarks and rns-plant's tests (which include this file by path) all
//! start from it.

use rns_control::{Configuration, Model};

/// The shipped HOAP-2 profile's posture: the reference standing legs, the right hand raised in
/// front against the wall, the left arm hanging; base at the origin.
pub fn wiping_posture(model: &Model) -> Configuration {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/hoap2/robot.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{path}: {e}"));
    let posture = doc["posture"].as_table().expect("[posture] in the HOAP-2 profile");
    let mut q = Configuration::neutral(model);
    for (joint, angle) in posture {
        let j = model.joint_index(joint).unwrap_or_else(|| panic!("{path}: posture.{joint} is no joint of the model"));
        q.joints[j.index()] = angle.as_float().unwrap_or_else(|| panic!("{path}: posture.{joint}"));
    }
    assert_eq!(posture.len(), model.n_joints(), "{path}: the posture has one angle per joint");
    q
}
