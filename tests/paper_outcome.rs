//! The paper's outcome (section 4, Fig. 2), asserted on the closed-loop Rapier run of the shipped
//! configuration: the errors appear, then converge; the redundant motion dies out; the feet hold.

use sandbox::config::{load_config, SandboxConfig};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunOptions};
use std::path::{Path, PathBuf};

fn shipped() -> SandboxConfig {
    load_config(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"), &[]).unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_to(config: &SandboxConfig, dir: &Path, csv: bool) -> RunSummary {
    let opts = RunOptions {
        out_dir: dir.to_path_buf(),
        render_frames: false,
        progress: false,
        write_csv: csv,
        write_plot: true,
    };
    run(config, &opts, None).expect("the shipped scenario runs")
}

#[test]
fn shipped_scenario_reproduces_the_papers_outcome() {
    let dir = out_dir("paper_outcome");
    let s = run_to(&shipped(), &dir, true);
    assert_eq!(s.steps, 12001);
    assert!((s.sim_time_s - 12.0).abs() < 1e-9);
    // The errors appear: the hand lags its 30 mm stroke and presses into the 1000 N/m wall (3 N =
    // 3 mm), the force lags its 3 N profile and the CoM its 20 mm stroke.
    assert!(s.peak_hand_position_error_mm > 1.0, "{}", s.peak_hand_position_error_mm);
    assert!(s.peak_hand_force_error_n > 0.01, "{}", s.peak_hand_force_error_n);
    assert!(s.peak_com_error_mm > 0.1, "{}", s.peak_com_error_mm);
    // ... and converge by 12 s (the thresholds of the plant issue).
    assert!(s.final_hand_position_error_mm < 1.0, "{}", s.final_hand_position_error_mm);
    assert!(s.final_hand_force_error_n < 0.05, "{}", s.final_hand_force_error_n);
    assert!(s.final_com_error_mm < 1.0, "{}", s.final_com_error_mm);
    // Every joint speed below 1e-2 rad/s over 11–12 s: the joint damper suppressed the redundant motion.
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2, "{}", s.max_joint_speed_last_second_rad_s);
    // The feet hold (impulse fixed joints; 0.1 mm is 100x what the solver leaves) and no limit is crossed.
    assert!(s.max_foot_drift_mm < 0.1, "{}", s.max_foot_drift_mm);
    assert_eq!(s.joint_limit_violations, 0);
    for f in ["timeseries.csv", "summary.json", "fig2.png", "config_used.toml"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
}

/// Same inputs, bit-identical CSV (2 s of the scenario, force and motion both active).
#[test]
fn same_inputs_give_a_bit_identical_csv() {
    let mut c = shipped();
    c.simulation.duration = 2.0;
    let (a, b) = (out_dir("det_a"), out_dir("det_b"));
    run_to(&c, &a, true);
    run_to(&c, &b, true);
    let (x, y) = (std::fs::read(a.join("timeseries.csv")).unwrap(), std::fs::read(b.join("timeseries.csv")).unwrap());
    assert!(x.len() > 10_000);
    assert!(x == y, "two identical runs wrote different CSV files");
}

/// `config_used.toml` reproduces the run.
#[test]
fn config_used_reproduces_the_run() {
    let mut c = shipped();
    c.simulation.duration = 1.0;
    c.render.contact_sheet_times = vec![0.0, 1.0];
    c.controller.k_d = 7.5;
    let a = out_dir("repro_a");
    let s1 = run_to(&c, &a, true);
    let again = load_config(&a.join("config_used.toml"), &[]).unwrap();
    assert_eq!(again, c);
    let b = out_dir("repro_b");
    let s2 = run_to(&again, &b, true);
    assert_eq!(std::fs::read(a.join("timeseries.csv")).unwrap(), std::fs::read(b.join("timeseries.csv")).unwrap());
    assert_eq!(s1.final_com_error_mm, s2.final_com_error_mm);
}

/// The same outcome on the exact plant (`simulation.engine = "exact"`: rns-control's own
/// dynamics with ideal welds, no Rapier).
#[test]
fn exact_engine_reproduces_the_papers_outcome() {
    let mut c = shipped();
    c.simulation.engine = sandbox::config::Engine::Exact;
    let dir = out_dir("paper_outcome_exact");
    let s = run_to(&c, &dir, false);
    assert_eq!(s.steps, 12001);
    assert!(s.peak_hand_position_error_mm > 1.0, "{}", s.peak_hand_position_error_mm);
    assert!(s.peak_hand_force_error_n > 0.01, "{}", s.peak_hand_force_error_n);
    assert!(s.peak_com_error_mm > 0.1, "{}", s.peak_com_error_mm);
    assert!(s.final_hand_position_error_mm < 1.0, "{}", s.final_hand_position_error_mm);
    assert!(s.final_hand_force_error_n < 0.05, "{}", s.final_hand_force_error_n);
    assert!(s.final_com_error_mm < 1.0, "{}", s.final_com_error_mm);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2, "{}", s.max_joint_speed_last_second_rad_s);
    // Ideal welds: the soles stay put to the second-order drift of the velocity-level weld.
    assert!(s.max_foot_drift_mm < 1e-3, "{}", s.max_foot_drift_mm);
    assert_eq!(s.joint_limit_violations, 0);
}
