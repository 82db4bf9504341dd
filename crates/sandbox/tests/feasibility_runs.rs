//! The feasibility report and the foot and actuator models on whole runs: the shipped scenario
//! welded and on contact feet, the edge scenario (flagged when welded, failing as predicted on a
//! floor), the run without the joint damper, saturation, and `--strict` through the binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use sandbox::config::{load_config, FeetModel, SandboxConfig, TorqueLimits};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunError, RunOptions};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

fn shipped() -> SandboxConfig {
    load_config(&assets().join("sandbox.toml"), &[]).unwrap()
}

fn edge() -> SandboxConfig {
    load_config(&assets().join("scenarios/feasibility_edge.toml"), &[]).unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("feasibility_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(dir: &Path) -> RunOptions {
    RunOptions { out_dir: dir.to_path_buf(), render_frames: false, progress: false, write_csv: true, write_plot: true }
}

fn reasons(s: &RunSummary) -> String {
    s.infeasible_reasons.join("\n")
}

/// The time a reason gives as "first at t = …" (or its only time).
fn first_time(reason: &str) -> f64 {
    let at = reason.rfind("first at t = ").map(|i| i + 13).or_else(|| reason.find("t = ").map(|i| i + 4)).unwrap();
    reason[at..].split(' ').next().unwrap().trim_end_matches(|c: char| !c.is_ascii_digit()).parse().unwrap()
}

#[test]
fn shipped_scenario_welded_is_feasible_unsaturated_and_its_minimum_normal_force_is_in_the_motion() {
    let dir = out_dir("shipped_welded");
    let s = run(&shipped(), &opts(&dir), None).unwrap();
    assert!(s.feasible, "{}", reasons(&s));
    assert_eq!(s.feet_model, "welded");
    // The URDF's 10 N·m and 6 rad/s are never reached: peak 1.7 N·m at RLEG4.
    let peak = s.peak_torque_ratio.unwrap();
    assert!((peak - 0.1715).abs() < 0.001, "peak |τ|/τ_max {peak}");
    assert_eq!(s.peak_torque_joint, "RLEG4");
    assert_eq!(s.torque_over_limit_steps, 0);
    assert_eq!(s.torque_saturated_steps, 0);
    assert!(s.peak_speed_ratio.unwrap() < 0.05, "{:?}", s.peak_speed_ratio);
    // Settled before t = 0: the minimum normal force is the motion's (29.52 N at 3.36 s, the
    // right sole, while the CoM is furthest left), not a start-up transient (29.07 N at 2 ms
    // without settling).
    let t_min = s.min_foot_normal_force_t_s.unwrap();
    assert!((3.2..3.5).contains(&t_min), "min normal force at t = {t_min} s");
    assert!((s.min_foot_normal_force_n - 29.52).abs() < 0.01, "{}", s.min_foot_normal_force_n);
    assert_eq!(s.min_foot_normal_force_foot, "RLEGEE");
    // docs/feasibility.md: min CoP margin 11.2 mm (right sole, 5.27 s), max friction use 0.089.
    assert!((s.min_cop_margin_mm.unwrap() - 11.2).abs() < 0.05, "{:?}", s.min_cop_margin_mm);
    assert_eq!(s.min_cop_margin_foot, "RLEGEE");
    assert!((s.max_friction_ratio.unwrap() - 0.089).abs() < 0.001, "{:?}", s.max_friction_ratio);
    // Settled: the welds' drift over the run is the motion's, 2.1e-4 mm (the README's outcome table).
    assert!((s.max_foot_drift_mm - 2.1e-4).abs() < 0.2e-4, "{}", s.max_foot_drift_mm);
    assert!(dir.join("feasibility.png").is_file());
    // The CSV carries the report's columns.
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for c in
        ["foot_r_cop_x_mm", "foot_l_cop_margin_mm", "foot_r_normal_force_n", "foot_l_friction_use", "torque_ratio_max"]
    {
        assert!(header.contains(&c), "no column {c}");
    }
}

#[test]
fn contact_feet_meet_the_papers_outcome_and_the_soles_stay_put() {
    let mut c = shipped();
    c.feet.model = FeetModel::Contact;
    let dir = out_dir("shipped_contact");
    let s = run(&c, &opts(&dir), None).expect("the shipped scenario stands on a floor");
    assert_eq!(s.steps, 12001);
    assert!(s.final_hand_position_error_mm < 1.0, "{}", s.final_hand_position_error_mm);
    assert!(s.final_hand_force_error_n < 0.05, "{}", s.final_hand_force_error_n);
    assert!(s.final_com_error_mm < 1.0, "{}", s.final_com_error_mm);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2, "{}", s.max_joint_speed_last_second_rad_s);
    // Each sole moves < 0.5 mm over the run (measured 2.4 µm with the shipped contact settings).
    assert!(s.max_foot_drift_mm < 0.5, "{}", s.max_foot_drift_mm);
    // docs/plants.md: 2.4 µm.
    assert!(s.max_foot_drift_mm < 0.003, "the shipped contact settings hold to µm: {}", s.max_foot_drift_mm);
    assert!(s.feasible, "{}", reasons(&s));
    // The contact forces, decoded point by point, equal the welds' reactions of the same motion:
    // the feet do not move, so the floor must carry what the welds carried (29.52 N minimum).
    assert!((s.min_foot_normal_force_n - 29.52).abs() < 0.01, "{}", s.min_foot_normal_force_n);
    assert!((s.min_cop_margin_mm.unwrap() - 11.2).abs() < 0.1, "{:?}", s.min_cop_margin_mm);
}

#[test]
fn edge_scenario_is_flagged_when_welded_and_fails_as_predicted_on_a_floor() {
    // Welded (the paper): the run completes and meets Fig. 2's outcome, yet the report says no.
    let dir = out_dir("edge_welded");
    let s = run(&edge(), &opts(&dir), None).expect("the welded edge run completes");
    assert_eq!(s.steps, 12001);
    assert!(s.final_hand_position_error_mm < 1.0 && s.final_com_error_mm < 1.0 && s.final_hand_force_error_n < 0.05);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2);
    assert!(!s.feasible);
    let text = reasons(&s);
    let right =
        s.infeasible_reasons.iter().find(|r| r.starts_with("CoP of sole RLEGEE leaves its polygon")).expect(&text);
    let left =
        s.infeasible_reasons.iter().find(|r| r.starts_with("CoP of sole LLEGEE leaves its polygon")).expect(&text);
    // docs/feasibility.md: -9.45 mm (RLEGEE, 5.27 s), first outside at 3.34 s; LLEGEE -6.69 mm, from 3.58 s.
    assert!((s.min_cop_margin_mm.unwrap() + 9.45).abs() < 0.05, "{:?}", s.min_cop_margin_mm);
    assert!(left.contains("margin -6.69 mm") && (first_time(left) - 3.58).abs() < 0.01, "{left}");
    assert_eq!(s.min_cop_margin_foot, "RLEGEE");
    let predicted = first_time(right);
    assert!((predicted - 3.34).abs() < 0.01, "{right}");
    // Then the right sole, its CoP past the edge, has no yaw capacity left either (the
    // rectangle's contact wrench cone); nothing else is wrong: friction, normal forces, torques
    // and speeds are fine.
    assert_eq!(s.infeasible_reasons.len(), 3, "{text}");
    let torsion = &s.infeasible_reasons[2];
    assert!(torsion.starts_with("torsional friction use of sole RLEGEE") && first_time(torsion) > predicted, "{text}");

    // On a floor it fails the way the report predicted: the right sole, whose CoP the report saw
    // leave first, tips once the CoP reaches its edge.
    let mut c = edge();
    c.feet.model = FeetModel::Contact;
    let dir = out_dir("edge_contact");
    match run(&c, &opts(&dir), None) {
        Err(RunError::Diverged { t, quantity, kept }) => {
            assert!(quantity.contains("sole `RLEGEE` tilted") && quantity.contains("the foot tips"), "{quantity}");
            assert!(t > predicted && t < predicted + 0.5, "stopped at {t} s, predicted {predicted} s");
            // docs/feasibility.md: 3.55 s.
            assert!((t - 3.554).abs() < 0.01, "{t}");
            assert!(kept.contains("summary.json") && kept.contains("feasibility.png"), "{kept}");
        }
        other => panic!("the contact run must stop with the sole tipping: {other:?}"),
    }
    let s = RunSummary::read_summary_json(&dir.join("summary.json")).unwrap();
    assert!(!s.feasible);
    let last = s.infeasible_reasons.last().unwrap();
    assert!(last.starts_with("the run stopped at t = 3.554 s") && last.contains("RLEGEE"), "{last}");
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"status\": \"failed\"") && json.contains("\"stopped_at_t_s\": 3.55"), "{json}");
    // The CoP of a floor contact cannot leave the sole: it reaches the edge (within the solver's
    // 0.1 mm lever-arm tolerance) and the sole tips about it.
    let m = s.min_cop_margin_mm.unwrap();
    assert!(m > -0.1 && m < 0.5, "min CoP margin on the floor {m} mm");
    assert!(reasons(&s).contains("CoP of sole RLEGEE reaches its polygon's edge"), "{}", reasons(&s));
    // The time series up to the stop is there.
    let rows = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap().lines().count();
    assert!(rows > 300, "{rows} lines");
}

/// The paper's future work on the edge scenario: where the pseudo-inverse tips a sole on the
/// floor (above), the contact QP keeps every contact margin positive on the same floor, the soles
/// stay put and the task is tracked as well as with welded feet. With the fixed torsional
/// coefficient instead of the rectangle's contact wrench cone a sole pivots about its corner.
#[test]
fn the_contact_qp_completes_the_edge_scenario_on_a_floor() {
    use rns_control::controller::{Distribution, TorsionModel};
    let mut c = edge();
    c.feet.model = FeetModel::Contact;
    c.controller.distribution = Distribution::Qp;
    let dir = out_dir("edge_contact_qp");
    let s = run(&c, &opts(&dir), None).expect("the qp run on contact feet completes");
    assert_eq!(s.steps, 12001);
    assert!(s.feasible, "{}", reasons(&s));
    let q = &c.controller.qp;
    // Every margin positive: the QP's 5 mm CoP margin is met to within 1.5 mm by the floor's
    // contact forces (docs/distribution.md: 3.61 mm), f_z far above f_min, friction use far below μ.
    let m = s.min_cop_margin_mm.unwrap();
    assert!(m > 3.0 && m < q.cop_margin * 1e3, "min CoP margin {m} mm");
    assert!(s.min_foot_normal_force_n > 19.0, "{}", s.min_foot_normal_force_n);
    assert!(s.max_friction_ratio.unwrap() < 0.1, "{:?}", s.max_friction_ratio);
    assert!(s.max_foot_drift_mm < 0.01, "the soles moved {} mm", s.max_foot_drift_mm);
    assert_eq!(s.qp_relaxed_steps, 0);
    assert!(s.qp_solved_steps > 4000, "{}", s.qp_solved_steps);
    // Tracked as with welded feet (docs/distribution.md: 0.11 mm, the welded run's too).
    assert!(s.final_hand_position_error_mm < 0.2 && s.final_com_error_mm < 0.01 && s.final_hand_force_error_n < 0.05);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2);

    c.controller.qp.torsion_model = TorsionModel::Coefficient;
    let dir = out_dir("edge_contact_qp_coefficient");
    match run(&c, &opts(&dir), None) {
        Err(RunError::Diverged { t, quantity, .. }) => {
            assert!(quantity.contains("sole `RLEGEE` tilted"), "{quantity}");
            assert!(t > 4.0 && t < 5.0, "{t}");
            // The report (the same rectangle cone) saw the yaw capacity run out before the stop.
            let s = RunSummary::read_summary_json(&dir.join("summary.json")).unwrap();
            let text = reasons(&s);
            let torsion = s.infeasible_reasons.iter().find(|r| r.starts_with("torsional friction use of sole RLEGEE"));
            let torsion = torsion.expect(&text);
            assert!(first_time(torsion) < t - 0.1, "{torsion} (stop at {t} s)");
        }
        other => panic!("with the fixed torsion coefficient the right sole pivots: {other:?}"),
    }
}

#[test]
fn without_the_joint_damper_the_report_flags_torque_and_the_joint_limit() {
    let mut c = shipped();
    c.controller.k_d = 0.0;
    let dir = out_dir("kd0");
    // How far the undamped null space drifts is chaotic (docs/feasibility.md, "Actuator limits": a
    // rounding-level change to the controller turned a stop at LARM4's limit at t = 6.38 s into a
    // run to 12 s with LARM4 0.0195 rad beyond it, inside the 0.02 rad margin). Either ending is
    // accepted; what is checked is what comes before the chaotic part, and that a stop, if any,
    // is that joint limit.
    let t_end = match run(&c, &opts(&dir), None) {
        Ok(s) => {
            assert_eq!(s.steps, 12001);
            12.0
        }
        Err(RunError::Diverged { t, quantity, .. }) => {
            assert!(quantity.contains("joint LARM4 is") && quantity.contains("beyond its limit"), "{quantity}");
            t
        }
        other => panic!("k_d = 0 either completes or stops at a joint limit: {other:?}"),
    };
    let s = RunSummary::read_summary_json(&dir.join("summary.json")).unwrap();
    assert!(!s.feasible);
    let text = reasons(&s);
    let torque = s.infeasible_reasons.iter().find(|r| r.starts_with("torque of joint")).expect(&text);
    let range = s.infeasible_reasons.iter().find(|r| r.contains("leaves its range")).expect(&text);
    assert!(range.starts_with("joint LARM4 leaves its range"), "{range}");
    assert!(first_time(range) < t_end, "{range} (end at {t_end} s)");
    // docs/feasibility.md: LARM4 over its 10 N·m from 4.53 s, more than ten times over it.
    assert!(
        torque.starts_with("torque of joint LARM4 reaches ") && (first_time(torque) - 4.53).abs() < 0.01,
        "{torque}"
    );
    assert!(s.peak_torque_ratio.unwrap() > 10.0, "{:?}", s.peak_torque_ratio);
}

#[test]
fn saturation_clamps_torques_and_counts_the_steps() {
    // RLEG4 holds 1.40 N·m at rest and needs up to 1.72 N·m while the CoM moves (at 1.60 N·m
    // by 3 s); give it 1.5 N·m and saturate: it clamps once the CoM is on its way.
    let mut c = shipped();
    c.simulation.duration = 3.0;
    c.simulation.torque_limits = TorqueLimits::Saturate;
    c.robot.effort_limits.insert("RLEG4".into(), 1.5);
    let dir = out_dir("saturate");
    let s = run(&c, &opts(&dir), None).expect("a mildly saturated run completes");
    assert!(s.torque_saturated_steps > 100 && s.torque_saturated_steps < 2900, "{}", s.torque_saturated_steps);
    // The plant clamps exactly the steps at which the command exceeds the limit (the report
    // also sees the last sample's command, which no step applies).
    let d = s.torque_over_limit_steps - s.torque_saturated_steps;
    assert!(d <= 1, "{} commanded over the limit, {} clamped", s.torque_over_limit_steps, s.torque_saturated_steps);
    assert_eq!(s.peak_torque_joint, "RLEG4");
    assert!(!s.feasible && reasons(&s).contains("torque of joint RLEG4"), "{}", reasons(&s));
    // Monitoring the same limit applies the commands as they are: nothing saturated.
    c.simulation.torque_limits = TorqueLimits::Monitor;
    let m = run(&c, &opts(&out_dir("monitor")), None).unwrap();
    assert_eq!(m.torque_saturated_steps, 0);
    assert!(m.torque_over_limit_steps > 100);
}

fn sandbox(args: &[&str], out: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sandbox"))
        .args(["--no-render", "--quiet", "--out"])
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    (o.status.code().unwrap_or(-1), text)
}

#[test]
fn strict_makes_an_infeasible_run_exit_non_zero_after_writing_its_outputs() {
    let config = assets().join("scenarios/feasibility_edge.toml");
    let config = config.to_str().unwrap();
    // 4 s: the CoPs leave the soles from 3.34 s.
    let common = ["--config", config, "--set", "simulation.duration=4"];
    let dir = out_dir("strict_off");
    let (code, text) = sandbox(&common, &dir);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("INFEASIBLE") && text.contains("CoP of sole RLEGEE leaves its polygon"), "{text}");
    let dir = out_dir("strict_on");
    let (code, text) = sandbox(&[&common[..], &["--strict"]].concat(), &dir);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("error: run failed: the run is infeasible (feasibility.strict)"), "{text}");
    assert!(text.contains("INFEASIBLE"), "the verdict is printed before the error: {text}");
    for f in ["summary.json", "feasibility.png", "fig2.png", "timeseries.csv"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // The config key does the same.
    let (code, _) = sandbox(&[&common[..], &["--set", "feasibility.strict=true"]].concat(), &out_dir("strict_key"));
    assert_eq!(code, 1);
}
