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
//! that `valgrind --tool=callgrind` reports each one's inclusive cost (docs/performance.md has the
//! command).

#[allow(dead_code)] // each benchmark uses part of it
mod support;

use criterion::Criterion;
use nalgebra::DVector;
use sandbox::config::SandboxConfig;
use sandbox::scenario::{setup, Setup};
use support::{closed_loop_steps, plant_steps, shipped_config, standing, timed_in_chunks};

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
    c.bench_function("plant_step", |b| {
        b.iter_custom(|iters| timed_in_chunks(iters, || standing(config), |(s, tau), n| plant_steps(s, tau, n)))
    });
    c.bench_function("closed_loop_step", |b| {
        b.iter_custom(|iters| {
            timed_in_chunks(iters, || setup(config).expect("setup"), |s, n| closed_loop_steps(s, dt, 0, n))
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
