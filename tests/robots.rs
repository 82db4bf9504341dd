//! The wiping task on the shipped humanoids beside HOAP-2: `assets/scenarios/g1_wipe.toml` (Unitree
//! G1, 29 joints) and `assets/scenarios/talos_wipe.toml` (PAL Talos, 32 joints) meet the paper's
//! criteria at the end of the run with welded feet on both plants and on Rapier with contact
//! feet, and their feasibility reports, judged against each robot's own URDF effort and velocity
//! limits, say feasible. docs/robots.md quotes the numbers this test prints
//! (`cargo test -p sandbox --test workspace robots -- --nocapture`).

use sandbox::config::{load_config, Engine, FeetModel, Robot, SandboxConfig};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunOptions};
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> SandboxConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios").join(name);
    load_config(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_case(config: &SandboxConfig, name: &str) -> RunSummary {
    let opts = RunOptions {
        out_dir: out_dir(name),
        render_frames: false,
        progress: false,
        write_csv: false,
        write_plot: false,
    };
    run(config, &opts, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The paper's criteria at the end of the run, and a feasible report.
fn assert_criteria(name: &str, s: &RunSummary) {
    println!(
        "{name}: final hand {:.2e} mm, force {:.2e} N, CoM {:.2e} mm, max |dq| last 1 s {:.2e} rad/s; \
         peak hand {:.3} mm, force {:.4} N, CoM {:.4} mm; min CoP margin {:.2?} mm, peak |tau|/tau_max {:.3?} ({}), \
         peak |dq|/dq_max {:.4?}; feasible {}",
        s.final_hand_position_error_mm,
        s.final_hand_force_error_n,
        s.final_com_error_mm,
        s.max_joint_speed_last_second_rad_s,
        s.peak_hand_position_error_mm,
        s.peak_hand_force_error_n,
        s.peak_com_error_mm,
        s.min_cop_margin_mm,
        s.peak_torque_ratio,
        s.peak_torque_joint,
        s.peak_speed_ratio,
        s.feasible
    );
    assert_eq!(s.non_finite_steps, 0, "{name}");
    assert!(s.final_hand_position_error_mm < 1.0, "{name}: {}", s.final_hand_position_error_mm);
    assert!(s.final_hand_force_error_n < 0.05, "{name}: {}", s.final_hand_force_error_n);
    assert!(s.final_com_error_mm < 1.0, "{name}: {}", s.final_com_error_mm);
    assert!(s.max_joint_speed_last_second_rad_s < 1e-2, "{name}: {}", s.max_joint_speed_last_second_rad_s);
    assert_eq!(s.joint_limit_violations, 0, "{name}");
    // The errors did appear (the task moved and pushed): a run that stood still would pass the
    // final criteria too.
    assert!(s.peak_hand_position_error_mm > 0.1 && s.peak_hand_force_error_n > 0.001, "{name}");
    assert!(s.feasible, "{name}: {:?}", s.infeasible_reasons);
    assert!(s.peak_torque_ratio.is_some_and(|r| r < 1.0) && s.peak_speed_ratio.is_some_and(|r| r < 1.0), "{name}");
}

fn three_plants(file: &str, robot: &str, dof: usize) {
    let c = scenario(file);
    let r = Robot::load(&c).unwrap();
    assert_eq!(r.model.n_joints(), dof, "{robot}");
    // Judged against the robot's own URDF limits: the profile and the scenario override none.
    assert!(r.effort_limits.is_empty() && r.velocity_limits.is_empty(), "{robot}");
    for (engine, feet, tag) in [
        (Engine::Exact, FeetModel::Welded, "exact, welded"),
        (Engine::Rapier, FeetModel::Welded, "rapier, welded"),
        (Engine::Rapier, FeetModel::Contact, "rapier, contact feet"),
    ] {
        let mut c = c.clone();
        c.simulation.engine = engine;
        c.feet.model = feet;
        let name = format!("{robot} ({tag})");
        let s = run_case(&c, &format!("robots_{robot}_{}", tag.replace([',', ' '], "_")));
        assert_criteria(&name, &s);
    }
}

#[test]
fn g1_wipes_on_both_plants_and_on_contact_feet() {
    three_plants("g1_wipe.toml", "g1", 29);
}

#[test]
fn talos_wipes_on_both_plants_and_on_contact_feet() {
    three_plants("talos_wipe.toml", "talos", 32);
}
