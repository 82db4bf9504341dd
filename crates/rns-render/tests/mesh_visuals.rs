//! Mesh visuals that cannot be drawn are reported, not dropped silently; frames with meshes
//! behave as frames without: incremental frames are full redraws, and HOAP-2 (primitives only)
//! is drawn as before.

use std::path::Path;

use nalgebra::{DVector, Isometry3};
use rns_control::{Configuration, Model};
use rns_render::{RenderSettings, Renderer, RobotMeshes, Scene, Shape};

use crate::support::{self, TempDir};

const SMALL: RenderSettings =
    RenderSettings { width: 160, height: 120, msaa: 1, fxaa: true, shadows: true, shadow_map_size: 512 };

/// `triangles` as a binary STL with zero normals.
fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// A unit cube as binary STL, wound counter-clockwise from outside.
fn cube_stl() -> Vec<u8> {
    let c = |i: usize| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles: Vec<[[f32; 3]; 3]> =
        quads.iter().flat_map(|q| [[c(q[0]), c(q[1]), c(q[2])], [c(q[0]), c(q[2]), c(q[3])]]).collect();
    binary_stl(&triangles)
}

/// A wedge beside the link frame (y from 5 to 20 cm), wound counter-clockwise from outside; with
/// `mirror`, its image in the plane y = 0, wound counter-clockwise from outside too.
fn wedge_stl(mirror: bool) -> Vec<u8> {
    let (o, x, y, z) = ([0.0, 0.05, 0.0], [0.12, 0.05, 0.0], [0.0, 0.2, 0.0], [0.0, 0.05, 0.1]);
    let mut triangles = vec![[o, y, x], [o, x, z], [o, z, y], [x, y, z]];
    if mirror {
        for t in &mut triangles {
            for v in t.iter_mut() {
                v[1] = -v[1];
            }
            t.swap(1, 2);
        }
    }
    binary_stl(&triangles)
}

/// A one-link robot with the given mesh visuals (filename, scale).
fn urdf(meshes: &[(&str, &str)]) -> String {
    let visuals: String = meshes
        .iter()
        .map(|(file, scale)| {
            format!("<visual><geometry><mesh filename=\"{file}\" scale=\"{scale}\"/></geometry></visual>")
        })
        .collect();
    format!(
        "<robot name=\"r\"><link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" \
         ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>{visuals}</link></robot>"
    )
}

fn model_in(dir: &Path, meshes: &[(&str, &str)]) -> Model {
    let path = dir.join("robot.urdf");
    std::fs::write(&path, urdf(meshes)).unwrap_or_else(|e| panic!("{e}"));
    support::load(&path)
}

#[test]
fn every_mesh_that_cannot_be_loaded_is_one_warning_and_is_not_drawn() {
    let dir = TempDir::new("warnings");
    std::fs::create_dir_all(dir.0.join("meshes")).unwrap();
    std::fs::write(dir.0.join("meshes/cube.stl"), cube_stl()).unwrap();
    std::fs::write(dir.0.join("meshes/broken.stl"), b"not an STL file at all").unwrap();
    std::fs::write(dir.0.join("meshes/part.dae"), b"<COLLADA/>").unwrap();
    let model = model_in(
        &dir.0,
        &[
            ("package://pkg/meshes/cube.stl", "0.1 0.1 0.1"),
            ("meshes/missing.stl", "1 1 1"),
            ("meshes/missing.stl", "1 1 1"), // the same file twice: one line
            ("meshes/broken.stl", "1 1 1"),
            ("package://pkg/meshes/part.dae", "1 1 1"),
            ("meshes/part.obj", "1 1 1"),
            ("http://example.com/cube.stl", "1 1 1"),
        ],
    );
    let meshes = RobotMeshes::load(&model, None);
    let w = meshes.warnings();
    for line in w {
        eprintln!("{line}");
    }
    assert_eq!(w.len(), 5, "{w:#?}");
    for (uri, reason) in [
        ("meshes/missing.stl", "file not found"),
        ("meshes/broken.stl", "not an STL file"),
        ("part.dae", "unsupported mesh format \".dae\""),
        ("part.obj", "unsupported mesh format \".obj\""),
        ("http://example.com/cube.stl", "unsupported URI scheme"),
    ] {
        let line = w.iter().find(|l| l.contains(uri)).unwrap_or_else(|| panic!("no warning for {uri}: {w:#?}"));
        assert!(line.contains(reason) && line.contains("not drawn") && line.contains("robot.urdf"), "{line}");
    }
    assert!(w.iter().all(|l| l.contains(": link base: mesh")), "the link that uses it, once: {w:#?}");
    assert_eq!(meshes.file_count(), 1);
    assert_eq!(meshes.triangle_count(), 12);

    // The renderer draws the cube only and reports the same lines; rendering does not fail.
    let mut r = Renderer::with_robot(&SMALL, &model, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.warnings(), w);
    let mut scene = Scene { floor_height: -0.2, ..Scene::default() };
    rns_render::robot_instances(&model, &[Isometry3::identity()], &mut scene.instances);
    assert_eq!(scene.instances.len(), 7);
    r.render(&scene, &rns_render::Camera::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.warnings(), w, "no new warning per frame");
}

#[test]
fn mesh_root_replaces_the_urdf_folder_for_package_uris() {
    let urdf_dir = TempDir::new("urdf");
    let root = TempDir::new("root");
    std::fs::create_dir_all(root.0.join("robots/r_description/meshes")).unwrap();
    std::fs::write(root.0.join("robots/r_description/meshes/cube.stl"), cube_stl()).unwrap();
    let model = model_in(&urdf_dir.0, &[("package://pkg/robots/r_description/meshes/cube.stl", "1 1 1")]);
    let by_default = RobotMeshes::load(&model, None);
    assert_eq!(by_default.file_count(), 0);
    assert!(by_default.warnings()[0].contains("file not found: looked for"), "{:?}", by_default.warnings());
    let rooted = RobotMeshes::load(&model, Some(&root.0));
    assert!(rooted.warnings().is_empty(), "{:?}", rooted.warnings());
    assert_eq!(rooted.file_count(), 1);
}

/// A renderer made without the model (as `Renderer::new`) cannot draw mesh instances: it leaves
/// them out, draws the rest, and says so once.
#[test]
fn a_renderer_without_the_meshes_says_so_once() {
    let model = support::load(&support::g1_urdf());
    let meshes = RobotMeshes::load(&model, None);
    let framing = support::framing(&model, &meshes);
    let scene = support::scene(&model, &support::neutral_poses(&model), &framing);
    assert!(scene.instances.iter().all(|i| matches!(i.shape, Shape::Mesh { .. })));
    let mut r = Renderer::new(&SMALL).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.warnings().is_empty());
    let empty = r.render(&Scene { floor_height: 0.0, ..Scene::default() }, &framing.camera).unwrap();
    for _ in 0..3 {
        let img = r.render(&scene, &framing.camera).unwrap_or_else(|e| panic!("{e}"));
        assert!(img == empty, "nothing of the robot is drawn");
    }
    assert_eq!(r.warnings().len(), 1, "{:?}", r.warnings());
    assert!(
        r.warnings()[0].contains("35 mesh instances") && r.warnings()[0].contains("with_robot"),
        "{:?}",
        r.warnings()
    );
}

/// Incremental frames bound each instance by the image of the unit cube under its model matrix
/// (`dirty.rs`): the meshes' unit frame must keep that true, or moving parts leave trails.
#[test]
fn incremental_frames_of_a_mesh_robot_are_full_redraws() {
    let model = support::load(&support::g1_urdf());
    let meshes = RobotMeshes::load(&model, None);
    let framing = support::framing(&model, &meshes);
    let mut full = Renderer::new(&SMALL).unwrap_or_else(|e| panic!("{e}"));
    full.set_robot_meshes(&meshes).unwrap_or_else(|e| panic!("{e}"));
    let mut inc = Renderer::new(&SMALL).unwrap_or_else(|e| panic!("{e}"));
    inc.set_robot_meshes(&meshes).unwrap_or_else(|e| panic!("{e}"));
    inc.set_incremental(true);
    let elbow = model.joint_names().iter().position(|n| n == "left_elbow_joint").expect("left_elbow_joint");
    let shoulder = model.joint_names().iter().position(|n| n == "right_shoulder_roll_joint").expect("joint");
    let mut img = image::RgbaImage::new(1, 1);
    let mut redrawn = Vec::new();
    for k in 0..6 {
        let mut q = Configuration::neutral(&model);
        // Small steps, as between the frames of a run (large ones move the light frustum).
        q.joints[elbow] = -0.03 * k as f64;
        q.joints[shoulder] = -0.02 * k as f64;
        let scene = support::scene(&model, &support::poses(&model, &q), &framing);
        let expected = full.render(&scene, &framing.camera).unwrap_or_else(|e| panic!("{e}"));
        inc.render_into(&scene, &framing.camera, &mut img).unwrap_or_else(|e| panic!("{e}"));
        redrawn.push(inc.last_frame_redrawn());
        let differing = img.pixels().zip(expected.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "incremental frame {k}: {differing} pixels differ from a full redraw");
    }
    eprintln!("redrawn fractions: {redrawn:?}");
    assert!(redrawn[1..].iter().all(|f| *f < 0.9), "moving arms redraw a part of the frame: {redrawn:?}");
}

/// HOAP-2's URDF has primitives only: a renderer that loaded its (no) meshes draws it pixel for
/// pixel as one that did not.
#[test]
fn a_primitive_robot_is_drawn_as_without_meshes() {
    let model = support::load(&support::hoap2_urdf());
    let meshes = RobotMeshes::load(&model, None);
    assert!(meshes.warnings().is_empty() && meshes.file_count() == 0);
    let mut q = Configuration::neutral(&model);
    q.joints = DVector::from_fn(model.n_joints(), |i, _| 0.1 * (i as f64).sin());
    let mut scene = Scene::default();
    rns_render::robot_instances(&model, &support::poses(&model, &q), &mut scene.instances);
    let camera = rns_render::Camera::default();
    let plain = Renderer::new(&SMALL).unwrap().render(&scene, &camera).unwrap();
    let with = Renderer::with_robot(&SMALL, &model, None).unwrap().render(&scene, &camera).unwrap();
    assert!(plain == with);
}

/// A part mirrored by its scale (`scale="1 -1 1"`) is drawn as the same part mirrored in its file:
/// on the other side of its link, faces outward (unmirrored, it would be back-face culled and lit
/// from inside).
#[test]
fn a_part_mirrored_by_its_scale_is_drawn_as_one_mirrored_in_its_file() {
    let dir = TempDir::new("mirror");
    std::fs::write(dir.0.join("wedge.stl"), wedge_stl(false)).unwrap();
    std::fs::write(dir.0.join("wedge_mirrored.stl"), wedge_stl(true)).unwrap();
    let camera = rns_render::Camera {
        eye: nalgebra::Point3::new(0.45, -0.35, 0.3),
        target: nalgebra::Point3::new(0.0, 0.0, 0.03),
        up: nalgebra::Vector3::z(),
        fov_y_deg: 40.0,
    };
    let frame = |meshes: &[(&str, &str)]| {
        let sub = TempDir::new("mirror-model");
        let model = model_in(&sub.0, &meshes.iter().map(|(f, s)| (*f, *s)).collect::<Vec<_>>());
        let mut r = Renderer::with_robot(&SMALL, &model, None).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.warnings().is_empty(), "{:?}", r.warnings());
        let mut scene = Scene { floor_height: -0.01, ..Scene::default() };
        rns_render::robot_instances(&model, &[Isometry3::identity()], &mut scene.instances);
        r.render(&scene, &camera).unwrap_or_else(|e| panic!("{e}"))
    };
    let wedge = dir.0.join("wedge.stl").display().to_string();
    let wedge_mirrored = dir.0.join("wedge_mirrored.stl").display().to_string();
    let by_scale = frame(&[(&wedge, "1 -1 1")]);
    let by_file = frame(&[(&wedge_mirrored, "1 1 1")]);
    let unmirrored = frame(&[(&wedge, "1 1 1")]);
    let c = support::score(&by_file, &by_scale);
    assert!(c.passes() && c.max_delta <= 2, "mirrored by the scale vs in the file: {c:?}");
    assert!(!support::score(&by_file, &unmirrored).passes(), "the wedge on the other side must differ");
}
