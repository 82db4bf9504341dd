//! The Rust side of the Python bindings' tests (`crates/rns-py/tests`): writes a JSON file with
//! (1) the dynamics of HOAP-2 at seeded random states (`M`, `C`, `G`, CoM, momentum, frame
//! Jacobians) and (2) a closed-loop run of the controller built from the shipped
//! `assets/sandbox.toml`'s `[controller]` and `[task]` sections on the exact-model plant of
//! `support::exact_plant`: every step's measured state and the controller's `τ^ref` and
//! intermediates. The Python tests feed the same states through `rns_control` and compare (the
//! controller bit for bit). Floats are written in shortest round-trip form.
//!
//! `cargo run -p rns-control --example python_reference -- <out.json> [steps]`

mod support;

use std::fmt::Write as _;

use nalgebra::{DVector, Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{ControllerSections, MeasuredState, RnsController};
use rns_control::{Configuration, Data, Model};

fn list(values: impl IntoIterator<Item = f64>) -> String {
    let v: Vec<String> = values.into_iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", v.join(","))
}

fn q_array(q: &Configuration) -> String {
    let t = q.base.translation.vector;
    let r = q.base.rotation.quaternion().coords; // i, j, k, w
    list([t.x, t.y, t.z, r[0], r[1], r[2], r[3]].into_iter().chain(q.joints.iter().copied()))
}

fn matrix<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> String {
    let rows: Vec<String> = (0..m.nrows()).map(|i| list((0..m.ncols()).map(|j| m[(i, j)]))).collect();
    format!("[{}]", rows.join(","))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let out = args.next().expect("usage: python_reference <out.json> [steps]");
    let steps: usize = args.next().map_or(300, |s| s.parse().expect("steps: a count"));
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let model = Model::from_urdf_file(format!("{root}/hoap2.urdf")).expect("assets/hoap2.urdf loads");
    let mut data = Data::new(&model);
    let mut json = String::from("{\"states\":[");
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let frames = ["RARMEE", "LARMEE", "RLEGEE", "LLEGEE"];
    for k in 0..5 {
        let t = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let quat = Quaternion::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let joints = DVector::from_iterator(
            model.n_joints(),
            model.joint_limits().iter().map(|&(lo, hi)| rng.random_range(lo.max(-3.0)..=hi.min(3.0))),
        );
        let q = Configuration {
            base: Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_normalize(quat)),
            joints,
        };
        let v = DVector::from_iterator(model.nv(), (0..model.nv()).map(|_| rng.random_range(-2.0..2.0)));
        rns_control::update_all(&model, &mut data, &q, &v);
        let mut jac = Matrix6xX::zeros(model.nv());
        let mut jacs = Vec::new();
        for f in frames {
            rns_control::frame_jacobian(&model, &data, model.frame_id(f).expect("HOAP-2 frame"), &mut jac);
            jacs.push(format!("\"{f}\":{}", matrix(&jac)));
        }
        if k > 0 {
            json.push(',');
        }
        let _ = write!(
            json,
            "{{\"q\":{},\"v\":{},\"mass_matrix\":{},\"bias_velocity\":{},\"bias_gravity\":{},\"com\":{},\"momentum\":{},\"angular_momentum_com\":{},\"jacobians\":{{{}}}}}",
            q_array(&q),
            list(v.iter().copied()),
            matrix(&data.mass_matrix),
            list(data.bias_velocity.iter().copied()),
            list(data.bias_gravity.iter().copied()),
            list(data.com.iter().copied()),
            list(data.momentum.iter().copied()),
            list(data.angular_momentum_com.iter().copied()),
            jacs.join(",")
        );
    }
    json.push_str("],\"steps\":[");
    // The controller of the shipped config, frames filled as the HOAP-2 profile fills them.
    let text = std::fs::read_to_string(format!("{root}/sandbox.toml")).expect("assets/sandbox.toml");
    let mut sections = ControllerSections::from_toml_str(&text, "assets/sandbox.toml").expect("the shipped config");
    sections.fill_frames(["RLEGEE", "LLEGEE"], ["RARMEE", "LARMEE"]);
    let q0 = support::posture::wiping_posture(&model);
    let v0 = DVector::zeros(model.nv());
    let mut ctl = RnsController::new(&model, &mut data, sections.gains, &sections.task, &q0, &v0).expect("builds");
    let mut plant = support::exact_plant::ExactPlant::new(&model, &data, ctl.frames());
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let (q, v, push) = (plant.q.clone(), plant.v.clone(), plant.push);
        let state = MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] };
        let r = ctl.step(&model, &mut data, t, &state).expect("controller step");
        if k > 0 {
            json.push(',');
        }
        let _ = write!(
            json,
            "{{\"t\":{t:?},\"q\":{},\"v\":{},\"push\":{},\"tau_ref\":{},\"momentum_rate_ref\":{},\"acceleration_ref\":{},\"foot_wrench_ref\":[{},{}],\"com_error\":{},\"hand_position_error\":{}}}",
            q_array(&q),
            list(v.iter().copied()),
            list(push.iter().copied()),
            list(r.tau_ref.iter().copied()),
            list(r.momentum_rate_ref.iter().copied()),
            list(r.acceleration_ref.iter().copied()),
            list(r.foot_wrench_ref[0].iter().copied()),
            list(r.foot_wrench_ref[1].iter().copied()),
            list(r.com_error.iter().copied()),
            list(r.hand_position_error[0].iter().copied()),
        );
        let tau = r.tau_ref.clone();
        plant.step(&model, &mut data, &tau);
    }
    json.push_str("]}\n");
    std::fs::write(&out, json).unwrap_or_else(|e| panic!("cannot write {out}: {e}"));
    println!("wrote {out}: 5 states, {steps} controller steps");
}
