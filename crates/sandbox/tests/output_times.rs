//! Times in the outputs are the step count times dt without float noise (docs/outputs.md,
//! "`summary.json`, key by key"), with the real binary.

use std::process::Command;

#[test]
fn csv_and_summary_times_are_step_count_times_dt_without_float_noise() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("output_times");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_sandbox"))
        .args(["--config", concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")])
        .args(["--no-render", "-q", "--set", "simulation.duration=1.2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let dt = 0.002; // simulation.dt of the shipped config
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let t = line.split(',').next().unwrap();
        let k = (t.parse::<f64>().unwrap() / dt).round();
        // The shortest decimal of k × 0.002: at most three decimals, and it is what a reader
        // writing `0.35` gets (175 × 0.002 in floating point is 0.35000000000000003).
        let decimals = t.split_once('.').map_or(0, |(_, f)| f.len());
        assert!(decimals <= 3, "t_s = {t} carries float noise");
        assert_eq!(t.parse::<f64>().unwrap(), format!("{:.3}", k * dt).parse::<f64>().unwrap(), "t_s = {t}");
        rows += 1;
    }
    assert!(rows > 100, "{rows} rows");
    assert!(csv.contains("\n0.35,"), "the row at 0.35 s is written 0.35");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for (key, v) in summary.as_object().unwrap() {
        if key.ends_with("_t_s") || key == "sim_time_s" {
            if let Some(x) = v.as_f64() {
                let text = v.to_string();
                let decimals = text.split_once('.').map_or(0, |(_, f)| f.len());
                assert!(decimals <= 3, "{key} = {text} carries float noise");
                assert!(((x / dt).round() * dt - x).abs() < 1e-12, "{key} = {x} is not a step time");
            }
        }
    }
}
