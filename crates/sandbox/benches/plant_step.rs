//! The bare Rapier step of HOAP-2: both feet welded at the standing posture, τ = 0 applied as
//! pure joint torques, gravity on, spring wall (no contact), dt = 1 ms, 1 substep × 4 PGS
//! iterations (the scenario defaults).

use std::hint::black_box;
use std::time::{Duration, Instant};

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
        // One iteration = one step. With τ = 0 the limp robot folds, so a long run would end up
        // measuring a collapsed, fast-moving robot (Rapier then takes its energy-guard path):
        // restart from the standing posture every 20 steps (20 ms, a 2 mm sag), outside the
        // timed region.
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let mut plant = Plant::new(&model, &q0, &settings).expect("plant builds");
                let chunk = (iters - done).min(20);
                let start = Instant::now();
                for _ in 0..chunk {
                    plant.step(black_box(&tau)).expect("step");
                }
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
