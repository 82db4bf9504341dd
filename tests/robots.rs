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
    let mut quoted: Vec<(String, f64)> = Vec::new();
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
        let plant = tag.split(',').next().unwrap_or(tag).to_string();
        let plant = if feet == FeetModel::Contact { "contact".to_string() } else { plant };
        for (metric, value) in [
            ("hand_mm", s.final_hand_position_error_mm),
            ("force_n", s.final_hand_force_error_n),
            ("com_mm", s.final_com_error_mm),
            ("dq", s.max_joint_speed_last_second_rad_s),
            ("cop_mm", s.min_cop_margin_mm.unwrap_or(f64::NAN)),
            ("tau_ratio", s.peak_torque_ratio.unwrap_or(f64::NAN)),
        ] {
            quoted.push((format!("{robot}_{plant}_{metric}"), value));
        }
    }
    check_robots_page(&quoted);
}

fn robots_page_markers() -> Vec<(String, String)> {
    crate::docs_pages::marked_numbers("docs/robots.md", "robots")
}

/// Every marked number of `values` is in docs/robots.md and equal to the measured value within
/// the precision it is printed with.
fn check_robots_page(values: &[(String, f64)]) {
    crate::docs_pages::check_marked_numbers("docs/robots.md", "robots", values);
}

/// Every marker of docs/robots.md names a number a test of this file measures.
#[test]
fn every_number_the_robots_page_marks_is_measured() {
    let mut known: Vec<String> = Vec::new();
    for robot in ["g1", "talos"] {
        for plant in ["exact", "rapier", "contact"] {
            for metric in ["hand_mm", "force_n", "com_mm", "dq", "cop_mm", "tau_ratio"] {
                known.push(format!("{robot}_{plant}_{metric}"));
            }
        }
        for axes in ["position", "pose"] {
            for metric in ["rot_mrad", "yz_mm", "force_n", "tau_nm"] {
                known.push(format!("{robot}_{axes}_{metric}"));
            }
        }
    }
    let markers = robots_page_markers();
    assert!(markers.len() >= known.len(), "docs/robots.md marks {} numbers", markers.len());
    for (key, _) in markers {
        assert!(known.contains(&key), "docs/robots.md marks <!--robots:{key}-->, which no test measures");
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

/// What holding the palm's orientation (`task.right_hand.axes = "pose"`, 6 hand rows) costs and
/// gains against the paper's 3 position rows, on both 7-joint-arm robots (exact plant, the
/// scenario otherwise as shipped): peak orientation drift of the wiping hand from its t = 0
/// orientation, peak hand position and force errors, peak joint torque. docs/robots.md quotes
/// the printed table.
#[test]
fn holding_the_palm_orientation_on_g1_and_talos() {
    use nalgebra::Vector3;
    use rns_control::controller::MeasuredState;
    let mut quoted: Vec<(String, f64)> = Vec::new();
    for (file, robot) in [("g1_wipe.toml", "G1"), ("talos_wipe.toml", "Talos")] {
        let mut rows = Vec::new();
        for axes in ["position", "pose"] {
            let mut c = scenario(file);
            c.simulation.engine = Engine::Exact;
            c.task.right_hand.axes =
                if axes == "pose" { rns_control::task::HandAxes::Pose } else { rns_control::task::HandAxes::Position };
            let mut s = sandbox::scenario::setup(&c).unwrap();
            let steps = (c.simulation.duration / c.simulation.dt).round() as usize;
            let (mut rot, mut pos, mut force, mut tau) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
            for step in 0..=steps {
                let t = step as f64 * c.simulation.dt;
                s.plant.state(&mut s.q, &mut s.v);
                let push = s.plant.hand_push_force();
                let measured = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [push, Vector3::zeros()] };
                let r = s.controller.step(&s.model, &mut s.data, t, &measured).unwrap();
                rot = rot.max(r.hand_orientation_error[0].norm());
                // The motion axes y, z only: x is the force axis (the wall's penetration).
                pos = pos.max(r.hand_position_error[0].fixed_rows::<2>(1).norm());
                force = force.max((r.hand_push_force_desired[0].x - r.hand_push_force[0].x).abs());
                tau = tau.max(r.tau_ref.amax());
                let tau_ref = r.tau_ref.clone();
                if step < steps {
                    s.plant.step(&tau_ref).unwrap();
                }
            }
            println!(
                "{robot} {axes:>8}: peak hand rotation {:.3} mrad, peak hand y-z error {:.3} mm, peak force error {:.4} N, \
                 peak |tau| {:.2} N m",
                rot * 1e3,
                pos * 1e3,
                force,
                tau
            );
            rows.push((rot, pos, force, tau));
            let r = robot.to_lowercase();
            quoted.extend([
                (format!("{r}_{axes}_rot_mrad"), rot * 1e3),
                (format!("{r}_{axes}_yz_mm"), pos * 1e3),
                (format!("{r}_{axes}_force_n"), force),
                (format!("{r}_{axes}_tau_nm"), tau),
            ]);
        }
        let (free, held) = (rows[0], rows[1]);
        // The gain: the palm stays put (it turns by tens of mrad with 3 rows).
        assert!(held.0 < 5e-3 && free.0 > 10.0 * held.0, "{robot}: {:.3e} vs {:.3e} rad", free.0, held.0);
        // The cost: the position and force tasks are no worse, the torques barely higher.
        assert!(held.1 < 1.5 * free.1 + 1e-5 && held.2 < 1.5 * free.2, "{robot}");
        assert!(held.3 < 1.1 * free.3, "{robot}: {} vs {} N m", held.3, free.3);
    }
    check_robots_page(&quoted);
}
