//! Cross-plant agreement: the shipped scenario on the Rapier plant and on the exact plant
//! (`simulation.engine = "exact"`, rns-control's own dynamics with ideal welds), run side by side
//! with one controller each. They must agree on every peak of Fig. 2 and its time, on the final
//! errors, and on the joint torques over the whole run. A Rapier upgrade that silently changes
//! the multibody dynamics, the weld impulses or the integrator fails here.
//!
//! What the two plants share and where they differ is in `crates/sandbox/src/plant/exact.rs`;
//! the README ("The exact plant") quotes the numbers this test prints
//! (`cargo test -p sandbox --test cross_plant -- --nocapture`).

use nalgebra::Vector3;
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, Engine, SandboxConfig};
use sandbox::scenario::{setup, Setup};
use std::path::Path;

fn shipped() -> SandboxConfig {
    load_config(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"), &[]).unwrap()
}

/// Largest value of a channel and when it happened.
#[derive(Clone, Copy, Debug, Default)]
struct Peak {
    value: f64,
    t: f64,
}

impl Peak {
    fn see(&mut self, x: f64, t: f64) {
        if x > self.value {
            *self = Peak { value: x, t };
        }
    }
}

/// The Fig. 2 channels of one run: (a) hand position error, (b) force error, (c) CoM error,
/// (d) |l_c|, (e)–(h) every joint speed; peaks and final values.
struct Trace {
    name: &'static str,
    setup: Setup,
    peaks: Vec<Peak>,
    finals: Vec<f64>,
}

const PANELS: [&str; 4] = ["(a) hand position error [mm]", "(b) hand force error [N]", "(c) CoM error [mm]", "(d) |l_c| [kg m²/s]"];

impl Trace {
    fn new(name: &'static str, config: &SandboxConfig) -> Self {
        let setup = setup(config).expect("setup");
        let n = setup.model.n_joints();
        Trace { name, setup, peaks: vec![Peak::default(); 4 + n], finals: vec![0.0; 4 + n] }
    }

    /// One closed-loop step at `t`: returns τ^ref (the plant is stepped unless `last`).
    fn step(&mut self, t: f64, last: bool) -> nalgebra::DVector<f64> {
        let s = &mut self.setup;
        s.plant.state(&mut s.q, &mut s.v);
        let push = s.plant.hand_push_force();
        let r = s
            .controller
            .step(&s.model, &mut s.data, t, &MeasuredState { q: &s.q, v: &s.v, hand_push_force: [push, Vector3::zeros()] })
            .expect("controller step");
        let mut values = vec![
            r.hand_position_error[0].norm() * 1e3,
            (r.hand_push_force_desired[0].x - r.hand_push_force[0].x).abs(),
            r.com_error.norm() * 1e3,
            r.angular_momentum_com.norm(),
        ];
        values.extend(s.v.iter().skip(6).map(|w| w.abs()));
        for (k, &x) in values.iter().enumerate() {
            self.peaks[k].see(x, t);
            self.finals[k] = x;
        }
        let tau = r.tau_ref.clone();
        if !last {
            s.plant.step(&tau).unwrap_or_else(|e| panic!("{}: {e}", self.name));
        }
        tau
    }
}

#[test]
fn rapier_and_exact_plants_agree_on_the_shipped_scenario() {
    let rapier_config = shipped();
    assert_eq!(rapier_config.simulation.engine, Engine::Rapier, "the shipped engine");
    let mut exact_config = rapier_config.clone();
    exact_config.simulation.engine = Engine::Exact;
    let mut a = Trace::new("rapier", &rapier_config);
    let mut b = Trace::new("exact", &exact_config);
    let dt = rapier_config.simulation.dt;
    let steps = (rapier_config.simulation.duration / dt).round() as usize;
    let joint_names = a.setup.model.joint_names().to_vec();

    // Joint torques, step by step: the largest difference and where.
    let (mut dtau, mut dtau_t, mut dtau_joint) = (0.0_f64, 0.0, 0usize);
    let mut tau_max = 0.0_f64;
    for step in 0..=steps {
        let t = step as f64 * dt;
        let ta = a.step(t, step == steps);
        let tb = b.step(t, step == steps);
        tau_max = tau_max.max(ta.amax());
        for (j, (x, y)) in ta.iter().zip(tb.iter()).enumerate() {
            if (x - y).abs() > dtau {
                (dtau, dtau_t, dtau_joint) = ((x - y).abs(), t, j);
            }
        }
    }

    let name = |k: usize| if k < 4 { PANELS[k].to_string() } else { format!("|dθ/dt| {} [rad/s]", joint_names[k - 4]) };
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs());
    eprintln!("{:<34} {:>12} {:>8} {:>12} {:>8} {:>9} {:>9}", "channel", "rapier peak", "t [s]", "exact peak", "t [s]", "Δpeak", "Δt");
    let (mut worst_peak, mut worst_time) = ((0.0_f64, 0usize), (0.0_f64, 0usize));
    for k in 0..a.peaks.len() {
        let (p, q) = (a.peaks[k], b.peaks[k]);
        let (dp, dt_rel) = (rel(p.value, q.value), rel(p.t, q.t));
        eprintln!(
            "{:<34} {:>12.5e} {:>8.3} {:>12.5e} {:>8.3} {:>8.3}% {:>8.3}%",
            name(k),
            p.value,
            p.t,
            q.value,
            q.t,
            dp * 100.0,
            dt_rel * 100.0
        );
        if dp > worst_peak.0 {
            worst_peak = (dp, k);
        }
        if dt_rel > worst_time.0 {
            worst_time = (dt_rel, k);
        }
    }
    eprintln!("{:<34} {:>12} {:>12} {:>9}", "final value at 12 s", "rapier", "exact", "ratio");
    let mut worst_order = (0.0_f64, 0usize);
    for k in 0..4 {
        let (x, y) = (a.finals[k], b.finals[k]);
        let order = (x / y).log10().abs();
        eprintln!("{:<34} {:>12.4e} {:>12.4e} {:>9.3}", name(k), x, y, x / y);
        if order > worst_order.0 {
            worst_order = (order, k);
        }
    }
    eprintln!(
        "joint torques: max |τ_rapier − τ_exact| = {dtau:.3e} N·m ({} at t = {dtau_t:.3} s); max |τ| = {tau_max:.3} N·m",
        joint_names[dtau_joint]
    );

    assert!(worst_peak.0 < 5e-3, "{}: peaks differ by {:.3} %", name(worst_peak.1), worst_peak.0 * 100.0);
    assert!(worst_time.0 < 5e-3, "{}: peak times differ by {:.3} %", name(worst_time.1), worst_time.0 * 100.0);
    assert!(worst_order.0 < 1.0, "{}: final values differ by more than an order of magnitude", name(worst_order.1));
    assert!(dtau < 1e-3, "joint torques differ by {dtau:.3e} N·m ({} at t = {dtau_t:.3} s)", joint_names[dtau_joint]);
}
