//! One control step's model update on HOAP-2: `update_all` (FK, M, C, G, CoM, momentum) plus
//! the four end-frame Jacobians, at random configurations and velocities (seeded ChaCha).
//!
//! `cargo bench -p rns-control --bench model_update`

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::{frame_jacobian, update_all, Configuration, Data, Model};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = format!("{}/../../assets/hoap2.urdf", env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_urdf_file(&path).expect("assets/hoap2.urdf");
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let states: Vec<(Configuration, DVector<f64>)> = (0..64)
        .map(|_| {
            let joints = DVector::from_iterator(
                model.n_joints(),
                model.joint_limits().iter().map(|&(lo, hi)| rng.random_range(lo..=hi)),
            );
            let quat = Quaternion::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let t = Vector3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
            let q = Configuration {
                base: Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_normalize(quat)),
                joints,
            };
            let v = DVector::from_iterator(model.nv(), (0..model.nv()).map(|_| rng.random_range(-1.0..1.0)));
            (q, v)
        })
        .collect();
    let frames = ["RLEGEE", "LLEGEE", "RARMEE", "LARMEE"].map(|n| model.frame_id(n).expect("end frame"));
    let mut data = Data::new(&model);
    let mut jacs: Vec<Matrix6xX<f64>> = (0..4).map(|_| Matrix6xX::zeros(model.nv())).collect();
    let mut k = 0;
    c.bench_function("hoap2 update_all + 4 frame Jacobians", |b| {
        b.iter(|| {
            let (q, v) = &states[k % states.len()];
            k += 1;
            update_all(&model, &mut data, black_box(q), black_box(v));
            for (f, j) in frames.iter().zip(jacs.iter_mut()) {
                frame_jacobian(&model, &data, *f, j);
            }
            black_box((&data.mass_matrix, &jacs));
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
