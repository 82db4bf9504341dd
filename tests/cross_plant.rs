//! Cross-plant agreement: the shipped scenario on the Rapier plant and on the exact plant
//! (`simulation.engine = "exact"`, rns-control's own dynamics with ideal welds), run side by side
//! with one controller each. They must agree on every peak of Fig. 2 and its time, on the final
//! errors, on the joint torques over the whole run and on the ground's wrench on each sole. A
//! Rapier upgrade that silently changes the multibody dynamics, the weld impulses (or how they
//! are reported) or the integrator fails here.
//!
//! What the two plants share and where they differ is in `crates/sandbox/src/plant/exact.rs`;
//! docs/plants.md ("The exact plant") quotes the numbers this test prints
//! (`cargo test -p sandbox --test workspace cross_plant -- --nocapture`).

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

const PANELS: [&str; 4] =
    ["(a) hand position error [mm]", "(b) hand force error [N]", "(c) CoM error [mm]", "(d) |l_c| [kg m²/s]"];

impl Trace {
    fn new(name: &'static str, config: &SandboxConfig) -> Self {
        let setup = setup(config).expect("setup");
        let n = setup.model.n_joints();
        Trace { name, setup, peaks: vec![Peak::default(); 4 + n], finals: vec![0.0; 4 + n] }
    }

    /// One closed-loop step at `t`: returns τ^ref and the foot wrenches of the step before
    /// (the plant is stepped unless `last`).
    fn step(&mut self, t: f64, last: bool) -> (nalgebra::DVector<f64>, [nalgebra::Vector6<f64>; 2]) {
        let s = &mut self.setup;
        s.plant.state(&mut s.q, &mut s.v);
        let push = s.plant.hand_push_force();
        let r = s
            .controller
            .step(
                &s.model,
                &mut s.data,
                t,
                &MeasuredState { q: &s.q, v: &s.v, hand_push_force: [push, Vector3::zeros()] },
            )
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
        let feet = s.plant.foot_wrenches();
        if !last {
            s.plant.step(&tau).unwrap_or_else(|e| panic!("{}: {e}", self.name));
        }
        (tau, feet)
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

    // Joint torques, step by step: the largest difference and where, over the run and after the
    // start (see below); the ground's wrench on each sole.
    let (mut dtau, mut dtau_t, mut dtau_joint) = (0.0_f64, 0.0, 0usize);
    let mut dtau_late = 0.0_f64;
    let mut tau_max = 0.0_f64;
    let (mut df, mut dn, mut df_late, mut dn_late) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut drift_a, mut drift_b) = (0.0_f64, 0.0_f64);
    let (mut first_speed, mut first_sink) = (0.0, 0.0);
    for step in 0..=steps {
        let t = step as f64 * dt;
        if step == 1 {
            first_sink = a.setup.plant.foot_drift();
        }
        let (ta, fa) = a.step(t, step == steps);
        let (tb, fb) = b.step(t, step == steps);
        if step == 1 {
            // The state after Rapier's first step (read by `a.step` above).
            first_speed = a.setup.v.rows(6, a.setup.v.len() - 6).amax();
        }
        drift_a = drift_a.max(a.setup.plant.foot_drift());
        drift_b = drift_b.max(b.setup.plant.foot_drift());
        tau_max = tau_max.max(ta.amax());
        for (j, (x, y)) in ta.iter().zip(tb.iter()).enumerate() {
            if (x - y).abs() > dtau {
                (dtau, dtau_t, dtau_joint) = ((x - y).abs(), t, j);
            }
        }
        if t >= START_TRANSIENT_S {
            dtau_late = dtau_late.max((&ta - &tb).amax());
        }
        if step > 0 {
            for s in 0..2 {
                let d = fa[s] - fb[s];
                let (f, n) = (d.fixed_rows::<3>(0).norm(), d.fixed_rows::<3>(3).norm());
                df = df.max(f);
                dn = dn.max(n);
                if t >= START_TRANSIENT_S {
                    df_late = df_late.max(f);
                    dn_late = dn_late.max(n);
                }
            }
        }
    }

    let name =
        |k: usize| if k < 4 { PANELS[k].to_string() } else { format!("|dθ/dt| {} [rad/s]", joint_names[k - 4]) };
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs());
    eprintln!(
        "{:<34} {:>12} {:>8} {:>12} {:>8} {:>9} {:>9}",
        "channel", "rapier peak", "t [s]", "exact peak", "t [s]", "Δpeak", "Δt"
    );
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
        "joint torques: max |τ_rapier − τ_exact| = {dtau:.3e} N·m ({} at t = {dtau_t:.3} s), {dtau_late:.3e} N·m from \
         t = {START_TRANSIENT_S} s; max |τ| = {tau_max:.3} N·m",
        joint_names[dtau_joint]
    );
    eprintln!(
        "foot wrenches: max |Δf| = {df:.3e} N, |Δn| = {dn:.3e} N·m; from t = {START_TRANSIENT_S} s: {df_late:.3e} N, {dn_late:.3e} N·m"
    );
    eprintln!(
        "after Rapier's first step: joint speeds up to {first_speed:.3e} rad/s, soles {first_sink:.3e} m off; \
         sole drift over the run: rapier {drift_a:.3e} m, exact {drift_b:.3e} m"
    );
    let ratios: Vec<f64> = (0..4).map(|k| a.finals[k] / b.finals[k]).collect();
    let pct = |k: usize| rel(a.peaks[k].value, b.peaks[k].value) * 100.0;
    // docs/plants.md quotes the plant as shipped (the patched Rapier with explicit Coriolis terms);
    // `--features pristine-rapier` (Rapier's default semi-implicit terms) checks the tolerances only.
    #[cfg(not(feature = "pristine-rapier"))]
    check_plants_page(&[
        ("peak_worst_pct", worst_peak.0 * 100.0),
        ("peak_a_pct", pct(0)),
        ("peak_b_pct", pct(1)),
        ("time_worst_pct", worst_time.0 * 100.0),
        ("time_worst_rapier_s", a.peaks[worst_time.1].t),
        ("time_worst_exact_s", b.peaks[worst_time.1].t),
        ("final_ratio_min", ratios.iter().copied().fold(f64::INFINITY, f64::min)),
        ("final_ratio_max", ratios.iter().copied().fold(0.0, f64::max)),
        ("torque_max_nm", dtau),
        ("torque_late_nm", dtau_late),
        ("tau_max_nm", tau_max),
        ("foot_force_late_n", df_late),
        ("foot_moment_late_nm", dn_late),
        ("foot_force_first_n", df),
        ("first_step_speed_rad_s", first_speed),
        ("first_step_sink_um", first_sink * 1e6),
        ("rapier_drift_m", drift_a),
        ("exact_drift_m", drift_b),
    ]);

    assert!(worst_peak.0 < 5e-3, "{}: peaks differ by {:.3} %", name(worst_peak.1), worst_peak.0 * 100.0);
    assert!(worst_time.0 < 5e-3, "{}: peak times differ by {:.3} %", name(worst_time.1), worst_time.0 * 100.0);
    assert!(worst_order.0 < 1.0, "{}: final values differ by more than an order of magnitude", name(worst_order.1));
    assert!(dtau < 1e-3, "joint torques differ by {dtau:.3e} N·m ({} at t = {dtau_t:.3} s)", joint_names[dtau_joint]);
    // After the first steps (see START_TRANSIENT_S) the torques agree 25x more closely; the
    // difference left is first order in dt (it halves with dt; measured, see docs/plants.md).
    assert!(dtau_late < 1e-4, "joint torques differ by {dtau_late:.3e} N·m after t = {START_TRANSIENT_S} s");
    // The ground reaction on each sole (≈ 30 N each) as Rapier reports it (decoded weld
    // impulses) against the exact constraint force: this is what an upgrade that changes the
    // reported impulses breaks.
    assert!(df_late < 1e-3, "foot forces differ by {df_late:.3e} N after t = {START_TRANSIENT_S} s");
    assert!(dn_late < 1e-4, "foot moments differ by {dn_late:.3e} N·m after t = {START_TRANSIENT_S} s");
}

/// With enough Gauss–Seidel sweeps for its welds to converge, Rapier's first steps agree with the
/// exact plant's to rounding: the start transient of the shipped setting is Rapier's unconverged
/// weld solve and nothing else.
#[test]
fn with_converged_welds_the_first_steps_agree_to_rounding() {
    let mut rapier = shipped();
    rapier.simulation.duration = 0.005;
    // From the configured posture, not settled: the transient is what settling removes.
    rapier.simulation.settle_time = 0.0;
    let four = rapier.clone();
    rapier.simulation.solver_iterations = 50;
    let mut exact = rapier.clone();
    exact.simulation.engine = Engine::Exact;
    let (mut a, mut a4, mut b) =
        (Trace::new("rapier", &rapier), Trace::new("rapier", &four), Trace::new("exact", &exact));
    let (mut converged, mut shipped_sweeps) = (0.0_f64, 0.0_f64);
    for step in 0..=5 {
        let t = step as f64 * rapier.simulation.dt;
        let ((ta, _), (t4, _), (tb, _)) = (a.step(t, false), a4.step(t, false), b.step(t, false));
        converged = converged.max((&ta - &tb).amax());
        shipped_sweeps = shipped_sweeps.max((&t4 - &tb).amax());
    }
    eprintln!("first 5 ms: max |Δτ| {converged:.3e} N·m with 50 sweeps, {shipped_sweeps:.3e} N·m with 4");
    // Rounding, and what 50 sweeps leave unconverged (measured 8e-13 N·m).
    assert!(converged < 1e-11, "{converged:e}");
    assert!(shipped_sweeps > 1e-4, "{shipped_sweeps:e}");
}

/// With Rapier's welds converged, the difference left is the time step's: over 1–2 s of the
/// scenario the largest torque difference halves when dt halves (two first-order integrators of
/// the same dynamics). With Rapier's default semi-implicit Coriolis terms
/// (`--features pristine-rapier`) it is larger, and first order too.
#[test]
fn the_remaining_difference_is_first_order_in_dt() {
    let mut late = Vec::new();
    for dt in [1e-3, 5e-4] {
        let mut rapier = shipped();
        rapier.simulation.solver_iterations = 50;
        rapier.simulation.dt = dt;
        let mut exact = rapier.clone();
        exact.simulation.engine = Engine::Exact;
        let (mut a, mut b) = (Trace::new("rapier", &rapier), Trace::new("exact", &exact));
        let mut d = 0.0_f64;
        let steps = (2.0 / dt).round() as usize;
        for step in 0..=steps {
            let t = step as f64 * dt;
            let ((ta, _), (tb, _)) = (a.step(t, step == steps), b.step(t, step == steps));
            if t >= 1.0 {
                d = d.max((&ta - &tb).amax());
            }
        }
        late.push(d);
    }
    let ratio = late[0] / late[1];
    eprintln!(
        "max |Δτ| over 1–2 s, 50 sweeps: {:.3e} N·m at dt = 1 ms, {:.3e} N·m at 0.5 ms (ratio {ratio:.3})",
        late[0], late[1]
    );
    // docs/plants.md quotes both: as shipped, and with Rapier's default semi-implicit Coriolis terms
    // (`cargo test -p sandbox --features pristine-rapier --test workspace cross_plant::first_order`).
    #[cfg(not(feature = "pristine-rapier"))]
    check_plants_page(&[("dt1_nm", late[0]), ("dt05_nm", late[1]), ("dt_ratio", ratio)]);
    #[cfg(feature = "pristine-rapier")]
    check_plants_page(&[("dt1_semi_nm", late[0]), ("dt05_semi_nm", late[1]), ("dt_semi_ratio", ratio)]);
    assert!((1.8..2.2).contains(&ratio), "ratio {ratio}");
}

/// The numbers docs/plants.md quotes from these tests: `<!--cross:KEY-->NUMBER`, equal to the
/// measured value within the precision printed (`0.082` ±0.0005, `3.7e-5` ±5e-7).
const PLANTS_MD_KEYS: &[&str] = &[
    "peak_worst_pct",
    "peak_a_pct",
    "peak_b_pct",
    "time_worst_pct",
    "time_worst_rapier_s",
    "time_worst_exact_s",
    "final_ratio_min",
    "final_ratio_max",
    "torque_max_nm",
    "torque_late_nm",
    "tau_max_nm",
    "foot_force_late_n",
    "foot_moment_late_nm",
    "foot_force_first_n",
    "first_step_speed_rad_s",
    "first_step_sink_um",
    "rapier_drift_m",
    "exact_drift_m",
    "dt1_nm",
    "dt05_nm",
    "dt_ratio",
    "dt1_semi_nm",
    "dt05_semi_nm",
    "dt_semi_ratio",
];

fn plants_page_markers() -> Vec<(String, String)> {
    crate::docs_pages::marked_numbers("docs/plants.md", "cross")
}

/// Checks the markers of docs/plants.md for `values` (each key must be marked at least once).
fn check_plants_page(values: &[(&str, f64)]) {
    for &(key, _) in values {
        assert!(PLANTS_MD_KEYS.contains(&key), "{key} is not in PLANTS_MD_KEYS");
    }
    let owned: Vec<(String, f64)> = values.iter().map(|&(k, v)| (k.to_string(), v)).collect();
    crate::docs_pages::check_marked_numbers("docs/plants.md", "cross", &owned);
}

#[test]
fn every_cross_plant_number_in_the_plants_page_is_checked() {
    let markers = plants_page_markers();
    for (key, _) in &markers {
        assert!(
            PLANTS_MD_KEYS.contains(&key.as_str()),
            "docs/plants.md marks <!--cross:{key}-->, which no test checks"
        );
    }
    for key in PLANTS_MD_KEYS {
        assert!(markers.iter().any(|(k, _)| k == key), "docs/plants.md does not quote <!--cross:{key}-->");
    }
}

/// Rapier's weld rows start every step from zero impulse (joint warm starting is off) and its
/// `solver_iterations` = 4 Gauss–Seidel sweeps do not converge on the first step, when the
/// whole weight comes onto the welds at once: the soles sink 0.36 µm and the joints pick up up
/// to 2e-3 rad/s that the exact plant does not have, and the controller's damper answers with
/// up to 9.5e-4 N·m. With 50 sweeps the first steps agree to rounding
/// (`with_converged_welds_the_first_steps_agree_to_rounding`). The transient is over within a
/// few steps.
const START_TRANSIENT_S: f64 = 0.01;

/// `sandbox sweep --vary simulation.engine=rapier,exact` runs both plants (the value is applied
/// like a `--set`), and a combination the exact plant cannot simulate is refused before anything
/// runs, naming the key.
#[test]
fn a_sweep_can_vary_the_engine() {
    use sandbox::config::parse_set_arg;
    use sandbox::sweep::{build_variants, parse_vary, sweep, SweepOptions, DEFAULT_METRIC};
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cross_plant_sweep");
    let _ = std::fs::remove_dir_all(&dir);
    let mut opts = SweepOptions {
        config_path: Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"),
        sets: vec![parse_set_arg("simulation.duration=1").unwrap()],
        out: Some(dir.clone()),
        vary: vec![parse_vary("simulation.engine=rapier,exact").unwrap()],
        jobs: Some(2),
        metric: DEFAULT_METRIC.into(),
        quiet: true,
        seeds: 1,
        shard: None,
        resume: false,
        yes: false,
    };
    sweep(&opts).expect("the sweep runs");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap_or_else(|| panic!("no column {name}: {csv}"));
    let (engine, status, rms) = (col("simulation.engine"), col("status"), col(DEFAULT_METRIC));
    assert_eq!((rows[1][engine], rows[1][status]), ("rapier", "ok"), "{csv}");
    assert_eq!((rows[2][engine], rows[2][status]), ("exact", "ok"), "{csv}");
    let (a, b): (f64, f64) = (rows[1][rms].parse().unwrap(), rows[2][rms].parse().unwrap());
    assert!(a > 0.0 && (a - b).abs() < 5e-3 * a, "{DEFAULT_METRIC}: rapier {a}, exact {b}");
    let used = std::fs::read_to_string(dir.join("runs/variant_001/seed_000/config_used.toml")).unwrap();
    assert!(used.contains("engine = \"exact\""), "{used}");

    opts.sets.push(parse_set_arg("wall.model=rapier-contact").unwrap());
    let e = build_variants(&opts, &dir).expect_err("the exact plant has no contact wall").to_string();
    assert!(e.contains("wall.model = \"rapier-contact\" is not supported by simulation.engine = \"exact\""), "{e}");
}

/// The two plants side by side on every other shipped robot (Unitree G1, PAL Talos: their
/// wiping scenarios, `assets/scenarios/*_wipe.toml`): every Fig. 2 peak and its time, and the
/// joint torques over the run. The tolerances are HOAP-2's, the torque one relative to the
/// robot's largest torque (Talos's joints carry 20 times HOAP-2's).
#[test]
fn rapier_and_exact_plants_agree_on_every_shipped_robot() {
    for file in ["g1_wipe.toml", "talos_wipe.toml"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios").join(file);
        let rapier_config = load_config(&path, &[]).unwrap();
        assert_eq!(rapier_config.simulation.engine, Engine::Rapier, "{file}");
        let mut exact_config = rapier_config.clone();
        exact_config.simulation.engine = Engine::Exact;
        let (mut a, mut b) = (Trace::new("rapier", &rapier_config), Trace::new("exact", &exact_config));
        let dt = rapier_config.simulation.dt;
        let steps = (rapier_config.simulation.duration / dt).round() as usize;
        let (mut dtau_late, mut tau_max) = (0.0_f64, 0.0_f64);
        for step in 0..=steps {
            let t = step as f64 * dt;
            let ((ta, _), (tb, _)) = (a.step(t, step == steps), b.step(t, step == steps));
            tau_max = tau_max.max(ta.amax());
            if t >= START_TRANSIENT_S {
                dtau_late = dtau_late.max((&ta - &tb).amax());
            }
        }
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs());
        // Panels (a)-(d), and every joint speed that moved (a peak above 1 % of the fastest).
        let fastest = a.peaks[4..].iter().map(|p| p.value).fold(0.0, f64::max);
        let moved = |k: usize| k < 4 || a.peaks[k].value > 0.01 * fastest;
        let worst_peak = (0..a.peaks.len())
            .filter(|&k| moved(k))
            .map(|k| rel(a.peaks[k].value, b.peaks[k].value))
            .fold(0.0, f64::max);
        let worst_time =
            (0..a.peaks.len()).filter(|&k| moved(k)).map(|k| rel(a.peaks[k].t, b.peaks[k].t)).fold(0.0, f64::max);
        eprintln!(
            "{file}: worst peak {:.3} %, worst peak time {:.3} %, max |Δτ| from t = {START_TRANSIENT_S} s {dtau_late:.3e} N·m \
             (max |τ| {tau_max:.2} N·m)",
            worst_peak * 100.0,
            worst_time * 100.0
        );
        assert!(worst_peak < 5e-3, "{file}: peaks differ by {:.3} %", worst_peak * 100.0);
        assert!(worst_time < 5e-3, "{file}: peak times differ by {:.3} %", worst_time * 100.0);
        // First order in dt, as on HOAP-2 (G1: 0.9e-4 of its largest torque).
        assert!(dtau_late < 3e-4 * tau_max, "{file}: joint torques differ by {dtau_late:.3e} N·m");
    }
}
