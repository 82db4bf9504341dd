//! The breaking points of the shipped gains quoted in docs/perturbations.md ("Breaking points"): for each
//! perturbation, the 12 s scenario just inside the bracket passes every Fig. 2 criterion and the
//! one just outside fails, with the quoted values. Two runs per bracket, not a sweep: the sweeps
//! that found them are the commands of that page.

use std::path::{Path, PathBuf};

use sandbox::config::{load_config, parse_set_arg};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunError, RunOptions};

fn run_with(name: &str, set: &str) -> Result<RunSummary, RunError> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml");
    let sets = [set, "output.frames=false"].map(|s| parse_set_arg(s).unwrap());
    let config = load_config(&path, &sets).unwrap();
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("breaking_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = RunOptions { out_dir: dir, render_frames: false, progress: false, write_csv: false, write_plot: false };
    run(&config, &opts, None)
}

/// The four Fig. 2 criteria of `sandbox sweep`'s robustness table.
fn passes(s: &RunSummary) -> bool {
    s.final_hand_position_error_mm < 1.0
        && s.final_hand_force_error_n < 0.05
        && s.final_com_error_mm < 1.0
        && s.max_joint_speed_last_second_rad_s < 1e-2
}

fn near(x: f64, want: f64, rel: f64) -> bool {
    (x - want).abs() <= rel * want.abs()
}

#[test]
fn shipped_gains_break_where_the_readme_says() {
    let cases = [
        ("mass_in", "perturbation.model.mass_scale=0.995"),
        ("mass_out", "perturbation.model.mass_scale=0.98"),
        ("noise_in", "perturbation.sensing.joint_angle_noise=1e-3"),
        ("noise_out", "perturbation.sensing.joint_angle_noise=3e-3"),
        ("delay_in", "perturbation.latency.sensor_steps=16"),
        ("delay_out", "perturbation.latency.sensor_steps=20"),
        ("friction_in", "perturbation.friction.coulomb=0.005"),
        ("friction_out", "perturbation.friction.coulomb=0.007"),
    ];
    // Two at a time (the machine's cores), in a fixed order of results.
    let results: Vec<Result<RunSummary, RunError>> = cases
        .chunks(2)
        .flat_map(|pair| {
            std::thread::scope(|s| {
                let handles: Vec<_> = pair.iter().map(|(n, set)| s.spawn(move || run_with(n, set))).collect();
                handles.into_iter().map(|h| h.join().unwrap()).collect::<Vec<_>>()
            })
        })
        .collect();
    let get = |i: usize| results[i].as_ref().unwrap_or_else(|e| panic!("{}: {e}", cases[i].1));

    // Model error: the CoM error is about 1 mm per % of mass error (gravity through K_pv).
    let (m_in, m_out) = (get(0), get(1));
    assert!(passes(m_in) && near(m_in.final_com_error_mm, 0.50, 0.05), "{}", m_in.final_com_error_mm);
    assert!(!passes(m_out) && near(m_out.final_com_error_mm, 2.0, 0.05), "{}", m_out.final_com_error_mm);
    // Joint-angle noise: the joint damper turns it into joint speed.
    let (n_in, n_out) = (get(2), get(3));
    assert!(
        passes(n_in) && near(n_in.max_joint_speed_last_second_rad_s, 5.6e-3, 0.05),
        "{}",
        n_in.max_joint_speed_last_second_rad_s
    );
    assert!(
        !passes(n_out) && near(n_out.max_joint_speed_last_second_rad_s, 0.014, 0.05),
        "{}",
        n_out.max_joint_speed_last_second_rad_s
    );
    // Sensor delay: fine up to 16 ms, 20 ms diverges (a joint limit) at 6.25 s.
    assert!(passes(get(4)));
    match &results[5] {
        Err(RunError::Diverged { t, .. }) => assert!(near(*t, 6.25, 0.02), "{t}"),
        other => panic!("20 ms of sensor delay should diverge: {other:?}"),
    }
    // Coulomb friction on every joint: the force error grows with it.
    let (f_in, f_out) = (get(6), get(7));
    assert!(passes(f_in) && near(f_in.final_hand_force_error_n, 0.042, 0.05), "{}", f_in.final_hand_force_error_n);
    assert!(!passes(f_out) && near(f_out.final_hand_force_error_n, 0.062, 0.05), "{}", f_out.final_hand_force_error_n);
}
