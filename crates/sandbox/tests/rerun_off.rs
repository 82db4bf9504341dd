//! Without the `rerun` feature, asking for a recording is refused before anything runs, with
//! what to do instead.
#![cfg(not(feature = "rerun"))]

use std::process::Command;

#[test]
fn a_recording_needs_the_feature() {
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rerun_off");
    for args in [
        vec!["--no-render", "--rerun", "x.rrd", "--out", out.to_str().unwrap()],
        vec!["--no-render", "--set", "output.rerun=run.rrd", "--out", out.to_str().unwrap()],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_sandbox")).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("output.rerun") && err.contains("built without the `rerun` feature"), "{err}");
        assert!(err.contains("--features rerun"), "{err}");
        assert!(!out.join("timeseries.csv").exists(), "nothing ran");
    }
}
