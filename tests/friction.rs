//! Friction between the hand and the wall (docs/friction.md): the stiction model of the spring
//! wall on both plants, Rapier's contact friction, and the controller's friction compensation,
//! each on the real closed loop. The numbers docs/friction.md quotes are checked here
//! (`cargo test -p sandbox --test workspace friction -- --nocapture` prints them).

use sandbox::config::{load_config, parse_set_arg, SandboxConfig};
use sandbox::output::RunSummary;
use sandbox::scenario::{run, RunOptions};
use std::path::{Path, PathBuf};

/// The shipped config with `sets` (`key=value`, as `--set`).
fn config(sets: &[&str]) -> SandboxConfig {
    let sets: Vec<_> = sets.iter().map(|s| parse_set_arg(s).unwrap()).collect();
    load_config(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"), &sets).unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("friction").join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A run without frames; with `csv`, its `timeseries.csv` (one row per step with
/// `output.log_every = 1` in `sets`).
fn run_case(name: &str, sets: &[&str], csv: bool) -> (RunSummary, Option<Table>) {
    let c = config(sets);
    let dir = out_dir(name);
    let opts =
        RunOptions { out_dir: dir.clone(), render_frames: false, progress: false, write_csv: csv, write_plot: false };
    let s = run(&c, &opts, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    (s, csv.then(|| Table::read(&dir.join("timeseries.csv"))))
}

/// A CSV log: column names and rows of numbers.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let names = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect()).collect();
        Table { names, rows }
    }

    fn col(&self, name: &str) -> Vec<f64> {
        let k = self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[k]).collect()
    }
}

/// The hand–wall contact of a log, one entry per row.
struct Contact {
    t: Vec<f64>,
    normal: Vec<f64>,
    friction: Vec<[f64; 2]>,
    slip: Vec<[f64; 2]>,
    sticking: Vec<bool>,
}

impl Contact {
    fn of(table: &Table) -> Contact {
        let pair = |a: &str, b: &str| table.col(a).into_iter().zip(table.col(b)).map(|(x, y)| [x, y]).collect();
        Contact {
            t: table.col("t_s"),
            normal: table.col("hand_force_x_n"),
            friction: pair("wall_friction_y_n", "wall_friction_z_n"),
            slip: pair("wall_slip_y_mm_s", "wall_slip_z_mm_s"),
            sticking: table.col("wall_sticking").into_iter().map(|s| s == 1.0).collect(),
        }
    }
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// The friction never leaves the Coulomb cone `|f_t| ≤ μ F_n` (to rounding), and never acts off
/// the wall.
fn assert_in_cone(name: &str, c: &Contact, mu: f64, slack: f64) {
    for k in 0..c.t.len() {
        let (ft, fn_) = (norm(c.friction[k]), c.normal[k].max(0.0));
        assert!(
            ft <= mu * fn_ * (1.0 + slack) + 1e-12,
            "{name}: t = {}: |f_t| = {ft} N > μ F_n = {} N",
            c.t[k],
            mu * fn_
        );
    }
}

/// Pressed with 3 N and held still (the stroke removed) while the CoM sways 20 mm sideways: on a
/// wall with μ = 0.3 the hand sticks once pressed, its friction never leaves the cone, and it
/// stays where it stuck within the stiction spring's give `μ F_n / k_t` (0.09 mm).
#[test]
fn a_pressed_hand_held_still_sticks_and_stays() {
    let (s, table) = run_case(
        "held",
        &[
            "wall.friction=0.3",
            "simulation.engine=\"exact\"",
            "output.log_every=1",
            "task.right_hand.position.z=[]",
            "task.right_hand.push_force.x=[{ start = 0.0, end = 1.0, to = 3.0 }]",
        ],
        true,
    );
    let table = table.unwrap();
    let c = Contact::of(&table);
    assert_in_cone("held", &c, 0.3, 1e-12);
    let (y, z) = (table.col("hand_y_m"), table.col("hand_z_m"));
    let start = c.t.iter().position(|&t| t >= 1.0).unwrap();
    let mut worst: f64 = 0.0;
    let mut peak_friction: f64 = 0.0;
    for k in start..c.t.len() {
        assert!(c.sticking[k], "held: slides at t = {} (|f_t| = {} N)", c.t[k], norm(c.friction[k]));
        assert_eq!(c.slip[k], [0.0, 0.0], "held: t = {}", c.t[k]);
        worst = worst.max((y[k] - y[start]).hypot(z[k] - z[start]));
        peak_friction = peak_friction.max(norm(c.friction[k]));
    }
    println!(
        "held: |f_t| up to {peak_friction:.3e} N, hand moved {:.3e} mm from where it stuck, slid {:.3e} mm in all",
        worst * 1e3,
        s.wall_slip_distance_mm
    );
    // The CoM's sway does load the hand, and the wall carries that load.
    assert!(peak_friction > 1e-3, "{peak_friction}");
    assert!(worst < 0.3 * 3.0 / 1e4, "moved {worst} m");
}

/// The shipped stroke on a wall with μ = 0.3, on both plants: while the hand slides, the wall
/// drags it with exactly `μ F_n` against the slip; the friction changes sign once, at the
/// reversal, with one stick phase there and no chatter; and the two plants agree on the friction
/// force over the whole run.
#[test]
fn the_stroke_drags_mu_fn_and_reverses_once_on_both_plants() {
    let sets = |engine: &'static str| ["wall.friction=0.3", engine, "output.log_every=1"];
    let (exact, te) = run_case("stroke_exact", &sets("simulation.engine=\"exact\""), true);
    let (rapier, tr) = run_case("stroke_rapier", &sets("simulation.engine=\"rapier\""), true);
    let (ce, cr) = (Contact::of(&te.unwrap()), Contact::of(&tr.unwrap()));
    for (name, c, s) in [("exact", &ce, &exact), ("rapier", &cr, &rapier)] {
        assert_in_cone(name, c, 0.3, 1e-12);
        // Sliding (faster than 1 mm/s): |f_t| = μ F_n, against the slip.
        let mut sliding = 0;
        for k in 0..c.t.len() {
            let v = c.slip[k];
            if c.sticking[k] || norm(v) < 1.0 {
                continue;
            }
            sliding += 1;
            let (f, cap) = (c.friction[k], 0.3 * c.normal[k]);
            assert!(
                (norm(f) - cap).abs() <= 1e-9 * cap,
                "{name}: t = {}: |f_t| = {} N, μ F_n = {cap} N",
                c.t[k],
                norm(f)
            );
            // Against the slip (the anchor moves along the spring's stretch plus the returned
            // force, so in the plane the two directions agree to the stretch's turn in one step).
            let cos = -(f[0] * v[0] + f[1] * v[1]) / (norm(f) * norm(v));
            assert!(cos > 0.999, "{name}: t = {}: friction {f:?} N against a slip {v:?} mm/s", c.t[k]);
        }
        assert!(sliding > 7000, "{name}: {sliding} sliding steps");
        // The sign of the friction along the stroke changes once (up: pulled down, down: pulled
        // up), from the start of the stroke to its end at 10 s.
        let signs: Vec<f64> = c.friction.iter().map(|f| f[1]).filter(|&f| f.abs() > 1e-9).map(f64::signum).collect();
        let changes = signs.windows(2).filter(|w| w[0] != w[1]).count();
        let flip = c.t[c.friction.iter().position(|f| f[1] > 1e-9).unwrap()];
        println!(
            "{name}: friction sign changes {changes} (at {flip:.3} s), stick/slip changes {}, stick steps {}, slip steps {}, \
             peak |f_t| {:.4} N, slid {:.2} mm",
            s.wall_stick_slip_transitions, s.wall_stick_steps, s.wall_slip_steps, s.peak_wall_friction_n, s.wall_slip_distance_mm
        );
        assert_eq!(changes, 1, "{name}: the friction chatters");
        assert!((5.0..6.5).contains(&flip), "{name}: the friction turns at {flip} s");
        assert!(s.wall_stick_slip_transitions <= 3, "{name}: {} stick/slip changes", s.wall_stick_slip_transitions);
        assert!((0.85..0.9).contains(&s.peak_wall_friction_n), "{name}: {}", s.peak_wall_friction_n);
    }
    let worst = ce.friction.iter().zip(&cr.friction).map(|(a, b)| norm([a[0] - b[0], a[1] - b[1]])).fold(0.0, f64::max);
    println!("exact vs rapier: largest friction difference {worst:.2e} N over the run");
    crate::docs_pages::check_marked_numbers("docs/friction.md", "friction", &[("cross_n".to_string(), worst)]);
    assert!(worst < 1e-3, "the plants disagree on the friction by {worst} N");
}

/// `wall.model = "rapier-contact"` with μ = 0.3: Rapier's own friction stays in the cone, opposes
/// the hand's sliding, and in the middle of the upward stroke drags with μ F_n like the spring
/// wall's.
#[test]
fn rapier_contact_friction_stays_in_the_cone() {
    let (s, t) =
        run_case("contact", &["wall.friction=0.3", "wall.model=\"rapier-contact\"", "output.log_every=1"], true);
    let c = Contact::of(&t.unwrap());
    assert_in_cone("rapier-contact", &c, 0.3, 1e-9);
    let mut ratio_min = f64::INFINITY;
    for k in 0..c.t.len() {
        if (2.0..4.0).contains(&c.t[k]) {
            // Moving up: dragged down with the whole cone.
            assert!(c.friction[k][1] < 0.0, "t = {}: {:?}", c.t[k], c.friction[k]);
            ratio_min = ratio_min.min(norm(c.friction[k]) / (0.3 * c.normal[k]));
        }
    }
    // Once pressed (after 1 s: F_n ≈ 0.17 N and growing), the friction turns once, at the reversal: no
    // chatter there (before, at a few mN, the solver's start settles the contact).
    let signs: Vec<(f64, f64)> = (0..c.t.len())
        .filter(|&k| c.t[k] > 1.0 && c.friction[k][1].abs() > 1e-9)
        .map(|k| (c.t[k], c.friction[k][1].signum()))
        .collect();
    let turns: Vec<f64> = signs.windows(2).filter(|w| w[0].1 != w[1].1).map(|w| w[1].0).collect();
    println!(
        "rapier-contact: |f_t| / (μ F_n) ≥ {ratio_min:.4} over 2–4 s; peak |f_t| {:.3} N, stick/slip changes {}, \
         friction turns after 1 s at {turns:?} s",
        s.peak_wall_friction_n, s.wall_stick_slip_transitions
    );
    assert!(ratio_min > 0.99, "{ratio_min}");
    assert!(turns.len() == 1 && (5.0..6.5).contains(&turns[0]), "the friction turns at {turns:?} s");
}

/// A frictionless wall is the paper's: with μ = 0 the stiction spring's settings change nothing,
/// bit for bit, and the friction columns are zero.
#[test]
fn a_frictionless_wall_is_bit_identical_whatever_the_stiction_settings() {
    let base = ["simulation.engine=\"exact\""];
    let (_, a) = run_case("mu0_a", &base, true);
    let mut other = base.to_vec();
    other.extend(["wall.friction_stiffness=123.0", "wall.friction_damping=0.5"]);
    let (_, b) = run_case("mu0_b", &other, true);
    let (a, b) = (a.unwrap(), b.unwrap());
    assert_eq!(a.rows.len(), b.rows.len());
    assert!(a.rows.iter().flatten().zip(b.rows.iter().flatten()).all(|(x, y)| x.to_bits() == y.to_bits()));
    let c = Contact::of(&a);
    assert!(c.friction.iter().all(|f| *f == [0.0, 0.0]) && c.sticking.iter().all(|s| !s));
    assert!(a.col("hand_force_y_n").iter().chain(&a.col("hand_force_z_n")).all(|&f| f.to_bits() == 0));
}

/// The metrics of one variant of the friction table, under the keys of docs/friction.md's
/// markers (`<!--friction:mu0.3_model_peak_z-->`).
const TABLE_METRICS: [(&str, &str); 10] = [
    ("peak_z", "peak_hand_position_error_xyz_mm[2]"),
    ("final_z", "final_hand_position_error_xyz_mm[2]"),
    ("force", "peak_hand_force_error_n"),
    ("com", "peak_com_error_mm"),
    ("tau", "peak_joint_torque_nm"),
    ("cop", "min_cop_margin_mm"),
    ("friction", "peak_wall_friction_n"),
    ("stripe", "wiped_stripe_mm"),
    ("stick", "wall_stick_steps"),
    ("dq", "max_joint_speed_last_second_rad_s"),
];

const FRICTIONS: [&str; 4] = ["0", "0.1", "0.3", "0.5"];
const MODES: [&str; 3] = ["off", "model", "measured"];

/// The sweep through the real binary, on the shipped plant (Rapier, spring wall): every
/// number of docs/friction.md's table, the verdicts, the compensation's effect at μ = 0.3, and
/// its figure (`UPDATE_DOCS=1` redraws docs/img/friction_sweep.png).
#[test]
fn the_friction_sweep_gives_the_documented_table_and_figure() {
    let dir = out_dir("sweep");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sandbox"))
        .args(["sweep", "--quiet", "--yes", "--jobs", "2"])
        .args(["--vary", "wall.friction=0,0.1,0.3,0.5"])
        .args(["--vary", "controller.right_hand.friction_compensation=off,model,measured"])
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("the sandbox binary runs");
    assert!(out.status.success(), "sweep failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap_or_else(|| panic!("sweep.csv has no {n}"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    let mut values: Vec<(String, f64)> = Vec::new();
    let mut peak_z = std::collections::BTreeMap::new();
    for r in &rows {
        assert_eq!(r[col("status")], "ok");
        let (mu, mode) = (r[col("wall.friction")], r[col("controller.right_hand.friction_compensation")]);
        assert!(FRICTIONS.contains(&mu) && MODES.contains(&mode), "{mu} {mode}");
        for (key, metric) in TABLE_METRICS {
            let v: f64 = r[col(metric)].parse().unwrap();
            values.push((format!("mu{mu}_{mode}_{key}"), if key == "final_z" { v.abs() } else { v }));
        }
        // The feasibility verdict: friction on the hand loads the feet, within their limits.
        assert_eq!(r[col("feasible")], "true", "{mu} {mode}");
        peak_z.insert((mu, mode), r[col("peak_hand_position_error_xyz_mm[2]")].parse::<f64>().unwrap());
    }
    crate::docs_pages::check_marked_numbers("docs/friction.md", "friction", &values);
    // Uncompensated, the stroke error grows with μ; compensated (either way), the μ = 0.3 peak is
    // within 2× the frictionless run's.
    let base = peak_z[&("0", "off")];
    let off: Vec<f64> = FRICTIONS.iter().map(|mu| peak_z[&(*mu, "off")]).collect();
    assert!(off.windows(2).all(|w| w[1] > w[0]), "{off:?}");
    assert!(peak_z[&("0.3", "off")] > 5.0 * base, "uncompensated: {} vs {base}", peak_z[&("0.3", "off")]);
    for mode in ["model", "measured"] {
        assert!(peak_z[&("0.3", mode)] < 2.0 * base, "{mode}: {} vs {base}", peak_z[&("0.3", mode)]);
    }
    println!(
        "μ = 0.3: peak stroke error off {:.4} mm, model {:.4} mm, measured {:.4} mm; frictionless {base:.4} mm",
        peak_z[&("0.3", "off")],
        peak_z[&("0.3", "model")],
        peak_z[&("0.3", "measured")]
    );
    // The figure: the peak stroke error against μ, one line per compensation.
    let series: Vec<(String, Vec<(f64, f64)>)> = MODES
        .iter()
        .map(|mode| {
            let pts = FRICTIONS.iter().map(|mu| (mu.parse().unwrap(), peak_z[&(*mu, *mode)])).collect();
            let hat = if *mode == "model" { " (μ̂ = 0.3)" } else { "" };
            (format!("friction_compensation = \"{mode}\"{hat}"), pts)
        })
        .collect();
    let fresh = dir.join("friction_sweep.png");
    sandbox::output::write_metric_lines_plot(
        &fresh,
        "wall.friction",
        "peak_hand_position_error_z_mm",
        &series,
        Some(("2 × the frictionless run", 2.0 * base)),
    )
    .unwrap();
    let committed = crate::docs_pages::root().join("docs/img/friction_sweep.png");
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::copy(&fresh, &committed).unwrap();
    }
    assert!(
        std::fs::read(&fresh).unwrap() == std::fs::read(&committed).unwrap_or_default(),
        "docs/img/friction_sweep.png is not the sweep's figure: UPDATE_DOCS=1 cargo test -p sandbox --test workspace friction"
    );
}

/// Every marker of docs/friction.md names a number a test of this file measures.
#[test]
fn every_number_docs_friction_marks_is_measured() {
    let mut known = vec!["cross_n".to_string()];
    for mu in FRICTIONS {
        for mode in MODES {
            for (key, _) in TABLE_METRICS {
                known.push(format!("mu{mu}_{mode}_{key}"));
            }
        }
    }
    let markers = crate::docs_pages::marked_numbers("docs/friction.md", "friction");
    assert!(markers.len() >= known.len(), "docs/friction.md marks {} numbers", markers.len());
    for (key, _) in markers {
        assert!(known.contains(&key), "docs/friction.md marks <!--friction:{key}-->, which no test measures");
    }
}

/// FNV-1a, 64 bit: a fingerprint of a file's bytes (no hashing crate needed).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// μ = 0 is today's run, bit for bit: the shipped run's `timeseries.csv` on both plants, without
/// the columns friction added (`wall_*`), has the fingerprint of the CSV that commit 484035a
/// (before friction) writes for the same config (its FNV-1a of the whole file without `t_s`, 1202 lines; the
/// optimised test profile and the release build write the same bytes). `bench/same_outputs.sh`
/// compares every file of the run; this keeps the physics pinned in the test suite.
#[test]
fn a_frictionless_wall_is_the_run_before_friction_existed() {
    for (engine, fingerprint) in [("rapier", 0xeb26_6de7_34ce_7ce4_u64), ("exact", 0x607b_9bdb_a471_5f46)] {
        let set = format!("simulation.engine=\"{engine}\"");
        let dir = out_dir(&format!("before_{engine}"));
        let c = config(&[&set]);
        let opts = RunOptions {
            out_dir: dir.clone(),
            render_frames: false,
            progress: false,
            write_csv: true,
            write_plot: false,
        };
        run(&c, &opts, None).unwrap();
        let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        // The time column is left out too: since the same day it is written as the step count
        // times dt, without the float noise the accumulated clock of 484035a carried
        // (`output_times` tests that column).
        let keep: Vec<bool> = header.iter().map(|n| !n.starts_with("wall_") && *n != "t_s").collect();
        assert_eq!(keep.iter().filter(|k| !**k).count(), 6, "{engine}: the friction columns and t_s");
        let mut old = String::with_capacity(text.len());
        for line in text.lines() {
            let fields: Vec<&str> = line.split(',').zip(&keep).filter(|(_, k)| **k).map(|(f, _)| f).collect();
            old.push_str(&fields.join(","));
            old.push('\n');
        }
        assert_eq!(old.lines().count(), 1202, "{engine}");
        assert_eq!(
            fnv1a(old.as_bytes()),
            fingerprint,
            "{engine}: {:#x}: the frictionless run is no longer the one before friction",
            fnv1a(old.as_bytes())
        );
    }
}
