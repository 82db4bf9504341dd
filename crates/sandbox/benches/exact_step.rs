//! The exact plant (`simulation.engine = "exact"`) at the scenario defaults (shipped
//! `assets/sandbox.toml`: dt = 1 ms, both feet welded, spring wall): the bare plant step, and
//! one closed-loop step (state read-back + RNS controller + exact plant step), the twin of
//! `closed_loop_step` in `benches/plant_step.rs`.
//!
//! The bare step applies the controller's static holding torque of t = 0 (the robot stands
//! still, as in the scenario). The closed-loop step runs the scenario itself from t = 0; both
//! restart from the initial posture every 2000 steps, outside the timed region.
//!
//! `cargo bench -p sandbox --bench exact_step`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, Engine};
use sandbox::scenario::{setup, Setup};

fn bench(c: &mut Criterion) {
    let mut config =
        load_config(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")), &[])
            .expect("shipped config loads");
    config.simulation.engine = Engine::Exact;
    let dt = config.simulation.dt;
    let chunk_len = 2000u64;

    c.bench_function("exact_plant_step", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let Setup { model, mut data, mut plant, mut controller, q, v, .. } = setup(&config).expect("setup");
                let s = MeasuredState { q: &q, v: &v, hand_push_force: [Vector3::zeros(); 2] };
                let tau = controller.step(&model, &mut data, 0.0, &s).expect("step").tau_ref.clone();
                let chunk = (iters - done).min(chunk_len);
                let start = Instant::now();
                for _ in 0..chunk {
                    plant.step(black_box(&tau)).expect("plant step");
                }
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });

    c.bench_function("closed_loop_step_exact", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let Setup { model, mut data, mut plant, mut controller, mut q, mut v, .. } =
                    setup(&config).expect("setup");
                let chunk = (iters - done).min(chunk_len);
                let start = Instant::now();
                for k in 0..chunk {
                    plant.state(&mut q, &mut v);
                    let push = plant.hand_push_force();
                    let s = MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] };
                    let r = controller.step(&model, &mut data, k as f64 * dt, &s).expect("controller step");
                    plant.step(black_box(&r.tau_ref)).expect("plant step");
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
