//! The exact plant (`simulation.engine = "exact"`) at the scenario defaults (shipped
//! `assets/sandbox.toml`: dt = 1 ms, both feet welded, spring wall): the bare plant step, and
//! one closed-loop step (state read-back + RNS controller + exact plant step), the twin of
//! `closed_loop_step` in `benches/plant_step.rs`: `exact_plant_step`, `closed_loop_step_exact`.
//! The same for Unitree G1 and PAL Talos on their shipped scenarios
//! (`assets/scenarios/g1_wipe.toml`, `talos_wipe.toml`, with the exact plant; welded feet):
//! `exact_plant_step_g1`, `closed_loop_step_exact_g1`, `exact_plant_step_talos`,
//! `closed_loop_step_exact_talos`.
//!
//! The bare step applies the controller's static holding torque of t = 0 (the robot stands
//! still, as in the scenario). The closed-loop step runs the scenario itself from t = 0; both
//! restart from the initial posture every 2000 steps, outside the timed region.
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with
//! `EXACT_STEP_COUNT=N` set, the binary skips criterion and runs N bare steps then N closed-loop
//! steps from t = 0 of each robot, inside the functions `count_exact_plant_steps_hoap2`,
//! `count_exact_closed_loop_steps_hoap2`, and the same with `_g1` and `_talos`, so that
//! `valgrind --tool=callgrind` reports each one's inclusive cost (docs/performance.md has the
//! command).
//!
//! `cargo bench -p sandbox --bench exact_step`

#[allow(dead_code)] // each benchmark uses part of it
mod support;

use std::hint::black_box;

use criterion::Criterion;
use nalgebra::DVector;
use sandbox::config::{Engine, SandboxConfig};
use sandbox::scenario::{setup, Setup};
use support::{closed_loop_steps, plant_steps, scenario_config, standing, timed_in_chunks, ROBOT_SCENARIOS};

/// A robot's scenario with the exact plant.
fn exact_config(path: &str) -> SandboxConfig {
    let mut config = scenario_config(path);
    config.simulation.engine = Engine::Exact;
    config
}

// One pair of functions per robot, each with its own marker so that the compiler cannot merge
// the bodies.

#[inline(never)]
fn count_exact_plant_steps_hoap2(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(1u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_exact_closed_loop_steps_hoap2(s: &mut Setup, dt: f64, steps: u64) {
    black_box(2u8);
    closed_loop_steps(s, dt, 0, steps);
}

#[inline(never)]
fn count_exact_plant_steps_g1(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(3u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_exact_closed_loop_steps_g1(s: &mut Setup, dt: f64, steps: u64) {
    black_box(4u8);
    closed_loop_steps(s, dt, 0, steps);
}

#[inline(never)]
fn count_exact_plant_steps_talos(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(5u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_exact_closed_loop_steps_talos(s: &mut Setup, dt: f64, steps: u64) {
    black_box(6u8);
    closed_loop_steps(s, dt, 0, steps);
}

/// A counting function of the bare step and of the closed-loop step.
type Counters = (fn(&mut Setup, &DVector<f64>, u64), fn(&mut Setup, f64, u64));

fn bench(c: &mut Criterion) {
    for r in ROBOT_SCENARIOS {
        let (suffix, config) = (r.suffix, exact_config(r.path));
        let dt = config.simulation.dt;
        c.bench_function(&format!("exact_plant_step{suffix}"), |b| {
            b.iter_custom(|iters| timed_in_chunks(iters, || standing(&config), |(s, tau), n| plant_steps(s, tau, n)))
        });
        c.bench_function(&format!("closed_loop_step_exact{suffix}"), |b| {
            b.iter_custom(|iters| {
                timed_in_chunks(iters, || setup(&config).expect("setup"), |s, n| closed_loop_steps(s, dt, 0, n))
            })
        });
    }
}

fn main() {
    if let Ok(n) = std::env::var("EXACT_STEP_COUNT") {
        let n: u64 = n.parse().expect("EXACT_STEP_COUNT is a number of steps");
        let counters: [Counters; 3] = [
            (count_exact_plant_steps_hoap2, count_exact_closed_loop_steps_hoap2),
            (count_exact_plant_steps_g1, count_exact_closed_loop_steps_g1),
            (count_exact_plant_steps_talos, count_exact_closed_loop_steps_talos),
        ];
        for (r, (bare, closed)) in ROBOT_SCENARIOS.iter().zip(counters) {
            let config = exact_config(r.path);
            let (mut s, tau) = standing(&config);
            bare(&mut s, &tau, n);
            let mut s = setup(&config).expect("setup");
            closed(&mut s, config.simulation.dt, n);
        }
        println!("ran {n} bare exact-plant steps and {n} closed-loop steps of each robot (HOAP-2, G1, Talos)");
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
