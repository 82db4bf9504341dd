//! fig2.png and the sweep plot render, at the documented size, with real content.

mod output_common;

use std::path::PathBuf;

use output_common::{realistic, Frame};
use sandbox::output::{write_fig2, write_metric_plot, Recorder, FIG2_HEIGHT, FIG2_WIDTH};

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("output_fig2");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Fractions of pixels that are not white, and that are strongly coloured (a plotted line
/// rather than black text or the grey grid).
fn pixel_fractions(path: &std::path::Path) -> (u32, u32, f64, f64) {
    let img = image::open(path).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    let mut ink = 0usize;
    let mut colour = 0usize;
    for p in img.pixels() {
        let [r, g, b] = p.0;
        if r < 245 || g < 245 || b < 245 {
            ink += 1;
        }
        let (mx, mn) = (r.max(g).max(b), r.min(g).min(b));
        if mx - mn > 80 {
            colour += 1;
        }
    }
    let n = (w * h) as f64;
    (w, h, ink as f64 / n, colour as f64 / n)
}

#[test]
fn fig2_of_a_realistic_run_is_written_and_not_blank() {
    let dt = 1e-3;
    let steps = 6001;
    let mut rec = Recorder::new(output_common::hoap2(), None, 1).unwrap();
    rec.reserve_duration(6.0);
    let mut f = Frame::new(20);
    for k in 0..steps {
        realistic(&mut f, k, dt);
        rec.push(&f.sample()).unwrap();
    }
    let record = rec.finish(1.0).unwrap();
    // 10 ms decimation over 6 s: rows at 0, 10 ms, ..., 6 s.
    assert_eq!(record.series.len(), 601);
    let path = out_dir().join("fig2.png");
    write_fig2(&path, &record.series).unwrap();
    let (w, h, ink, colour) = pixel_fractions(&path);
    assert_eq!((w, h), (FIG2_WIDTH, FIG2_HEIGHT));
    // Eight framed panels with grids, text and 26 curves ink a few percent of the canvas; a
    // blank or single-panel image would be far below, a filled one far above.
    assert!(ink > 0.04 && ink < 0.5, "ink fraction {ink}");
    // The coloured curves alone: well above zero (they were drawn), well below the ink.
    assert!(colour > 0.005 && colour < ink, "colour fraction {colour}");
    eprintln!("fig2 written to {}", path.display());
}

#[test]
fn fig2_refuses_an_empty_series() {
    let rec = Recorder::new(output_common::hoap2(), None, 1).unwrap();
    let err = write_fig2(&out_dir().join("empty.png"), rec.series()).unwrap_err();
    assert!(err.to_string().contains("no samples"), "{err}");
}

#[test]
fn metric_plot_is_written() {
    let path = out_dir().join("metric.png");
    let values = [(200.0, 1.9), (50.0, 4.1), (100.0, 2.5), (400.0, 1.7), (800.0, f64::NAN)];
    write_metric_plot(&path, "gains.kp_force", "final_hand_force_error_n", &values).unwrap();
    let (w, h, ink, colour) = pixel_fractions(&path);
    assert_eq!((w, h), (1000, 650));
    assert!(ink > 0.01 && ink < 0.5, "ink fraction {ink}");
    assert!(colour > 0.001, "colour fraction {colour}");
    let err = write_metric_plot(&path, "k", "m", &[(1.0, f64::NAN)]).unwrap_err();
    assert!(err.to_string().contains("no finite (k, m) point"), "{err}");
}
