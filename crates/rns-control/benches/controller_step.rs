//! `controller_step`: one full control step of HOAP-2 (model update + RNS controller) at random
//! states near the wiping posture.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{Gains, MeasuredState, RnsController};
use rns_control::task::TaskSpec;
use rns_control::{Configuration, Data, Model};

fn bench(c: &mut Criterion) {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    let mut data = Data::new(&model);
    let mut q0 = Configuration::neutral(&model);
    let posture = [
        0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.6, 0.15, 0.0,
        -1.2, 1.745329, 0.0, 0.0, -0.523599,
    ];
    q0.joints.copy_from_slice(&posture);
    let v0 = DVector::zeros(model.nv());
    let mut ctl = RnsController::new(&model, &mut data, Gains::default(), &TaskSpec::default(), &q0, &v0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let states: Vec<(Configuration, DVector<f64>)> = (0..64)
        .map(|_| {
            let mut q = q0.clone();
            for j in 0..model.n_joints() {
                q.joints[j] += rng.random_range(-0.1..0.1);
            }
            (q, DVector::from_fn(model.nv(), |_, _| rng.random_range(-0.3..0.3)))
        })
        .collect();
    let mut i = 0;
    c.bench_function("controller_step", |b| {
        b.iter(|| {
            let (q, v) = &states[i % states.len()];
            i += 1;
            let s = MeasuredState { q, v, hand_push_force: [Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()] };
            let r = ctl.step(&model, &mut data, 2.5, &s).unwrap();
            std::hint::black_box(r.tau_ref[0]);
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
