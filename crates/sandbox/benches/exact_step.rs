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

#[allow(dead_code)] // each benchmark uses part of it
mod support;

use criterion::{criterion_group, criterion_main, Criterion};
use sandbox::config::Engine;
use sandbox::scenario::setup;
use support::{closed_loop_steps, plant_steps, shipped_config, standing, timed_in_chunks};

fn bench(c: &mut Criterion) {
    let mut config = shipped_config();
    config.simulation.engine = Engine::Exact;
    let dt = config.simulation.dt;
    c.bench_function("exact_plant_step", |b| {
        b.iter_custom(|iters| timed_in_chunks(iters, || standing(&config), |(s, tau), n| plant_steps(s, tau, n)))
    });
    c.bench_function("closed_loop_step_exact", |b| {
        b.iter_custom(|iters| {
            timed_in_chunks(iters, || setup(&config).expect("setup"), |s, n| closed_loop_steps(s, dt, 0, n))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
