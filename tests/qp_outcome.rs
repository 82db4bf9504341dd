//! The contact-QP distribution (`controller.distribution = "qp"`) in the closed loop on the
//! shipped scenario (welded feet): the paper's outcome (section 4, Fig. 2) holds, whether the QP
//! has nothing to do (the shipped settings) or moves the foot wrenches at every step (a wide CoP
//! margin).

use sandbox::config::{load_config, SandboxConfig};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunOptions};
use std::path::{Path, PathBuf};

fn shipped_qp() -> SandboxConfig {
    let mut c = load_config(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"), &[]).unwrap();
    c.controller.distribution = rns_control::controller::Distribution::Qp;
    c
}

fn run_to(config: &SandboxConfig, name: &str) -> (RunSummary, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    let opts =
        RunOptions { out_dir: dir.clone(), render_frames: false, progress: false, write_csv: true, write_plot: false };
    (run(config, &opts, None).expect("the scenario runs"), dir)
}

/// The thresholds of the plant issue, as in `tests/paper_outcome.rs`.
fn assert_papers_outcome(s: &RunSummary) {
    assert_eq!(s.steps, 12001);
    assert!(s.peak_hand_position_error_mm > 1.0 && s.peak_com_error_mm > 0.1, "the errors must appear");
    assert!(s.final_hand_position_error_mm < 1.0, "{}", s.final_hand_position_error_mm);
    assert!(s.final_hand_force_error_n < 0.05, "{}", s.final_hand_force_error_n);
    assert!(s.final_com_error_mm < 1.0, "{}", s.final_com_error_mm);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2, "{}", s.max_joint_speed_last_second_rad_s);
    assert!(s.max_foot_drift_mm < 0.1, "{}", s.max_foot_drift_mm);
    assert_eq!(s.joint_limit_violations, 0);
    assert_eq!(s.qp_solver_failed_steps, 0);
    assert_eq!(s.qp_relaxed_steps, s.qp_relaxed_cop_margin_steps + s.qp_relaxed_momentum_rate_steps);
}

/// The column `qp_relaxed` of every logged row (0 none, 1 cop_margin, 2 momentum_rate, 3 solver_failed).
fn relaxed_column(dir: &Path) -> Vec<u8> {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "qp_relaxed").expect("a qp_relaxed column");
    assert_eq!(header[col + 1], "qp_iterations");
    lines.map(|l| l.split(',').nth(col).unwrap().parse().unwrap()).collect()
}

/// With the shipped QP settings the paper's foot wrenches satisfy every contact constraint at
/// every step of the shipped scenario: the QP never solves, and the run is the paper's.
#[test]
fn qp_on_the_shipped_scenario_reproduces_the_papers_outcome() {
    let (s, dir) = run_to(&shipped_qp(), "qp_outcome_shipped");
    assert_papers_outcome(&s);
    assert_eq!((s.qp_solved_steps, s.qp_relaxed_steps), (0, 0), "{s:?}");
    assert!(relaxed_column(&dir).iter().all(|&r| r == 0));
}

/// A 28 mm CoP margin leaves 3.5 mm of the 63 mm wide soles: the paper's CoPs leave that strip,
/// so the QP moves the foot wrenches at most steps (and drops the margin where even that strip
/// cannot hold the CoP). The welds take the redistributed internal forces: the outcome holds.
#[test]
fn qp_moving_the_wrenches_every_step_still_meets_the_outcome() {
    let mut c = shipped_qp();
    c.controller.qp.cop_margin = 0.028;
    let (s, dir) = run_to(&c, "qp_outcome_margin");
    assert_papers_outcome(&s);
    // Measured 6830 solving steps and 3733 with the margin dropped (docs/distribution.md quotes them).
    assert!((6700..=6960).contains(&s.qp_solved_steps), "the QP solved at {} steps", s.qp_solved_steps);
    assert!((3650..=3820).contains(&s.qp_relaxed_cop_margin_steps), "{s:?}");
    let relaxed = relaxed_column(&dir);
    let logged = relaxed.iter().filter(|&&r| r != 0).count();
    assert_eq!(logged > 0, s.qp_relaxed_steps > 0, "CSV and summary disagree: {logged} rows, {s:?}");
    // Never the solver failing (3); with welded feet and these settings the contacts and the
    // momentum rate always hold together once the margin is dropped.
    assert!(relaxed.iter().all(|&r| r <= 1), "{relaxed:?}");
    assert_eq!(s.qp_relaxed_momentum_rate_steps, 0);
}
