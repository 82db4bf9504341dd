//! CSV: header, decimation, values, determinism, validity after `flush`, input errors.

use std::path::PathBuf;

use crate::output_common::{realistic, Frame};
use sandbox::output::{Channels, Recorder};

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("output_csv");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Header fields and rows of numbers; panics on a ragged or non-numeric row.
fn parse(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    assert!(text.ends_with('\n'), "file must end on a complete row");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let row: Vec<f64> = l.split(',').map(|v| v.parse::<f64>().unwrap()).collect();
            assert_eq!(row.len(), header.len(), "ragged row {l}");
            row
        })
        .collect();
    (header, rows)
}

fn run(path: &std::path::Path, steps: usize, log_every: usize) -> Recorder {
    let mut rec = Recorder::new(Channels::shipped(), Some(path), log_every).unwrap();
    let mut f = Frame::new(20);
    for k in 0..steps {
        realistic(&mut f, k, 1e-3);
        rec.push(&f.sample()).unwrap();
    }
    rec
}

#[test]
fn header_names_units_in_the_documented_order() {
    let path = tmp("header.csv");
    let rec = run(&path, 1, 1);
    let header = rec.csv_header();
    assert_eq!(
        header[..8],
        [
            "t_s",
            "hand_err_x_mm",
            "hand_err_y_mm",
            "hand_err_z_mm",
            "hand_force_err_n",
            "com_err_x_mm",
            "com_err_y_mm",
            "com_err_z_mm"
        ]
    );
    assert_eq!(header[8..11], ["lc_x_kgm2s", "lc_y_kgm2s", "lc_z_kgm2s"]);
    assert_eq!(header[11], "dq_RLEG1_rad_s");
    assert_eq!(header[31], "tau_RLEG1_nm");
    assert_eq!(header[51], "q_RLEG1_rad");
    assert_eq!(header[70], "q_LARM4_rad");
    for name in [
        "hand_des_x_m",
        "com_des_z_m",
        "force_des_x_n",
        "force_ref_x_n",
        "ldot_ref_fy_n",
        "ldot_ref_mz_nm",
        "lhand_err_x_mm",
        "foot_r_fx_n",
        "foot_l_mz_nm",
        "foot_drift_mm",
        "joint_limit_violations",
    ] {
        assert!(header.iter().any(|h| h == name), "no column {name}");
    }
    let mut sorted = header.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), header.len(), "column names must be unique");
    rec.finish(0.1).unwrap();
    let (file_header, rows) = parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(file_header, header);
    assert_eq!(rows.len(), 1);
}

#[test]
fn rows_are_decimated_and_end_on_the_last_sample() {
    // 1005 samples every 10th: 0, 10, ..., 1000 (101 rows) plus the last (1004) at finish.
    let path = tmp("decimated.csv");
    let rec = run(&path, 1005, 10);
    assert_eq!(rec.csv_rows(), 101);
    let summary = rec.finish(1.0).unwrap().summary;
    let (header, rows) = parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(rows.len(), 102);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (i, row) in rows[..101].iter().enumerate() {
        // ryu's shortest form parses back to the very same bits.
        assert_eq!(row[0], (i * 10) as f64 * 1e-3);
    }
    assert_eq!(rows[101][0], 1004.0 * 1e-3);

    // The values are desired − actual in the named units: rebuild sample 1004 and compare.
    let mut f = Frame::new(20);
    for k in 0..=1004 {
        realistic(&mut f, k, 1e-3);
    }
    let last = &rows[101];
    assert_eq!(last[col("hand_err_y_mm")], (f.hand_des[1] - f.hand[1]) * 1e3);
    assert_eq!(last[col("hand_force_err_n")], f.push_des[0] - f.push[0]);
    assert_eq!(last[col("com_err_y_mm")], (f.com_des[1] - f.com[1]) * 1e3);
    assert_eq!(last[col("dq_RARM2_rad_s")], f.dq[13]);
    assert_eq!(last[col("tau_LLEG1_nm")], f.tau[6]);
    assert_eq!(last[col("q_LARM4_rad")], f.q[19]);
    assert_eq!(last[col("force_ref_x_n")], f.force_ref[0]);
    assert_eq!(last[col("foot_l_fz_n")], f.foot_l[2]);
    assert_eq!(last[col("foot_drift_mm")], f.drift * 1e3);
    // The CSV's last row and the summary's finals describe the same sample.
    let e = &summary.final_hand_position_error_xyz_mm;
    assert_eq!(last[col("hand_err_x_mm")], e[0]);
    assert_eq!(last[col("hand_err_z_mm")], e[2]);

    // When the last sample is on the grid, it is not written twice.
    let path = tmp("on_grid.csv");
    run(&path, 1001, 10).finish(1.0).unwrap();
    let (_, rows) = parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(rows.len(), 101);
}

#[test]
fn identical_runs_give_identical_bytes() {
    let (a, b) = (tmp("det_a.csv"), tmp("det_b.csv"));
    run(&a, 2500, 3).finish(1.0).unwrap();
    run(&b, 2500, 3).finish(2.0).unwrap();
    let (a, b) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(a.len() > 100_000, "the run writes a real file ({} bytes)", a.len());
    assert!(a == b, "CSV files differ");
}

#[test]
fn flushed_file_is_valid_mid_run() {
    let path = tmp("flushed.csv");
    let mut rec = Recorder::new(Channels::shipped(), Some(&path), 1).unwrap();
    let mut f = Frame::new(20);
    for k in 0..777 {
        realistic(&mut f, k, 1e-3);
        rec.push(&f.sample()).unwrap();
    }
    rec.flush().unwrap();
    let (_, rows) = parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(rows.len(), 777);
    assert_eq!(rows[776][0], 776.0 * 1e-3);
    for k in 777..1000 {
        realistic(&mut f, k, 1e-3);
        rec.push(&f.sample()).unwrap();
    }
    // An aborted run: flush without finish, then drop.
    rec.flush().unwrap();
    drop(rec);
    let (_, rows) = parse(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(rows.len(), 1000);
}

#[test]
fn bad_input_is_refused_with_a_clear_error() {
    let err = |r: std::io::Result<()>| r.unwrap_err().to_string();
    let e = Recorder::new(Channels::shipped(), None, 0).err().unwrap().to_string();
    assert!(e.contains("log_every"), "{e}");
    let bad_path = tmp("no_such_dir").join("x.csv");
    let e = Recorder::new(Channels::shipped(), Some(&bad_path), 1).err().unwrap().to_string();
    assert!(e.contains("no_such_dir"), "{e}");

    let mut rec = Recorder::new(Channels::shipped(), None, 1).unwrap();
    let mut f = Frame::new(19);
    let e = err(rec.push(&f.sample()));
    assert!(e.contains("19 joint_positions") && e.contains("20 joints"), "{e}");
    f = Frame::new(20);
    f.t = 1.0;
    rec.push(&f.sample()).unwrap();
    f.t = 0.5;
    let e = err(rec.push(&f.sample()));
    assert!(e.contains("before the previous sample"), "{e}");
    f.t = f64::NAN;
    assert!(err(rec.push(&f.sample())).contains("not finite"));
    // Refused samples were not recorded.
    assert_eq!(rec.steps(), 1);

    let empty = Recorder::new(Channels::shipped(), None, 1).unwrap();
    let e = empty.finish(0.0).err().unwrap().to_string();
    assert!(e.contains("before any sample"), "{e}");
}
