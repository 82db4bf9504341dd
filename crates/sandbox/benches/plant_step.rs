//! The bare Rapier step of HOAP-2 and one closed-loop step (state read-back + RNS controller +
//! plant step), both at the scenario defaults (shipped `assets/sandbox.toml`: dt = 1 ms,
//! 1 substep × 4 PGS iterations, both feet welded, spring wall).
//!
//! The bare step applies the controller's static holding torque of t = 0, so the robot stands
//! still as it does in the scenario (a limp robot would fold and measure Rapier on a collapsing
//! robot instead). The closed-loop step runs the scenario itself from t = 0; both restart from
//! the initial posture every 2000 steps, outside the timed region.
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with
//! `PLANT_STEP_COUNT=N` set, the binary skips criterion and runs N bare steps then N closed-loop
//! steps from t = 0, inside the functions `count_plant_steps` and `count_closed_loop_steps`, so
//! that `valgrind --tool=callgrind` reports each one's inclusive cost (see the README's
//! Performance section for the command).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Criterion;
use nalgebra::{DVector, Vector3};
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, SandboxConfig};
use sandbox::scenario::{setup, Setup};

fn shipped_config() -> SandboxConfig {
    load_config(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")), &[])
        .expect("shipped config loads")
}

/// A fresh scenario and the controller's static holding torque of t = 0.
fn standing(config: &SandboxConfig) -> (Setup, DVector<f64>) {
    let mut s = setup(config).expect("setup");
    let m = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [Vector3::zeros(); 2] };
    let tau = s.controller.step(&s.model, &mut s.data, 0.0, &m).expect("step").tau_ref.clone();
    (s, tau)
}

/// `steps` bare plant steps under a constant torque.
#[inline(never)]
fn plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    for _ in 0..steps {
        s.plant.step(black_box(tau)).expect("plant step");
    }
}

/// `steps` closed-loop steps (state, controller, plant) from step `k0` on.
#[inline(never)]
fn closed_loop_steps(s: &mut Setup, dt: f64, k0: u64, steps: u64) {
    let Setup { model, data, plant, controller, q, v, .. } = s;
    for k in k0..k0 + steps {
        plant.state(q, v);
        let push = plant.hand_push_force();
        let m = MeasuredState { q, v, hand_push_force: [push, Vector3::zeros()] };
        let r = controller.step(model, data, k as f64 * dt, &m).expect("controller step");
        plant.step(black_box(&r.tau_ref)).expect("plant step");
    }
}

#[inline(never)]
fn count_plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    closed_loop_steps(s, dt, 0, steps);
}

fn bench(c: &mut Criterion, config: &SandboxConfig) {
    let dt = config.simulation.dt;
    let chunk_len = 2000u64;

    c.bench_function("plant_step", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let (mut s, tau) = standing(config);
                let chunk = (iters - done).min(chunk_len);
                let start = Instant::now();
                plant_steps(&mut s, &tau, chunk);
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });

    c.bench_function("closed_loop_step", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let mut s = setup(config).expect("setup");
                let chunk = (iters - done).min(chunk_len);
                let start = Instant::now();
                closed_loop_steps(&mut s, dt, 0, chunk);
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });
}

fn main() {
    let config = shipped_config();
    if let Ok(n) = std::env::var("PLANT_STEP_COUNT") {
        let n: u64 = n.parse().expect("PLANT_STEP_COUNT is a number of steps");
        let (mut s, tau) = standing(&config);
        count_plant_steps(&mut s, &tau, n);
        let mut s = setup(&config).expect("setup");
        count_closed_loop_steps(&mut s, config.simulation.dt, n);
        println!("ran {n} bare plant steps and {n} closed-loop steps");
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c, &config);
    c.final_summary();
}
