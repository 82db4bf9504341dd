//! The bare Rapier step of HOAP-2: both feet welded at the standing posture, τ = 0 applied as
//! pure joint torques, gravity on, spring wall (no contact), dt = 1 ms, 1 substep × 4 PGS
//! iterations (the scenario defaults).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Isometry3};
use rns_control::{Configuration, Model};
use sandbox::plant::{Plant, PlantSettings};

fn bench(c: &mut Criterion) {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf"))
        .expect("assets/hoap2.urdf loads");
    let leg = [0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0];
    let mut j = Vec::new();
    j.extend_from_slice(&leg);
    j.extend_from_slice(&leg);
    j.extend_from_slice(&[0.6, 0.15, 0.0, -1.2]);
    j.extend_from_slice(&[1.745329, 0.0, 0.0, -0.523599]);
    let q0 = Configuration { base: Isometry3::identity(), joints: DVector::from_vec(j) };
    let settings = PlantSettings::default();
    let tau = DVector::zeros(model.n_joints());
    c.bench_function("plant_step", |b| {
        // A fresh plant per batch: with τ = 0 the limp robot folds, and a long run would
        // eventually measure a collapsed posture instead of the standing one.
        b.iter_batched_ref(
            || Plant::new(&model, &q0, &settings).expect("plant builds"),
            |plant| {
                for _ in 0..10 {
                    plant.step(&tau).expect("step");
                }
            },
            criterion::BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
