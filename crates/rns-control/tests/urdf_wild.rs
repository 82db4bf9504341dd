//! The humanoid URDFs of example-robot-data 6.0.0 load (docs/model.md, "URDFs from the wild").
//!
//! The files are not in the repository: the test reads them from
//! `$RNS_EXAMPLE_ROBOT_DATA` (the `robots` folder of the example-robot-data wheel), by default
//! `/tmp/erd/whl/cmeel.prefix/share/example-robot-data/robots`, and is skipped with a printed
//! note when that folder is missing (as on CI). Each file must load with the default options,
//! or, where the URDF has joints that move no mass (Romeo's hand joints, whose finger links are
//! massless), must be refused naming them and then load with exactly those joints locked, as the
//! error suggests; `M` at the neutral configuration must then be positive definite. One file is
//! refused on purpose ([`REFUSED`]). The outcome and notes of every file are printed
//! (`cargo test -p rns-control --test integration urdf_wild -- --nocapture`).

use std::path::PathBuf;

use rns_control::{forward_kinematics, mass_matrix, Configuration, Data, LoadOptions, Model, ModelError};

/// The 16 files of the humanoid folders (talos_data, g1, icub, romeo, alex), then other
/// humanoids of the collection.
const FILES: [&str; 20] = [
    "talos_data/robots/talos_full_v2.urdf",
    "talos_data/robots/talos_full_v2_box.urdf",
    "talos_data/robots/talos_left_arm.urdf",
    "talos_data/robots/talos_reduced.urdf",
    "talos_data/robots/talos_reduced_box.urdf",
    "talos_data/robots/talos_reduced_corrected.urdf",
    "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
    "icub_description/robots/icub.urdf",
    "icub_description/robots/icub_reduced.urdf",
    "romeo_description/urdf/romeo.urdf",
    "romeo_description/urdf/romeo_laas_small.urdf",
    "romeo_description/urdf/romeo_small.urdf",
    "alex_description/urdf/alex_nub_hands.urdf",
    "alex_description/urdf/alex_psyonic_hands.urdf",
    "alex_description/urdf/alex_sake_hands.urdf",
    "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf",
    "simple_humanoid_description/urdf/simple_humanoid.urdf",
    "simple_humanoid_description/urdf/simple_humanoid_classical.urdf",
    "human_description/robots/human.urdf",
];

/// Files refused on purpose, with what the message must name: `romeo_laas_small.urdf` gives the
/// links `body`, `LHipPitch_link` and `RHipPitch_link` indefinite inertia tensors (`body`:
/// eigenvalues −0.0213, 0.0521, 0.0990 kg·m², a product of inertia ixz = −0.0575 too large for
/// its moments), which no rigid body has; Pinocchio takes them as written.
const REFUSED: [(&str, &str); 1] =
    [("romeo_description/urdf/romeo_laas_small.urdf", "link `body` has an inertia tensor")];

fn robots_dir() -> PathBuf {
    std::env::var_os("RNS_EXAMPLE_ROBOT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/erd/whl/cmeel.prefix/share/example-robot-data/robots"))
}

/// Whether `M` at the neutral configuration is symmetric positive definite (the loader's
/// promise that a controller can invert it), and its smallest joint diagonal entry over
/// `m_total L²` (the scale of the loader's massless-joint tolerance, `L` the largest distance of
/// a frame from the base).
fn mass_matrix_check(model: &Model) -> (bool, f64) {
    let mut data = Data::new(model);
    let q = Configuration::neutral(model);
    forward_kinematics(model, &mut data, &q, &nalgebra::DVector::zeros(model.nv()));
    mass_matrix(model, &mut data);
    let reach = data.frame_pose.iter().map(|p| p.translation.vector.norm()).fold(0.0f64, f64::max);
    let smallest = (6..model.nv()).map(|i| data.mass_matrix[(i, i)]).fold(f64::INFINITY, f64::min);
    (data.mass_matrix.clone().cholesky().is_some(), smallest / (model.total_mass() * reach * reach))
}

#[test]
fn every_humanoid_urdf_of_example_robot_data_loads() {
    let dir = robots_dir();
    if !dir.is_dir() {
        println!(
            "note: urdf_wild skipped: {} is missing (set RNS_EXAMPLE_ROBOT_DATA to the `robots` folder of \
             example-robot-data 6.0.0)",
            dir.display()
        );
        return;
    }
    let mut failures = Vec::new();
    for name in FILES {
        let path = dir.join(name);
        if !path.is_file() {
            failures.push(format!("{name}: missing"));
            continue;
        }
        if let Some((_, expected)) = REFUSED.iter().find(|(f, _)| *f == name) {
            match Model::from_urdf_file(&path) {
                Err(e @ ModelError::InertiaNotPositiveDefinite { .. }) if e.to_string().contains(expected) => {
                    println!("{name}: refused as expected: {e}");
                }
                Err(e) => failures.push(format!("{name}: refused, but not for `{expected}`: {e}")),
                Ok(_) => failures.push(format!("{name}: loads, but must be refused for `{expected}`")),
            }
            continue;
        }
        let (model, locked) = match Model::from_urdf_file(&path) {
            Ok(m) => (m, Vec::new()),
            Err(ModelError::MasslessJoints { joints, .. }) => {
                // The error's suggestion: lock exactly the joints it names.
                let locked: Vec<String> = joints.split(", ").map(str::to_string).collect();
                let options = LoadOptions { locked_joints: locked.clone(), ..LoadOptions::default() };
                match Model::from_urdf_file_with(&path, &options) {
                    Ok(m) => (m, locked),
                    Err(e) => {
                        failures.push(format!("{name}: refused even with its massless joints locked: {e}"));
                        continue;
                    }
                }
            }
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let (pd, smallest) = mass_matrix_check(&model);
        println!(
            "{name}: {} DOF, {} bodies, {} frames, {:.3} kg, {} locked{}; M positive definite: {pd}, \
             smallest joint diagonal / (m L²) = {smallest:.1e}",
            model.n_joints(),
            model.bodies().len(),
            model.frames().len(),
            model.total_mass(),
            model.locked_joints().len(),
            if locked.is_empty() {
                String::new()
            } else {
                format!(" ({} massless joints locked as the error suggested: {})", locked.len(), locked.join(", "))
            }
        );
        for note in model.notes() {
            println!("    note: {note}");
        }
        if !pd {
            failures.push(format!("{name}: M at the neutral configuration is not positive definite"));
        }
    }
    assert!(failures.is_empty(), "URDFs refused:\n{}", failures.join("\n"));
}
