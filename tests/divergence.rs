//! A diverging run stops with the time and the quantity, keeps the CSV written so far, says so,
//! and exits non-zero — through the real binary.

use std::path::{Path, PathBuf};
use std::process::Command;

fn run(name: &str, sets: &[&str]) -> (i32, String, PathBuf) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("diverge_{name}"));
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    cmd.args(["--no-render", "--quiet", "--out"]).arg(&out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().unwrap();
    let text = String::from_utf8_lossy(&o.stderr).to_string() + &String::from_utf8_lossy(&o.stdout);
    (o.status.code().unwrap_or(-1), text, out)
}

fn assert_kept_csv(out: &Path, msg: &str) {
    assert!(msg.contains("is kept in"), "{msg}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let rows = csv.lines().count();
    assert!(rows >= 2, "the CSV written so far must stay: {rows} lines");
    assert!(csv.lines().all(|l| l.split(',').count() == csv.lines().next().unwrap().split(',').count()));
}

#[test]
fn exploding_gains_stop_on_a_non_finite_state() {
    let (code, msg, out) = run("nan", &["controller.k_pv=[1e300,1e300,1e300]"]);
    assert_ne!(code, 0);
    assert!(msg.contains("simulation stopped at t = 0.00"), "{msg}");
    assert!(msg.contains("non-finite"), "{msg}");
    assert_kept_csv(&out, &msg);
}

#[test]
fn a_joint_beyond_its_limit_stops_the_run() {
    // Lowering the CoM by 80 mm in 2 s bends the ankles past their ±60° pitch range. (A CoM
    // target outside the support polygon, the old way to get here, is now refused before the run.)
    let (code, msg, out) = run("limit", &["task.com.z=[{start=0.0,end=2.0,to=-0.08}]"]);
    assert_ne!(code, 0);
    assert!(msg.contains("beyond its limit") && msg.contains("simulation.joint_limit_margin"), "{msg}");
    assert!(msg.contains("simulation stopped at t = 1.") && msg.contains("LEG5"), "{msg}");
    assert_kept_csv(&out, &msg);
}

#[test]
fn a_foot_torn_off_the_ground_stops_the_run() {
    let (code, msg, out) = run("foot", &["controller.k_pv=[1e9,1e9,1e9]"]);
    assert_ne!(code, 0);
    assert!(msg.contains("sole") && msg.contains("simulation.foot_drift_limit = 5 mm"), "{msg}");
    assert_kept_csv(&out, &msg);
}
