//! The shipped robots for rns-control's benchmarks, read from their profiles
//! (`assets/robots/<name>/robot.toml`) as the sandbox reads them (rns-control's benchmarks cannot
//! use the sandbox crate): the URDF, the frames a profile adds on a link (`link`, `origin`, `rpy`:
//! G1's soles), the four end frames (right and left sole, right and left hand) and the reference
//! posture (an SRDF `group_state` when the profile names one, Talos's `half_sitting`, with the
//! profile's `[posture]` over it; joints named in neither at 0). Profiles with `locked_joints` or
//! `armature` overrides are refused: none of the shipped ones has them.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rns_control::{Configuration, FrameId, LoadOptions, Model};

/// A robot of `assets/robots`, loaded for a benchmark.
pub struct BenchRobot {
    /// The profile's folder name (`hoap2`, `g1`, `talos`): the benchmark names' prefix.
    pub name: &'static str,
    /// The model with the profile's added frames.
    pub model: Model,
    /// Right sole, left sole, right hand, left hand.
    pub frame_names: [String; 4],
    /// The reference posture, base at the origin.
    pub posture: Configuration,
}

impl BenchRobot {
    /// The four end frames' ids, in [`Self::frame_names`]' order.
    pub fn frames(&self) -> [FrameId; 4] {
        self.frame_names
            .each_ref()
            .map(|n| self.model.frame_id(n).unwrap_or_else(|| panic!("{}: no frame {n}", self.name)))
    }
}

/// The shipped robots, in the order of their size: HOAP-2 (20 joints), G1 (29), Talos (32).
pub const ROBOTS: [&str; 3] = ["hoap2", "g1", "talos"];

/// Loads `assets/robots/<name>/robot.toml` and its URDF (and SRDF).
pub fn load(name: &'static str) -> BenchRobot {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots").join(name);
    let path = dir.join("robot.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let at = |key: &str| format!("{}: {key}", path.display());
    for key in ["locked_joints", "armature"] {
        assert!(doc.get(key).is_none(), "{}: the benchmarks' loader does not apply it", at(key));
    }
    let urdf = dir.join(doc["urdf"].as_str().unwrap_or_else(|| panic!("{}", at("urdf"))));
    // The posture: the SRDF's group_state, then [posture] over it.
    let mut posture = BTreeMap::new();
    if let Some(srdf) = doc.get("srdf").and_then(|v| v.as_str()) {
        let state = doc["srdf_posture"].as_str().unwrap_or_else(|| panic!("{}", at("srdf_posture")));
        let file = dir.join(srdf);
        let xml = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        posture = srdf_group_state(&xml, state).unwrap_or_else(|| panic!("{}: no group_state {state}", file.display()));
    }
    if let Some(p) = doc.get("posture").and_then(|v| v.as_table()) {
        for (joint, angle) in p {
            let a = angle.as_float().unwrap_or_else(|| panic!("{}", at(&format!("posture.{joint}"))));
            posture.insert(joint.clone(), a);
        }
    }
    let options = LoadOptions { reference_angles: posture.clone(), ..LoadOptions::default() };
    let mut model = Model::from_urdf_file_with(&urdf, &options).unwrap_or_else(|e| panic!("{}: {e}", urdf.display()));
    // The end frames, adding those given on a link.
    let mut frame_names: [String; 4] = Default::default();
    for (k, (table, side)) in
        [("feet", "right"), ("feet", "left"), ("hands", "right"), ("hands", "left")].into_iter().enumerate()
    {
        let key = format!("{table}.{side}");
        let end = doc[table][side].as_table().unwrap_or_else(|| panic!("{}", at(&key)));
        let frame = end["frame"].as_str().unwrap_or_else(|| panic!("{}", at(&format!("{key}.frame"))));
        if let Some(link) = end.get("link").and_then(|v| v.as_str()) {
            let triple = |k: &str| -> [f64; 3] {
                end.get(k).and_then(|v| v.as_array()).map_or([0.0; 3], |a| {
                    std::array::from_fn(|i| a[i].as_float().unwrap_or_else(|| panic!("{}", at(&format!("{key}.{k}")))))
                })
            };
            let ([x, y, z], [r, p, w]) = (triple("origin"), triple("rpy"));
            let parent = model.frame_id(link).unwrap_or_else(|| panic!("{}: no link {link}", at(&key)));
            let placement =
                Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, p, w));
            model.add_frame(frame, parent, placement).unwrap_or_else(|e| panic!("{}: {e}", at(&key)));
        }
        frame_names[k] = frame.to_string();
    }
    let mut q = Configuration::neutral(&model);
    for (joint, &a) in &posture {
        if let Some(j) = model.joint_index(joint) {
            q.joints[j.index()] = a;
        }
    }
    let robot = BenchRobot { name, model, frame_names, posture: q };
    robot.frames();
    robot
}

/// The single-valued joints of the SRDF's `<group_state name="state">` (the free-flyer root's 7
/// values are left out).
fn srdf_group_state(xml: &str, state: &str) -> Option<BTreeMap<String, f64>> {
    let doc = roxmltree::Document::parse(xml).expect("SRDF is XML");
    let gs = doc.descendants().find(|n| n.has_tag_name("group_state") && n.attribute("name") == Some(state))?;
    let mut out = BTreeMap::new();
    for j in gs.children().filter(|n| n.has_tag_name("joint")) {
        let values: Vec<&str> = j.attribute("value").unwrap_or_default().split_whitespace().collect();
        if let [v] = values[..] {
            out.insert(j.attribute("name").unwrap_or_default().to_string(), v.parse().expect("a joint value"));
        }
    }
    Some(out)
}
