//! `sandbox plot` through the real binary: known columns against time and XY, bad columns
//! (did-you-mean), `--list`, bad files, exit codes; and on the PNG, that the plotted line's
//! pixels are where the data puts them (a wrong column fails the same check).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::output_common::{realistic, Frame};
use sandbox::output::plot::{plot_csv, PlotRequest};
use sandbox::output::Recorder;

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plot_cli").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sandbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sandbox")).args(args).output().expect("the sandbox binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A CSV over t = 0..1 s (201 rows): `up_m` = t, `down_m` = 1 − t, `cos_mm` and `sin_mm` a
/// circle, `text_n` with a word in row 3.
fn synthetic_csv(d: &Path) -> PathBuf {
    let mut s = String::from("t_s,up_m,down_m,cos_mm,sin_mm,text_n\n");
    for k in 0..=200 {
        let t = k as f64 / 200.0;
        let a = std::f64::consts::TAU * t;
        let text = if k == 2 { "oops".to_string() } else { "1".to_string() };
        s.push_str(&format!("{t},{t},{},{},{},{text}\n", 1.0 - t, a.cos(), a.sin()));
    }
    let p = d.join("ts.csv");
    std::fs::write(&p, s).unwrap();
    p
}

/// Pixels drawn in the first curve colour (tab10 blue, 31 119 180), anti-aliasing included.
fn blue_pixels(png: &Path) -> Vec<(f64, f64)> {
    let img = image::open(png).unwrap().to_rgb8();
    img.enumerate_pixels()
        .filter(|(_, _, p)| {
            let [r, g, b] = p.0;
            (r as i32 - 31).abs() < 40 && (g as i32 - 119).abs() < 40 && (b as i32 - 180).abs() < 40
        })
        .map(|(x, y, _)| (x as f64, y as f64))
        .collect()
}

/// A rising line from the bottom left to the top right of the plot, spanning most of it: in
/// ten bins of x, the median image y of the curve pixels falls from bin to bin (medians, so
/// the legend swatch does not count).
fn is_rising_line(png: &Path) -> Result<(), String> {
    let p = blue_pixels(png);
    if p.len() < 500 {
        return Err(format!("only {} curve pixels", p.len()));
    }
    let (x0, x1) = p.iter().fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.0), a.1.max(q.0)));
    if x1 - x0 < 800.0 {
        return Err(format!("x extent {:.0} px", x1 - x0));
    }
    let mut bins: Vec<Vec<f64>> = vec![Vec::new(); 10];
    for q in &p {
        bins[(((q.0 - x0) / (x1 - x0) * 10.0) as usize).min(9)].push(q.1);
    }
    let medians: Vec<f64> = bins
        .iter_mut()
        .map(|b| {
            b.sort_by(f64::total_cmp);
            if b.is_empty() {
                f64::NAN
            } else {
                b[b.len() / 2]
            }
        })
        .collect();
    if medians.windows(2).all(|w| w[1] < w[0] - 10.0) {
        Ok(())
    } else {
        Err(format!("median y per x bin does not fall: {medians:?}"))
    }
}

/// A closed ring: curve pixels all around their centre and none near it.
fn is_ring(png: &Path) -> Result<(), String> {
    let p = blue_pixels(png);
    if p.len() < 800 {
        return Err(format!("only {} curve pixels", p.len()));
    }
    let (x0, x1) = p.iter().fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.0), a.1.max(q.0)));
    let (y0, y1) = p.iter().fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.1), a.1.max(q.1)));
    let (cx, cy, rx, ry) = (0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (x1 - x0), 0.5 * (y1 - y0));
    // Normalised radius of every curve pixel: 1 on the ellipse through the bounding box.
    let inside = p.iter().filter(|q| ((q.0 - cx) / rx).hypot((q.1 - cy) / ry) < 0.8).count();
    let mut quadrants = [0usize; 4];
    for q in &p {
        quadrants[usize::from(q.0 > cx) + 2 * usize::from(q.1 > cy)] += 1;
    }
    // The start dot (radius 5) and legend swatch are allowed a few pixels.
    if inside > 120 || quadrants.iter().any(|&n| n < p.len() / 8) || rx < 300.0 || ry < 200.0 {
        return Err(format!("{inside} pixels inside, quadrants {quadrants:?}, radii {rx:.0} × {ry:.0}"));
    }
    Ok(())
}

#[test]
fn columns_against_time_land_where_the_data_puts_them() {
    let d = dir("time");
    let csv = synthetic_csv(&d);
    let png = d.join("up.png");
    let o = sandbox(&["plot", csv.to_str().unwrap(), "up_m", "--out", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), format!("wrote {}\n", png.display()));
    is_rising_line(&png).unwrap();
    // The check tells the columns apart: down_m is a falling line.
    let wrong = d.join("down.png");
    let o = sandbox(&["plot", csv.to_str().unwrap(), "down_m", "--out", wrong.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).is_empty(), "--quiet prints nothing");
    assert!(is_rising_line(&wrong).is_err(), "down_m passes as a rising line");
}

#[test]
fn every_curve_pixel_is_on_the_data_and_the_data_is_drawn() {
    let d = dir("geometry");
    let csv = synthetic_csv(&d);
    let png = d.join("up.png");
    let columns = ["up_m".to_string()];
    let (path, g) = plot_csv(&PlotRequest { csv: &csv, columns: &columns, x: None, out: Some(&png) }).unwrap();
    assert_eq!(path, png);
    assert_eq!(g.x_range, (0.0, 1.0), "time axis spans the log exactly");
    let curve = blue_pixels(&png);
    let near = |(x, y): (f64, f64), pts: &[(f64, f64)]| pts.iter().any(|q| (q.0 - x).hypot(q.1 - y) <= 2.5);
    // The data drawn: every 5th sample of up_m has curve pixels within 2.5 px of its image point.
    let up: Vec<(f64, f64)> = (0..=40).map(|k| g.to_px(k as f64 / 40.0, k as f64 / 40.0)).collect();
    for (k, p) in up.iter().enumerate() {
        assert!(near(*p, &curve), "no curve pixel near sample {k} at {p:?}");
    }
    // Nothing else drawn: curve pixels outside the legend are all within 2.5 px of the line.
    let (lx0, ly0, lx1, ly1) = g.legend_px.expect("a legend");
    let line: Vec<(f64, f64)> = (0..=1000).map(|k| g.to_px(k as f64 / 1000.0, k as f64 / 1000.0)).collect();
    let stray = curve
        .iter()
        .filter(|q| !(q.0 >= lx0 as f64 && q.0 <= lx1 as f64 && q.1 >= ly0 as f64 && q.1 <= ly1 as f64))
        .filter(|q| !near(**q, &line))
        .count();
    assert_eq!(stray, 0, "curve pixels off the line");
    // A wrong column fails the first check: down_m's curve misses up_m's sample points.
    let columns = ["down_m".to_string()];
    plot_csv(&PlotRequest { csv: &csv, columns: &columns, x: None, out: Some(&png) }).unwrap();
    let curve = blue_pixels(&png);
    let hit = up.iter().filter(|p| near(**p, &curve)).count();
    assert!(hit <= 3, "{hit} of up_m's 41 points are on down_m's curve (they cross once)");
}

#[test]
fn xy_plot_draws_the_path() {
    let d = dir("xy");
    let csv = synthetic_csv(&d);
    let o = sandbox(&["plot", csv.to_str().unwrap(), "--x", "cos_mm", "sin_mm"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Default name beside the CSV.
    let png = d.join("plot_sin_mm_vs_cos_mm.png");
    assert_eq!(stdout(&o), format!("wrote {}\n", png.display()));
    is_ring(&png).unwrap();
    // The wrong pair is a line, not a ring.
    let o = sandbox(&["plot", csv.to_str().unwrap(), "--x", "cos_mm", "up_m", "--out", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(is_ring(&d.join("plot_up_m_vs_cos_mm.png")).is_err());
}

#[test]
fn real_run_columns_plot_against_time_and_each_other() {
    // A CSV written by the recorder itself, so the names are the ones a run writes.
    let d = dir("recorder");
    let csv = d.join("timeseries.csv");
    let mut rec = Recorder::new(crate::output_common::hoap2(), Some(&csv), 10).unwrap();
    let mut f = Frame::new(20);
    for k in 0..=2000 {
        realistic(&mut f, k, 1e-3);
        rec.push(&f.sample()).unwrap();
    }
    let columns = rec.csv_header().len();
    rec.finish(1.0).unwrap();
    let csv_s = csv.to_str().unwrap();
    for args in [
        vec!["plot", csv_s, "hand_err_x_mm", "hand_err_y_mm", "hand_err_z_mm"],
        vec!["plot", csv_s, "dq_RARM1_rad_s", "tau_RARM1_nm"],
        vec!["plot", csv_s, "--x", "hand_y_m", "hand_z_m"],
        vec!["plot", csv_s, "--x", "com_y_m", "com_x_m"],
    ] {
        let o = sandbox(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let png = stdout(&o).trim().strip_prefix("wrote ").unwrap().to_string();
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (1200, 700), "{png}");
        assert!(blue_pixels(Path::new(&png)).len() > 300, "{png}: no curve");
    }
    let o = sandbox(&["plot", csv_s, "--list"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let list = stdout(&o);
    assert!(list.starts_with(&format!("{csv_s}: {columns} columns, 201 rows, t_s from 0 to 2 s\n")), "{list}");
    assert_eq!(list.lines().count(), 2 + columns, "{list}");
    for (column, unit) in
        [("t_s", "s"), ("dq_RARM1_rad_s", "rad/s"), ("lc_x_kgm2s", "kg·m²/s"), ("tau_LARM4_nm", "N·m")]
    {
        let line =
            list.lines().find(|l| l.split_whitespace().next() == Some(column)).unwrap_or_else(|| panic!("{column}"));
        assert_eq!(line.split_whitespace().nth(1), Some(unit), "{line}");
    }
}

#[test]
fn bad_columns_get_a_did_you_mean_and_exit_1() {
    let d = dir("bad");
    let csv = synthetic_csv(&d);
    let c = csv.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["plot", c, "up_mm"],
            format!("{c} has no column `up_mm`; did you mean `up_m`? (`sandbox plot {c} --list` lists its 6 columns)"),
        ),
        (vec!["plot", c, "up_m", "--x", "cosmm"], format!("{c} has no column `cosmm`; did you mean `cos_mm`?")),
        (vec!["plot", c, "sin"], format!("{c} has no column `sin`; did you mean `sin_mm`?")),
        (vec!["plot", c, "velocity"], format!("{c} has no column `velocity` (`sandbox plot {c} --list`")),
        (vec!["plot", c, "text_n"], format!("{c}:4: column `text_n` holds \"oops\", which is not a number")),
        (vec!["plot", c, "up_m", "--out", "x.jpg"], "--out x.jpg: the plot is a PNG; give FILE.png or a folder".into()),
        (vec!["plot", "/nonexistent/ts.csv", "up_m"], "cannot read /nonexistent/ts.csv: ".into()),
        (vec!["--set", "controller.k_d=1", "plot", c, "up_m"], "takes no --config, --set".into()),
    ] {
        let o = sandbox(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.starts_with("error: ") && e.contains(&needle), "{args:?}: {e:?} should contain {needle:?}");
    }
    let empty = d.join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let o = sandbox(&["plot", empty.to_str().unwrap(), "up_m"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("empty.csv is empty: no header row"), "{}", stderr(&o));
    let head = d.join("head.csv");
    std::fs::write(&head, "t_s,up_m\n").unwrap();
    let o = sandbox(&["plot", head.to_str().unwrap(), "up_m"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("head.csv has a header but no data rows"), "{}", stderr(&o));
    let no_time = d.join("no_time.csv");
    std::fs::write(&no_time, "a_m,b_m\n1,2\n").unwrap();
    let o = sandbox(&["plot", no_time.to_str().unwrap(), "b_m"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("has no `t_s` column to plot against; name one with --x COLUMN"), "{}", stderr(&o));
    // Usage errors are clap's: exit 2.
    for args in [vec!["plot"], vec!["plot", c], vec!["plot", c, "up_m", "--list"], vec!["plot", c, "up_m", "--bogus"]] {
        let o = sandbox(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn list_without_a_file_shows_what_a_run_writes() {
    let o = sandbox(&["plot", "--list"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let list = stdout(&o);
    let header = Recorder::new(crate::output_common::hoap2(), None, 1).unwrap().csv_header();
    assert!(list.contains(&format!("({};", header.len())), "{list}");
    for name in &header {
        assert!(list.lines().any(|l| l.split_whitespace().next() == Some(name.as_str())), "{name} missing");
    }
    assert!(list.lines().any(|l| l.split_whitespace().collect::<Vec<_>>() == ["hand_err_x_mm", "mm"]), "{list}");
}
