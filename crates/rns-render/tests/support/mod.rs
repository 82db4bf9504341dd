//! What the tests share: the robots standing on the floor, a camera that frames them, goldens.

use std::path::{Path, PathBuf};

use image::RgbaImage;
use nalgebra::{DVector, Isometry3, Point3, Vector3};
use rns_control::{forward_kinematics, Configuration, Data, Model};
use rns_render::compare::{compare, diff_image, Comparison, Tolerance};
use rns_render::{robot_instances, Camera, RobotMeshes, Scene};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `assets/robots/g1/g1_29dof_rev_1_0.urdf`.
pub fn g1_urdf() -> PathBuf {
    root().join("assets/robots/g1/g1_29dof_rev_1_0.urdf")
}

/// `assets/robots/talos/talos_reduced.urdf`.
pub fn talos_urdf() -> PathBuf {
    root().join("assets/robots/talos/talos_reduced.urdf")
}

/// `assets/hoap2.urdf` (primitives only).
pub fn hoap2_urdf() -> PathBuf {
    root().join("assets/hoap2.urdf")
}

pub fn load(path: &Path) -> Model {
    Model::from_urdf_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `path`'s URDF text after `edit`, as a model whose source is still `path` (so that its meshes
/// are found where the file's are).
pub fn load_edited(path: &Path, edit: impl FnOnce(String) -> String) -> Model {
    let xml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Model::from_urdf_str(&edit(xml), &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// Body poses with every joint at 0 and the base at the origin.
pub fn neutral_poses(model: &Model) -> Vec<Isometry3<f64>> {
    poses(model, &Configuration::neutral(model))
}

pub fn poses(model: &Model, q: &Configuration) -> Vec<Isometry3<f64>> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q, &DVector::zeros(model.nv()));
    data.body_pose.clone()
}

/// Where a robot stands and how it is seen: `lift` puts its lowest point on the floor (z = 0),
/// the camera frames its bounding box from the front-right, a little above.
#[derive(Clone, Copy, Debug)]
pub struct Framing {
    pub lift: Isometry3<f64>,
    pub camera: Camera,
}

/// Vertical field of view of [`framing`]'s camera (degrees).
const FOV_DEG: f64 = 30.0;

/// The framing of `model` with every joint at 0, from its bounding box at that posture.
pub fn framing(model: &Model, meshes: &RobotMeshes) -> Framing {
    let (lo, hi) = meshes.world_bounds(model, &neutral_poses(model)).expect("the robot has visuals");
    let lift = Isometry3::translation(0.0, 0.0, -lo.z);
    let centre = Point3::from(0.5 * (lo.coords + hi.coords)) + Vector3::new(0.0, 0.0, -lo.z);
    // The distance at which the box's bounding sphere fills the height of the image.
    let radius = 0.5 * (hi - lo).norm();
    let distance = 1.02 * radius / (0.5 * FOV_DEG.to_radians()).sin();
    let towards_eye = Vector3::new(0.75, -1.0, 0.3).normalize();
    let eye = centre + towards_eye * distance;
    Framing {
        lift,
        camera: Camera { eye: eye.cast(), target: centre.cast(), up: Vector3::z(), fov_y_deg: FOV_DEG as f32 },
    }
}

/// The robot at `poses` (before the lift) on the floor at z = 0.
pub fn scene(model: &Model, poses: &[Isometry3<f64>], framing: &Framing) -> Scene {
    let lifted: Vec<Isometry3<f64>> = poses.iter().map(|p| framing.lift * p).collect();
    let mut scene = Scene { floor_height: 0.0, ..Scene::default() };
    robot_instances(model, &lifted, &mut scene.instances);
    scene
}

pub fn updating() -> bool {
    std::env::var_os("UPDATE_GOLDENS").is_some_and(|v| v != "0" && !v.is_empty())
}

pub fn golden_path(name: &str) -> PathBuf {
    root().join("tests/golden").join(format!("{name}.png"))
}

pub fn golden(name: &str) -> RgbaImage {
    let p = golden_path(name);
    match image::open(&p) {
        Ok(img) => img.to_rgba8(),
        Err(e) => panic!(
            "golden {} cannot be read ({e}); create it with UPDATE_GOLDENS=1 cargo test -p rns-render --test \
             integration robot_goldens",
            p.display()
        ),
    }
}

/// `target/` of this build (the test binary is `target/<profile>/deps/integration-*`).
fn failure_dir() -> PathBuf {
    let from_exe = std::env::current_exe().ok().and_then(|e| e.ancestors().nth(3).map(PathBuf::from));
    from_exe.unwrap_or_else(|| root().join("target")).join("visual-failures")
}

pub fn score(expected: &RgbaImage, actual: &RgbaImage) -> Comparison {
    compare(expected, actual, Tolerance::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Writes `actual` and the difference picture under `target/visual-failures/`; returns their paths.
pub fn write_failure(name: &str, expected: &RgbaImage, actual: &RgbaImage) -> String {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let a = dir.join(format!("{name}_actual.png"));
    let d = dir.join(format!("{name}_diff.png"));
    actual.save(&a).unwrap_or_else(|e| panic!("{}: {e}", a.display()));
    diff_image(expected, actual, Tolerance::default()).save(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
    format!("{} and {}", a.display(), d.display())
}

/// A fresh folder under the system's temporary folder, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "rns-render-{name}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
