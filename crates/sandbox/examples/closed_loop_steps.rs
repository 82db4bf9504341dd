//! Runs N closed-loop steps (state read-back + RNS controller + plant step) of the shipped
//! scenario on one engine, for instruction counts: the difference of two runs under callgrind
//! is the cost of the extra steps, without the set-up (model loading, plant construction).
//!
//! ```sh
//! cargo build --release -p sandbox --example closed_loop_steps
//! for n in 1000 3000; do valgrind --tool=callgrind --callgrind-out-file=cg.$n \
//!     target/release/examples/closed_loop_steps exact $n; done
//! # (Ir(3000) - Ir(1000)) / 2000 = instructions per closed-loop step
//! ```
//!
//! Arguments: `rapier | exact` (default `exact`), the number of steps (default 1000), then
//! optionally `bare` (step the plant with the t = 0 holding torque only: no state read, no
//! controller) and `time` (print the fastest and the median wall time per step over chunks of
//! 100 steps: on a machine shared with other work the fastest chunks approach the quiet-machine
//! speed; criterion's `benches/exact_step.rs` is the reference measurement).

use nalgebra::Vector3;
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, Engine};
use sandbox::scenario::{setup, Setup};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let engine = match args.first().map(String::as_str) {
        None | Some("exact") => Engine::Exact,
        Some("rapier") => Engine::Rapier,
        Some(other) => {
            eprintln!("error: engine `{other}`; allowed: rapier, exact");
            std::process::exit(2);
        }
    };
    let steps: usize = match args.get(1).map(|s| s.parse()) {
        None => 1000,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("error: the number of steps `{}` is not a whole number", args[1]);
            std::process::exit(2);
        }
    };
    let bare = args.iter().skip(2).any(|a| a == "bare");
    let time = args.iter().skip(2).any(|a| a == "time");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml");
    let mut config = load_config(&path, &[]).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    config.simulation.engine = engine;
    let Setup { model, mut data, mut plant, mut controller, mut q, mut v, .. } = setup(&config).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    let dt = config.simulation.dt;
    let s = MeasuredState { q: &q, v: &v, hand_push_force: [Vector3::zeros(); 2] };
    let hold = controller.step(&model, &mut data, 0.0, &s).expect("controller step").tau_ref.clone();
    let mut chunks = Vec::with_capacity(steps / 100 + 1);
    let mut chunk_start = std::time::Instant::now();
    for k in 0..steps {
        if time && k % 100 == 0 {
            if k > 0 {
                chunks.push(chunk_start.elapsed().as_secs_f64() / 100.0);
            }
            chunk_start = std::time::Instant::now();
        }
        if bare {
            plant.step(std::hint::black_box(&hold)).expect("plant step");
            continue;
        }
        plant.state(&mut q, &mut v);
        let push = plant.hand_push_force();
        let s = MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] };
        let r = controller.step(&model, &mut data, k as f64 * dt, &s).expect("controller step");
        plant.step(std::hint::black_box(&r.tau_ref)).expect("plant step");
    }
    plant.state(&mut q, &mut v);
    println!("{steps} steps on {engine:?}: t = {:.3} s, |v| = {:.3e}", plant.time(), v.amax());
    if time && !chunks.is_empty() {
        chunks.sort_by(f64::total_cmp);
        println!(
            "per step over {} chunks of 100: fastest {:.2} µs, median {:.2} µs",
            chunks.len(),
            chunks[0] * 1e6,
            chunks[chunks.len() / 2] * 1e6
        );
    }
}
