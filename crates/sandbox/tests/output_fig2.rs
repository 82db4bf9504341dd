//! fig2.png and the sweep plot render, at the documented size, with real content.

use std::path::PathBuf;

use crate::output_common::{realistic, Frame};
use sandbox::output::{metric_plot_labels, write_fig2, write_metric_plot, Recorder, FIG2_HEIGHT, FIG2_WIDTH};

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
    let mut rec = Recorder::new(crate::output_common::hoap2(), None, 1).unwrap();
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
    let rec = Recorder::new(crate::output_common::hoap2(), None, 1).unwrap();
    let err = write_fig2(&out_dir().join("empty.png"), rec.series()).unwrap_err();
    assert!(err.to_string().contains("no samples"), "{err}");
}

#[test]
fn metric_plot_is_written() {
    let path = out_dir().join("metric.png");
    let values = [(200.0, 1.9), (50.0, 4.1), (100.0, 2.5), (400.0, 1.7), (800.0, f64::NAN)];
    write_metric_plot(&path, "gains.kp_force", "final_hand_force_error_n", &values, &[]).unwrap();
    let (w, h, ink, colour) = pixel_fractions(&path);
    assert_eq!((w, h), (1000, 650));
    assert!(ink > 0.01 && ink < 0.5, "ink fraction {ink}");
    assert!(colour > 0.001, "colour fraction {colour}");
    let err = write_metric_plot(&path, "k", "m", &[(1.0, f64::NAN)], &[]).unwrap_err();
    assert!(err.to_string().contains("no finite (k, m) point"), "{err}");
}

/// Pixels of the failed-variant mark colour (200, 0, 0) within `r` px of `(x, y)`.
fn marks_near(path: &std::path::Path, (x, y): (f64, f64), r: f64) -> usize {
    let img = image::open(path).unwrap().to_rgb8();
    img.enumerate_pixels()
        .filter(|(px, py, p)| {
            let [red, g, b] = p.0;
            red > 170 && g < 60 && b < 60 && (*px as f64 - x).hypot(*py as f64 - y) <= r
        })
        .count()
}

#[test]
fn sweep_plot_has_units_marks_failed_variants_and_keeps_the_legend_off_the_points() {
    assert_eq!(
        metric_plot_labels("controller.k_d", "rms_hand_force_error_n"),
        ("controller.k_d [1/s]".to_string(), "rms_hand_force_error [N]".to_string())
    );
    assert_eq!(
        metric_plot_labels("wall.stiffness", "steps"),
        ("wall.stiffness [N/m]".to_string(), "steps".to_string())
    );
    // A rising metric: its last point is in the top-right corner, where a fixed legend sat.
    let path = out_dir().join("sweep_failed.png");
    let values = [(2.0, 0.01), (5.0, 0.02), (10.0, 0.03), (20.0, 0.04), (30.0, f64::NAN)];
    let g = write_metric_plot(&path, "controller.k_d", "rms_hand_force_error_n", &values, &[40.0]).unwrap();
    let (lx0, ly0, lx1, ly1) = g.legend_px.expect("a legend");
    for &(x, y) in values.iter().filter(|v| v.1.is_finite()) {
        let (px, py) = g.to_px(x, y);
        // The marker is a 5 px disc: it must be clear of the legend box.
        let clear = px + 5.0 < lx0 as f64 || px - 5.0 > lx1 as f64 || py + 5.0 < ly0 as f64 || py - 5.0 > ly1 as f64;
        assert!(clear, "point ({x}, {y}) at {px:.0},{py:.0} is under the legend {:?}", g.legend_px);
    }
    // The failed variant (k_d = 40) and the one without a value (30) are crosses on the x axis.
    let (y0, y1) = g.y_range;
    let axis_y = y0 + 0.04 * (y1 - y0);
    for k in [40.0, 30.0] {
        assert!(marks_near(&path, g.to_px(k, axis_y), 8.0) > 20, "no cross at k_d = {k}");
    }
    assert!(g.x_range.0 < 2.0 && g.x_range.1 > 40.0, "the x range holds the failed variant: {:?}", g.x_range);
    // Without failures, no mark anywhere near the axis.
    let clean = out_dir().join("sweep_clean.png");
    let g = write_metric_plot(&clean, "controller.k_d", "rms_hand_force_error_n", &values[..4], &[]).unwrap();
    let (y0, y1) = g.y_range;
    for k in [2.0, 10.0, 20.0] {
        assert_eq!(marks_near(&clean, g.to_px(k, y0 + 0.04 * (y1 - y0)), 8.0), 0);
    }
}
