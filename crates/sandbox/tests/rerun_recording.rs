//! `--rerun FILE.rrd` through the real binary: the recording is written, read back with Rerun's
//! own decoder (`re_log_encoding`, the version the sandbox writes with), and holds the expected
//! entities, one time point per CSV row, and the CSV's values. Needs the `rerun` feature.
#![cfg(feature = "rerun")]

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use re_log_encoding::DecoderApp;
use re_sdk::log::{Chunk, LogMsg};
use re_sdk::TimelineName;
use re_sdk_types::archetypes::{Points3D, Scalars, Transform3D};
use rns_control::Model;
use sandbox::output::rerun::{channel_path, TIMELINE};

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rerun_recording").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sandbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sandbox")).args(args).output().expect("the sandbox binary runs")
}

/// Every entity of a recording: its temporal rows (time in ns, chunk, row) and whether it has
/// static data.
#[derive(Default)]
struct Entity {
    rows: Vec<(i64, std::sync::Arc<Chunk>, usize)>,
    has_static: bool,
}

fn read_recording(path: &Path) -> BTreeMap<String, Entity> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = DecoderApp::decode_eager(BufReader::new(file)).expect("an .rrd stream");
    let timeline = TimelineName::from(TIMELINE);
    let mut entities: BTreeMap<String, Entity> = BTreeMap::new();
    for msg in decoder {
        let msg = msg.expect("decodes");
        let LogMsg::ArrowMsg(_, arrow) = msg else { continue };
        let chunk = std::sync::Arc::new(Chunk::from_arrow_msg(&arrow).expect("a chunk"));
        let e = entities.entry(chunk.entity_path().to_string().trim_start_matches('/').to_string()).or_default();
        if chunk.is_static() {
            e.has_static = true;
            continue;
        }
        let times = chunk.timelines().get(&timeline).expect("temporal data is on sim_time").times_raw().to_vec();
        for (row, t) in times.into_iter().enumerate() {
            e.rows.push((t, chunk.clone(), row));
        }
    }
    for e in entities.values_mut() {
        e.rows.sort_by_key(|r| r.0);
    }
    entities
}

/// The CSV as columns.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for l in lines {
        for (c, v) in l.split(',').enumerate() {
            cols[c].push(v.parse::<f64>().unwrap());
        }
    }
    (header, cols)
}

#[test]
fn a_run_writes_a_recording_with_the_scene_and_every_csv_channel() {
    let d = dir("run");
    let rrd = d.join("rec").join("run.rrd");
    let o = sandbox(&[
        "--no-render",
        "--quiet",
        "--set",
        "simulation.duration=1.005",
        "--out",
        d.to_str().unwrap(),
        "--rerun",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let entities = read_recording(&rrd);
    let (header, csv) = read_csv(&d.join("timeseries.csv"));
    // 1005 steps of 1 ms, every 10th and the last: 0, 10, ..., 1000, 1005 → 102 rows.
    let rows = csv[0].len();
    assert_eq!(rows, 102);
    let times: Vec<i64> = csv[0].iter().map(|t| (t * 1e9).round() as i64).collect();
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    let joints = model.joint_names().to_vec();

    // Every CSV column is a scalar series with the CSV's times and values, exactly.
    let scalars = Scalars::descriptor_scalars().component;
    for (c, column) in header.iter().enumerate().skip(1) {
        let path = channel_path(column, &joints);
        let e = entities.get(&path).unwrap_or_else(|| panic!("no entity {path} for column {column}"));
        assert!(e.has_static, "{path}: no series name");
        let t: Vec<i64> = e.rows.iter().map(|r| r.0).collect();
        assert_eq!(t, times, "{path}: time points");
        for (k, (_, chunk, row)) in e.rows.iter().enumerate() {
            let v: &[f64] = chunk.iter_slices::<f64>(scalars).nth(*row).unwrap();
            assert_eq!(v, [csv[c][k]], "{path} at t = {} s", csv[0][k]);
        }
    }

    // Every body is posed at every time point and carries its visuals; the scene is there.
    let translation = Transform3D::descriptor_translation().component;
    for (b, body) in model.bodies().iter().enumerate() {
        let path = format!("world/robot/{}", body.name);
        let e = entities.get(&path).unwrap_or_else(|| panic!("no entity {path}"));
        assert_eq!(e.rows.len(), rows, "{path}");
        for (k, visual) in body.visuals.iter().enumerate() {
            let v = format!("{path}/visual_{k}");
            assert!(entities.get(&v).is_some_and(|e| e.has_static), "no static visual {v} ({:?})", visual.geometry);
        }
        if b == 0 {
            // The waist at t = 0 is at the world origin (docs/conventions.md).
            let (_, chunk, row) = &e.rows[0];
            let p: &[[f32; 3]] = chunk.iter_slices::<[f32; 3]>(translation).nth(*row).unwrap();
            assert!(p[0].iter().all(|x| x.abs() < 1e-6), "{p:?}");
        }
    }
    let visuals: usize = model.bodies().iter().map(|b| b.visuals.len()).sum();
    assert!(visuals > 10);
    for path in ["world", "world/floor", "world/wall"] {
        assert!(entities.get(path).is_some_and(|e| e.has_static), "{path}");
    }
    for path in ["world/hand_force", "world/com", "world/com_floor"] {
        assert_eq!(entities.get(path).map(|e| e.rows.len()), Some(rows), "{path}");
    }
    // The CoM marker is the CSV's CoM; its floor projection keeps x, y.
    let positions = Points3D::descriptor_positions().component;
    let com_x = header.iter().position(|h| h == "com_x_m").unwrap();
    let last = &entities["world/com_floor"].rows[rows - 1];
    let p: &[[f32; 3]] = last.1.iter_slices::<[f32; 3]>(positions).nth(last.2).unwrap();
    assert!((p[0][0] as f64 - csv[com_x][rows - 1]).abs() < 1e-6);
    // The push passes the wiping threshold (0.05 N) at about 0.6 s: the stripe grows after.
    let stripe = &entities["world/stripe"];
    assert!(stripe.rows.len() > 20, "{} stripe updates", stripe.rows.len());
    // The CoP of each sole (feasibility report): a point at every row where the CSV has one
    // (the sole presses), none elsewhere; under its own foot (y < 0 right, y > 0 left) on the
    // sole plane, which does not move (welded feet).
    for (side, column, sign) in [("right", "foot_r_cop_x_mm", -1.0f32), ("left", "foot_l_cop_x_mm", 1.0)] {
        let c = header.iter().position(|h| h == column).unwrap();
        let pressing = csv[c].iter().filter(|v| v.is_finite()).count();
        assert!(pressing > rows / 2, "{side}: the sole presses at {pressing} of {rows} rows");
        let e = &entities[&format!("world/feet/{side}/cop")];
        let points: Vec<[f32; 3]> = e
            .rows
            .iter()
            .filter_map(|(_, chunk, row)| {
                chunk.iter_slices::<[f32; 3]>(positions).nth(*row).and_then(|p: &[[f32; 3]]| p.first().copied())
            })
            .collect();
        assert_eq!(points.len(), pressing, "{side}: CoP points");
        for p in &points {
            assert!(p[1] * sign > 0.01, "{side}: CoP {p:?}");
            assert!((p[2] - points[0][2]).abs() < 1e-4, "{side}: CoP {p:?} off the sole plane {}", points[0][2]);
        }
    }
    // Nothing else is temporal: the scene, the bodies, the CSV channels.
    let temporal: BTreeSet<&str> =
        entities.iter().filter(|(_, e)| !e.rows.is_empty()).map(|(p, _)| p.as_str()).collect();
    assert_eq!(temporal.len(), (header.len() - 1) + model.bodies().len() + 6, "{temporal:?}");
}

/// A robot of meshes (Unitree G1): each mesh visual is its STL file in the recording, below a
/// static scale, so the Rerun viewer shows the robot as the renderer draws it.
#[test]
fn a_mesh_robot_records_its_meshes() {
    let d = dir("g1");
    let rrd = d.join("g1.rrd");
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenarios/g1_wipe.toml");
    let o = sandbox(&[
        "--config",
        config,
        "--no-render",
        "--quiet",
        "--set",
        "simulation.engine=exact",
        "--set",
        "simulation.duration=0.02",
        "--out",
        d.to_str().unwrap(),
        "--rerun",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let entities = read_recording(&rrd);
    let model =
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/g1/g1_29dof_rev_1_0.urdf"))
            .unwrap();
    let mut meshes = 0;
    for body in model.bodies() {
        for (k, visual) in body.visuals.iter().enumerate() {
            if matches!(visual.geometry, rns_control::Geometry::Mesh { .. }) {
                let v = format!("world/robot/{}/visual_{k}/mesh", body.name);
                assert!(entities.get(&v).is_some_and(|e| e.has_static), "no static mesh {v}");
                meshes += 1;
            }
        }
    }
    assert_eq!(meshes, 35, "G1's mesh visuals");
}

#[test]
fn a_diverging_run_keeps_its_recording_and_says_where() {
    let d = dir("diverged");
    let rrd = d.join("run.rrd");
    // A hand gain that tears the feet off the ground: the run stops within a few steps.
    let o = sandbox(&[
        "--no-render",
        "--quiet",
        "--set",
        "controller.k_pv=[1e9,1e9,1e9]",
        "--out",
        d.to_str().unwrap(),
        "--rerun",
        rrd.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("The Rerun recording up to that instant is in {}.", rrd.display())), "{err}");
    assert!(err.contains("simulation.foot_drift_limit"), "{err}");
    // The recording holds the CSV's rows up to that instant.
    let entities = read_recording(&rrd);
    let (_, csv) = read_csv(&d.join("timeseries.csv"));
    let rows = entities["errors/hand/x"].rows.len();
    assert!(rows >= 1, "{rows}");
    assert_eq!(rows, csv[0].len());
    assert_eq!(entities["world/robot/ROOT"].rows.len(), rows);
}

#[test]
fn the_config_key_and_bad_names() {
    let d = dir("key");
    let o = sandbox(&[
        "--no-render",
        "--quiet",
        "--set",
        "simulation.duration=0.05",
        "--set",
        "output.rerun=sub/r.rrd",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Relative to the output folder; 0, 10, ..., 50 ms: 6 rows.
    let entities = read_recording(&d.join("sub").join("r.rrd"));
    assert_eq!(entities["joints/RARM1/velocity"].rows.len(), 6);
    let o = sandbox(&["--no-render", "--rerun", "out.txt"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--rerun") && err.contains("not a .rrd file name"), "{err}");
    let o = sandbox(&["--rerun", "x.rrd", "sweep", "--vary", "controller.k_d=1,2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("takes no --rerun"));
}
