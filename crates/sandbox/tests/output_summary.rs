//! Summary statistics on synthetic runs whose answers are known by construction.

use crate::output_common::{realistic, Frame};
use sandbox::output::{Channels, Recorder, RunSummary};

/// `exp(-((t - c)/w)^2)`: 1 at `t = c`, below 1e-300 more than 27 widths away.
fn bump(t: f64, c: f64, w: f64) -> f64 {
    (-((t - c) / w).powi(2)).exp()
}

/// Unit conversions (m → mm) and sums of a few terms round at ~1e-16 relative; 1e-9 in the
/// reported units is far above that and far below any tested difference.
const TOL: f64 = 1e-9;

fn assert_close(what: &str, got: f64, want: f64) {
    assert!((got - want).abs() <= TOL * want.abs().max(1.0), "{what}: got {got}, want {want}");
}

/// 3 s at 1 ms (3001 samples, t = 0 … 3 s) with peaks and finals placed by hand.
fn known_run() -> RunSummary {
    let dt = 1e-3;
    let mut rec = Recorder::new(Channels::shipped(), None, 7).unwrap();
    let mut f = Frame::new(20);
    for k in 0..=3000usize {
        let t = k as f64 * dt;
        f.t = t;
        f.hand = [0.2, -0.1, 0.05];
        // Error (0.3, -0.4, 0) mm plus a 4 mm x bump at 0.7 s: peak (4.3, -0.4, 0) mm.
        let e = [3e-4 + 4e-3 * bump(t, 0.7, 0.05), -4e-4, 0.0];
        f.hand_des = [f.hand[0] + e[0], f.hand[1] + e[1], f.hand[2] + e[2]];
        // Force error 0.25 N minus a 2 N dip at 1.2 s: peak |err| 1.75 N, final 0.25 N.
        let ef = 0.25 - 2.0 * bump(t, 1.2, 0.05);
        f.push_des = [5.0, 0.0, 0.0];
        f.push = [5.0 - ef, 0.3, 0.0]; // y is not the force axis: ignored by the error.
                                       // CoM error (0.2, 6·bump(2 s), 0) mm.
        f.com = [0.01, 0.02, -0.02];
        let ec = [2e-4, 6e-3 * bump(t, 2.0, 0.1), 0.0];
        f.com_des = [f.com[0] + ec[0], f.com[1] + ec[1], f.com[2] + ec[2]];
        f.lc = [0.01 * bump(t, 1.5, 0.1), 0.0, 0.003];
        f.left_err = [0.0, 1.2e-3, 0.0];
        for j in 0..20 {
            // Background |dq| ≤ 0.1 rad/s everywhere.
            f.dq[j] = 0.1 * (2.0 * std::f64::consts::PI * t + j as f64).sin();
            f.tau[j] = 1.0;
        }
        match k {
            1500 => f.dq[3] = -5.0,  // overall peak, outside the last second
            1999 => f.dq[13] = 0.95, // 1 ms before the window: excluded
            2000 => f.dq[12] = -0.9, // exactly at t_last − 1 s: included
            2500 => f.dq[7] = 0.8,   // inside, smaller
            777 => f.tau[5] = -12.5,
            _ => {}
        }
        f.foot_r = [0.0, 0.0, 40.0, 0.0, 0.0, 0.0];
        f.foot_l = [0.0, 0.0, 35.0 - 10.0 * bump(t, 2.5, 0.1), 0.0, 0.0, 0.0];
        f.drift = 2e-4 * t / 3.0 + if k == 300 { 5e-4 } else { 0.0 };
        f.violations = if (100..110).contains(&k) { 2 } else { 0 };
        rec.push(&f.sample()).unwrap();
    }
    rec.finish(1.5).unwrap().summary
}

#[test]
fn finals_and_peaks_match_the_construction() {
    let s = known_run();
    assert_eq!(s.steps, 3001);
    assert_close("sim_time_s", s.sim_time_s, 3.0);
    assert_close("wall_time_s", s.wall_time_s, 1.5);
    assert_close("real_time_factor", s.real_time_factor, 2.0);

    assert_close("final hand", s.final_hand_position_error_mm, 0.5);
    let [x, y, z] = s.final_hand_position_error_xyz_mm;
    assert_close("final hand x", x, 0.3);
    assert_close("final hand y", y, -0.4);
    assert_close("final hand z", z, 0.0);
    assert_close("final force", s.final_hand_force_error_n, 0.25);
    assert_close("final com", s.final_com_error_mm, 0.2);
    assert_close("final lc", s.final_angular_momentum, 0.003);
    assert_close("final lc z", s.final_angular_momentum_xyz[2], 0.003);
    assert_close("final left hand", s.final_left_hand_position_error_mm, 1.2);

    assert_close("peak hand", s.peak_hand_position_error_mm, (4.3f64 * 4.3 + 0.4 * 0.4).sqrt());
    assert_close("peak hand t", s.peak_hand_position_error_t_s, 0.7);
    assert_close("peak force", s.peak_hand_force_error_n, 1.75);
    assert_close("peak force t", s.peak_hand_force_error_t_s, 1.2);
    assert_close("peak com", s.peak_com_error_mm, (0.04f64 + 36.0).sqrt());
    assert_close("peak com t", s.peak_com_error_t_s, 2.0);
    assert_close("peak lc", s.peak_angular_momentum, (1e-4f64 + 9e-6).sqrt());
    assert_close("peak speed", s.peak_joint_speed_rad_s, 5.0);
    assert_close("peak torque", s.peak_joint_torque_nm, 12.5);

    assert_close("last-second speed", s.max_joint_speed_last_second_rad_s, 0.9);
    assert_eq!(s.max_joint_speed_last_second_joint, "RARM1");

    assert_close("foot drift", s.max_foot_drift_mm, 0.5 + 0.2 * 0.3 / 3.0);
    assert_close("min normal force", s.min_foot_normal_force_n, 25.0);
    assert_eq!(s.joint_limit_violations, 20);
    assert_eq!(s.non_finite_steps, 0);
    assert_eq!(s.first_non_finite_t_s, None);
}

#[test]
fn last_second_window_follows_the_end_of_the_run() {
    // One joint at 2 rad/s at t = 0.5 s, everything else still: the maximum over the last
    // second is 2 while the run ends before 1.5 s and 0 once it ends after.
    for (end_k, want) in [(1500usize, 2.0), (1501, 0.0)] {
        let mut rec = Recorder::new(Channels::shipped(), None, 1).unwrap();
        let mut f = Frame::new(20);
        for k in 0..=end_k {
            f.t = k as f64 * 1e-3;
            f.dq[9] = if k == 500 { 2.0 } else { 0.0 };
            rec.push(&f.sample()).unwrap();
        }
        let s = rec.finish(1.0).unwrap().summary;
        assert_close("window max", s.max_joint_speed_last_second_rad_s, want);
        if want > 0.0 {
            assert_eq!(s.max_joint_speed_last_second_joint, "LLEG4");
        }
    }
}

#[test]
fn rms_of_constant_and_alternating_errors() {
    let mut rec = Recorder::new(Channels::shipped(), None, 1).unwrap();
    let mut f = Frame::new(20);
    for k in 0..1000usize {
        f.t = k as f64 * 1e-3;
        // |hand err| = 3 mm always; force err ±2 N alternating; CoM err 0 then 4 mm (half).
        f.hand_des = [f.hand[0], f.hand[1] + 3e-3, f.hand[2]];
        let ef = if k % 2 == 0 { 2.0 } else { -2.0 };
        f.push_des = [5.0, 0.0, 0.0];
        f.push = [5.0 - ef, 0.0, 0.0];
        f.com_des = [0.0, 0.0, if k >= 500 { 4e-3 } else { 0.0 }];
        rec.push(&f.sample()).unwrap();
    }
    let s = rec.finish(0.0).unwrap().summary;
    assert_close("rms hand", s.rms_hand_position_error_mm, 3.0);
    assert_close("rms force", s.rms_hand_force_error_n, 2.0);
    assert_close("rms com", s.rms_com_error_mm, 8f64.sqrt());
    // The last sample (k = 999) is odd: force error −2 N.
    assert_close("final force", s.final_hand_force_error_n, 2.0);
    assert!(s.real_time_factor.is_nan(), "no wall time: factor undefined");
}

#[test]
fn non_finite_samples_are_counted_not_spread() {
    let mut rec = Recorder::new(Channels::shipped(), None, 1).unwrap();
    let mut f = Frame::new(20);
    for k in 0..100usize {
        f.t = k as f64 * 1e-3;
        f.hand_des = [if k == 40 { f64::NAN } else { 1e-3 }, 0.0, 0.0];
        f.tau[2] = if k == 60 { f64::INFINITY } else { 0.5 };
        rec.push(&f.sample()).unwrap();
    }
    let s = rec.finish(1.0).unwrap().summary;
    assert_eq!(s.non_finite_steps, 2);
    assert_eq!(s.first_non_finite_t_s, Some(40.0 * 1e-3));
    assert_close("peak hand ignores NaN", s.peak_hand_position_error_mm, 1.0);
    assert_close("rms over finite steps", s.rms_hand_position_error_mm, 1.0);
    assert_close("peak torque ignores inf", s.peak_joint_torque_nm, 0.5);
    assert!(s.print_table(None).contains("first non-finite value at t = 0.0400 s"));
}

#[test]
fn summary_json_round_trips_including_nan() {
    let mut rec = Recorder::new(Channels::shipped(), None, 1).unwrap();
    let mut f = Frame::new(20);
    for k in 0..3000 {
        realistic(&mut f, k, 1e-3);
        rec.push(&f.sample()).unwrap();
    }
    // Zero wall time: real_time_factor is NaN and must come back as NaN, not fail.
    let s = rec.finish(0.0).unwrap().summary;
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("output_summary_roundtrip.json");
    s.write_summary_json(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    for key in [
        "\"final_hand_position_error_mm\"",
        "\"final_hand_force_error_n\"",
        "\"final_com_error_mm\"",
        "\"final_angular_momentum\"",
        "\"max_joint_speed_last_second_rad_s\"",
        "\"peak_hand_position_error_mm\"",
        "\"peak_hand_force_error_n\"",
        "\"peak_com_error_mm\"",
        "\"max_foot_drift_mm\"",
        "\"joint_limit_violations\"",
        "\"wall_time_s\"",
        "\"sim_time_s\"",
        "\"steps\"",
        "\"real_time_factor\": null",
    ] {
        assert!(text.contains(key), "summary.json lacks {key}:\n{text}");
    }
    let back = RunSummary::read_summary_json(&path).unwrap();
    assert!(back.real_time_factor.is_nan());
    let mut a = s.clone();
    let mut b = back;
    a.real_time_factor = 0.0;
    b.real_time_factor = 0.0;
    assert_eq!(a, b, "every other field must survive the round trip bit for bit");

    let bad = dir.join("output_summary_bad.json");
    std::fs::write(&bad, "{\"steps\": 3}").unwrap();
    let err = RunSummary::read_summary_json(&bad).unwrap_err().to_string();
    assert!(err.contains("output_summary_bad.json") && err.contains("not a run summary"), "{err}");
}

#[test]
fn table_compares_with_the_previous_run() {
    let s = known_run();
    let mut prev = s.clone();
    prev.final_hand_position_error_mm = 0.75;
    prev.peak_com_error_mm = 1.0;
    let table = s.print_table(Some(&prev));
    eprintln!("{table}");
    // One screen: a header, 23 metrics and the fastest-joint line.
    assert!(table.lines().count() <= 30, "{table}");
    let line = |label: &str| {
        table
            .lines()
            .find(|l| l.starts_with(label))
            .unwrap_or_else(|| panic!("no {label:?} row in\n{table}"))
            .to_string()
    };
    let hand = line("final hand pos err [mm]");
    assert!(hand.contains("0.5000") && hand.contains("0.7500"), "{hand}");
    assert!(hand.contains("-0.2500 (-33%)") && hand.ends_with("better"), "{hand}");
    let com = line("peak CoM err [mm]");
    assert!(com.ends_with("worse"), "{com}");
    let steps = line("steps");
    assert!(steps.ends_with("3001        3001                    ="), "{steps}");
    assert!(table.contains("fastest joint in last 1 s: RARM1"));
    let alone = s.print_table(None);
    assert!(!alone.contains("previous") && alone.contains("final CoM err [mm]"));
}

/// docs/outputs.md, "`summary.json`, key by key", has a row for every key a summary can hold.
#[test]
fn every_summary_key_is_documented() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/outputs.md")).unwrap();
    let section = page.split("## `summary.json`, key by key").nth(1).expect("the section exists");
    let section = section.split("\n## ").next().unwrap();
    let keys = sandbox::sweep::summary_fields().iter().copied().chain(["status", "error", "stopped_at_t_s"]);
    let missing: Vec<&str> = keys.filter(|k| !section.contains(&format!("| `{k}` |"))).collect();
    assert!(missing.is_empty(), "docs/outputs.md does not document these summary.json keys: {missing:?}");
}
