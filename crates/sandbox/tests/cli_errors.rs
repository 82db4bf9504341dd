//! Bad inputs through the real `sandbox` binary: every one exits non-zero before anything runs
//! and says what is wrong, where, and what is allowed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_sandbox");

/// A fresh folder under the target dir, unique per test and process.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "cli_errors_{name}_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shipped_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf")
}

/// A config file in `dir` whose URDF is the shipped one (unless the text sets its own).
fn write_config(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("bad.toml");
    let robot = if text.contains("[robot]") {
        String::new()
    } else {
        format!("[robot]\nurdf = {:?}\n\n", shipped_urdf().display().to_string())
    };
    std::fs::write(&path, format!("{robot}{text}")).unwrap();
    path
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).args(args).arg("--out").arg(dir.join("out")).current_dir(dir).output().unwrap()
}

/// Expect failure with `code`, every word in stderr, and no output folder (rejected before the
/// run).
fn expect(out: &Output, dir: &Path, code: i32, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "exit status; stderr:\n{stderr}");
    for w in words {
        assert!(stderr.contains(w), "stderr should contain `{w}`:\n{stderr}");
    }
    assert!(!dir.join("out").exists(), "nothing may be written for a rejected input");
}

fn config_case(name: &str, text: &str, words: &[&str]) {
    let dir = scratch(name);
    let cfg = write_config(&dir, text);
    let out = run(&dir, &["--config", cfg.to_str().unwrap()]);
    expect(&out, &dir, 1, words);
}

// The shipped-URDF header written by `write_config` takes 3 lines, so the user's text starts on
// line 4.

#[test]
fn toml_syntax_error_has_line_col_and_caret() {
    config_case("syntax", "[simulation]\ndt = = 0.001\n", &["bad.toml:5:", "TOML syntax error", "dt = = 0.001", "^"]);
}

#[test]
fn unknown_key_suggests_the_close_one() {
    config_case(
        "unknown_key",
        "[controller]\nk_pvv = [1.0, 2.0, 3.0]\n",
        &["bad.toml:5:1: unknown key `k_pvv` in [controller]; did you mean `k_pv`?", "^^^^^"],
    );
}

#[test]
fn unknown_key_lists_allowed_keys() {
    config_case(
        "allowed",
        "[simulation]\nbananas = 3\n",
        &["bad.toml:5:1: unknown key `bananas` in [simulation]", "`dt`", "`duration`"],
    );
}

#[test]
fn unknown_section() {
    config_case(
        "section",
        "[controler]\nk_d = 5.0\n",
        &["bad.toml:4:2: unknown section `controler`; did you mean `controller`?"],
    );
}

#[test]
fn negative_gain() {
    config_case(
        "neg_gain",
        "[controller]\nk_pv = [100.0, -3.0, 100.0]\n",
        &["bad.toml:5:16: controller.k_pv[1] = -3 is negative; gains must be ≥ 0"],
    );
}

#[test]
fn dt_out_of_range() {
    config_case("dt", "[simulation]\ndt = 0.5\n", &["bad.toml:5:6: simulation.dt = 0.5", "1e-5 ≤ dt ≤ 0.01"]);
}

#[test]
fn nan_is_not_finite() {
    config_case("nan", "[wall]\nstiffness = nan\n", &["bad.toml:5:13: wall.stiffness = NaN", "finite"]);
}

#[test]
fn wrong_type() {
    config_case(
        "type",
        "[simulation]\nsubsteps = \"many\"\n",
        &["bad.toml:5:12: simulation.substeps: invalid type: string \"many\""],
    );
}

#[test]
fn wrong_array_length() {
    config_case(
        "length",
        "[render.camera]\neye = [0.5, 0.5]\n",
        &["bad.toml:5:7: render.camera.eye: invalid length 2"],
    );
}

#[test]
fn force_axes_must_be_a_selection() {
    config_case(
        "axes",
        "[controller.right_hand]\nforce_axes = [2, 0, 0]\n",
        &[
            "controller.right_hand.force_axes[0] = 2",
            "0 (motion-controlled axis) or 1 (force-controlled axis)",
            "bad.toml:5:15",
        ],
    );
}

#[test]
fn msaa_and_substeps_ranges() {
    config_case("msaa", "[render]\nmsaa = 2\n", &["bad.toml:5:8: render.msaa = 2", "1 or 4"]);
    config_case("substeps", "[simulation]\nsubsteps = 100\n", &["simulation.substeps = 100", "1 ..= 64"]);
}

#[test]
fn contact_sheet_time_outside_the_run() {
    config_case(
        "sheet",
        "[simulation]\nduration = 6.0\n[render]\ncontact_sheet_times = [0.0, 3.0, 7.5]\n",
        &["render.contact_sheet_times[2] = 7.5", "0 ..= 6 s (simulation.duration)"],
    );
}

#[test]
fn unknown_wall_model() {
    config_case(
        "model",
        "[wall]\nmodel = \"sprng\"\n",
        &["bad.toml:5:9: wall.model = \"sprng\" is not allowed; did you mean `spring`?", "`rapier-contact`"],
    );
}

#[test]
fn missing_config_file() {
    let dir = scratch("missing_cfg");
    let out = run(&dir, &["--config", "nope.toml"]);
    expect(&out, &dir, 1, &["cannot read config file nope.toml"]);
}

#[test]
fn missing_urdf_file() {
    config_case(
        "no_urdf",
        "[robot]\nurdf = \"missing.urdf\"\n",
        &["bad.toml:2:8: robot.urdf = ", "missing.urdf", "does not exist"],
    );
}

#[test]
fn urdf_with_negative_mass() {
    let dir = scratch("neg_mass");
    let urdf = std::fs::read_to_string(shipped_urdf()).unwrap();
    let needle = "<link name=\"RLEG1\">";
    let at = urdf.find(needle).expect("RLEG1 link in the shipped URDF");
    let mass_at = at + urdf[at..].find("<mass value=\"").unwrap() + "<mass value=\"".len();
    let bad = format!("{}-{}", &urdf[..mass_at], &urdf[mass_at..]);
    std::fs::write(dir.join("neg.urdf"), bad).unwrap();
    config_case_in(
        &dir,
        "[robot]\nurdf = \"neg.urdf\"\n",
        &["robot model: the URDF cannot be loaded", "neg.urdf", "link `RLEG1` has negative mass", ">= 0"],
    );
}

#[test]
fn urdf_without_the_profiles_frames() {
    let dir = scratch("one_link");
    std::fs::write(
        dir.join("one.urdf"),
        r#"<robot name="blob"><link name="ROOT"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"#,
    )
    .unwrap();
    config_case_in(
        &dir,
        "[robot]\nurdf = \"one.urdf\"\n",
        &["robot.profile: ", "assets/robots/hoap2/robot.toml: posture.LARM1 = 1.745329", "names no joint of the URDF"],
    );
}

#[test]
fn posture_outside_joint_limits() {
    config_case(
        "limits",
        "[robot.initial_posture]\nRLEG4 = 3.0\n",
        &[
            "bad.toml:5:9: robot.initial_posture.RLEG4 = 3 is outside the limits of joint RLEG4",
            "allowed: 0 ..= 2.251475 rad",
        ],
    );
}

#[test]
fn unknown_task_frame() {
    config_case(
        "frame",
        "[task.right_hand]\nframe = \"RARMEF\"\n",
        &["task.right_hand.frame = \"RARMEF\" is not a frame", "did you mean \"RARMEE\"?"],
    );
}

#[test]
fn task_timeline_with_a_gap() {
    config_case(
        "task_gap",
        "[task.com]\ny = [{ start = 0.0, end = 5.0, to = 0.02 }, { start = 6.0, end = 10.0, to = 0.0 }]\n",
        &["bad.toml:5:45: task.com.y[1]", "previous segment ends at 5.0 s (gap between segments)"],
    );
}

fn config_case_in(dir: &Path, text: &str, words: &[&str]) {
    let cfg = write_config(dir, text);
    let out = run(dir, &["--config", cfg.to_str().unwrap()]);
    expect(&out, dir, 1, words);
}

#[test]
fn unknown_flag_is_a_usage_error() {
    let dir = scratch("flag");
    let out = run(&dir, &["--bogus"]);
    expect(&out, &dir, 2, &["unexpected argument '--bogus'", "Usage: sandbox"]);
}

#[test]
fn set_without_equals() {
    let dir = scratch("set_syntax");
    let out = run(&dir, &["--set", "controller.k_d"]);
    expect(&out, &dir, 2, &["bad --set argument `controller.k_d`", "expected `key.path=value`"]);
    let out = run(&dir, &["--set", "controller.k_pv[1]=3"]);
    expect(&out, &dir, 2, &["array elements cannot be set one by one", "controller.k_pv=[100, 50, 100]"]);
}

#[test]
fn set_unknown_key_names_the_argument() {
    let dir = scratch("set_key");
    let out = run(&dir, &["--set", "controller.k_pvv=1"]);
    expect(
        &out,
        &dir,
        1,
        &["in `--set controller.k_pvv=1`: unknown key `k_pvv` in [controller]; did you mean `k_pv`?"],
    );
}

#[test]
fn set_out_of_range_and_unparsable() {
    let dir = scratch("set_value");
    let out = run(&dir, &["--set", "simulation.dt=-1"]);
    expect(&out, &dir, 1, &["in `--set simulation.dt=-1`: simulation.dt = -1", "1e-5 ≤ dt ≤ 0.01"]);
    // A value that is not TOML is a malformed argument, like a missing `=`: status 2.
    let out = run(&dir, &["--set", "controller.k_pv=[1,"]);
    expect(&out, &dir, 2, &["bad --set argument `controller.k_pv=[1,`", "is not a TOML value"]);
    let out = run(&dir, &["--set", "simulation.substeps=2.5"]);
    expect(
        &out,
        &dir,
        1,
        &["--set simulation.substeps=2.5", "simulation.substeps: invalid type: floating point `2.5`"],
    );
}

#[test]
fn frames_needs_watch() {
    let dir = scratch("frames");
    let out = run(&dir, &["--frames"]);
    expect(&out, &dir, 2, &["--watch"]);
}

#[test]
fn sweep_argument_errors() {
    let dir = scratch("sweep");
    let out = run(&dir, &["sweep"]);
    expect(&out, &dir, 2, &["--vary"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_d=1,,2"]);
    expect(&out, &dir, 2, &["bad --vary argument `controller.k_d=1,,2`", "empty value"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_d=1,-2"]);
    expect(&out, &dir, 1, &["in `--vary controller.k_d=-2`: controller.k_d = -2 is negative; gains must be ≥ 0"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_dd=1,2"]);
    expect(&out, &dir, 1, &["unknown key `k_dd` in [controller]; did you mean `k_d`?"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_d=1,2", "--vary", "controller.k_d=3"]);
    expect(&out, &dir, 1, &["--vary controller.k_d: the key is varied twice"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_d=1,2", "--metric", "rms_force"]);
    expect(&out, &dir, 1, &["--metric rms_force: not a summary metric", "rms_hand_force_error_n"]);
    let out = run(&dir, &["sweep", "--vary", "controller.k_d=1,2", "--jobs", "0"]);
    expect(&out, &dir, 2, &["--jobs"]);
}

/// `--watch` through the binary: a bad edit prints the error with line and column and the loop
/// keeps watching; the next good edit is picked up and run with the new content.
#[test]
fn watch_survives_a_bad_edit_and_picks_up_the_fix() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    use std::sync::mpsc;
    use std::time::{Duration, Instant};

    let dir = scratch("watch");
    let cfg = write_config(&dir, "[controller]\nk_d = 3.0\n\n[simulation]\nduration = 0.05\n");
    let mut child = Command::new(BIN)
        .args(["--watch", "--watch-max-runs", "3", "--watch-poll-ms", "50", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("out"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Progress comes on stdout, the errors of a load or a run on stderr: each line is marked
    // with its stream.
    let (tx, rx) = mpsc::channel::<String>();
    let stdout = child.stdout.take().unwrap();
    let stderr = child.stderr.take().unwrap();
    for (stream, reader) in [("out", Box::new(stdout) as Box<dyn std::io::Read + Send>), ("err", Box::new(stderr))] {
        let tx = tx.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(reader).lines().map_while(Result::ok) {
                if tx.send(format!("{stream}: {line}")).is_err() {
                    break;
                }
            }
        });
    }
    let mut seen = Vec::new();
    // A run of the real scenario over 0.05 s takes well under a minute even unoptimised.
    let mut wait_for = |needle: &str| {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            if let Some(hit) = seen.iter().find(|l: &&String| l.contains(needle)) {
                return hit.clone();
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match rx.recv_timeout(left) {
                Ok(line) => seen.push(line),
                Err(_) => panic!("no `{needle}` in the watch output:\n{}", seen.join("\n")),
            }
        }
    };
    wait_for("[watch] run 1: started");
    wait_for("[watch] waiting for the next save");
    std::fs::write(&cfg, std::fs::read_to_string(&cfg).unwrap().replace("k_d = 3.0", "k_d = = 3.0")).unwrap();
    let error = wait_for("[watch] load 2: error:");
    assert!(error.starts_with("err: "), "a load error goes to stderr: {error}");
    // The header written by `write_config` is 3 lines, then `[controller]`: `k_d` is line 5.
    assert!(error.contains("bad.toml:5:"), "line and column of the bad edit: {error}");
    wait_for("k_d = = 3.0");
    std::thread::sleep(Duration::from_millis(200));
    std::fs::write(&cfg, std::fs::read_to_string(&cfg).unwrap().replace("k_d = = 3.0", "k_d = 7.0")).unwrap();
    wait_for("[watch] run 3: started");
    wait_for("[watch] stopping after 3 loads");
    let status = child.wait().unwrap();
    assert!(status.success(), "watch exits cleanly after --watch-max-runs");
    let used = std::fs::read_to_string(dir.join("out/config_used.toml")).unwrap();
    assert!(used.contains("k_d = 7.0"), "the fixed config was the one run:\n{used}");
}
