//! Visual regression tests of the offscreen renderer (`rns_render`).
//!
//! Each case in [`CASES`] renders a small frame ([`SETTINGS`]: 160×120, 4× MSAA, shadows) and
//! compares it with `tests/golden/<name>.png` through `rns_render::compare` (3×3 box blur
//! of both images, a pixel is bad when a channel differs by more than 24/255, the case fails
//! when more than 0.2 % of the pixels are bad). The metric is calibrated below: it tolerates
//! sub-pixel differences (antialiasing, rounding of another GPU or driver) and fails on a 3°
//! change of RARM1 or a 1 cm camera move — `perturbed_*` tests prove both against the golden.
//!
//! * **Regenerate the goldens**: `UPDATE_GOLDENS=1 cargo test -p sandbox --test workspace visual::`
//!   (then look at the PNGs before committing them).
//! * **On failure** `target/visual-failures/<name>_actual.png` and `<name>_diff.png` (red: bad
//!   pixels, yellow: visible but tolerated) are written and their paths printed.
//! * **Adding a scene** is one line in [`CASES`]: a name and a function from the [`Fixture`]
//!   to a scene and a camera, e.g. a closed-loop frame
//!   `("closed_loop_t02_5", |f| (f.closed_loop(2.5), test_camera()))`.
//! * Needs a wgpu adapter; without a GPU install Mesa's llvmpipe:
//!   `apt-get install mesa-vulkan-drivers`.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use image::RgbaImage;
use nalgebra::{DVector, Isometry3, Point3, Vector3};
use rns_control::{forward_kinematics, Configuration, Data, Model};
use rns_render::compare::{compare, diff_image, Comparison, Tolerance};
use rns_render::{Arrow, Camera, Instance, RenderError, RenderSettings, Renderer, Scene, Shape};
use sandbox::config::{load_config, SandboxConfig};
use sandbox::overlay::{build_scene, stripe_point, FrameState, Stripe, WallGeometry};
use sandbox::scenario::{poses_at, setup};

/// Size of the compared frames: small enough for llvmpipe in CI, large enough that a 3°
/// shoulder change moves the arm by a few pixels.
const SETTINGS: RenderSettings =
    RenderSettings { width: 160, height: 120, msaa: 4, fxaa: false, shadows: true, shadow_map_size: 1024 };

/// DOF index of RARM1 (right shoulder pitch).
const RARM1: usize = 12;

type Build = fn(&Fixture) -> (Scene, Camera);

/// The regression scenes: one line each. `standing*` are the t = 0 posture of the shipped
/// config posed by forward kinematics (the perturbation tests below change them);
/// `closed_loop_*` are frames of the closed-loop Rapier run of the shipped config, built by the
/// same code as `frames/` of `sandbox` (robot, wall, reaction arrow, wiped stripe, CoM marker).
const CASES: &[(&str, Build)] = &[
    ("standing", |f| (f.standing(&f.standing_q, false), test_camera())),
    ("standing_overlays", |f| (f.standing(&f.standing_q, true), test_camera())),
    ("standing_side", |f| (f.standing(&f.standing_q, true), side_camera())),
    ("closed_loop_t00_0", |f| (f.closed_loop(0.0), test_camera())),
    ("closed_loop_t02_5", |f| (f.closed_loop(2.5), test_camera())),
    ("closed_loop_t05_0", |f| (f.closed_loop(5.0), test_camera())),
    ("closed_loop_t07_5", |f| (f.closed_loop(7.5), test_camera())),
    ("closed_loop_t10_0", |f| (f.closed_loop(10.0), test_camera())),
];

/// The camera of the goldens: behind-right of HOAP-2, a little above the head. Fixed here (not
/// the config's default camera, which users may retune) because the tolerance was calibrated
/// on this view: a quarter-pixel jitter passes, a 3° shoulder change fails.
fn test_camera() -> Camera {
    Camera {
        eye: Point3::new(-0.32, -0.81, 0.135),
        target: Point3::new(0.05, -0.02, 0.0),
        up: Vector3::z(),
        fov_y_deg: 40.0,
    }
}

/// A view from the robot's right, level with the chest: the hand on the wall in profile.
fn side_camera() -> Camera {
    Camera {
        eye: Point3::new(0.10, -0.95, 0.06),
        target: Point3::new(0.06, -0.02, -0.03),
        up: Vector3::z(),
        fov_y_deg: 40.0,
    }
}

/// Frame rate of the closed-loop frames kept for the tests (the stripe is built from them).
const FPS: f64 = 30.0;

/// The HOAP-2 model, the shipped config and its wall, placed once from the t = 0 posture (so a
/// perturbed arm moves against a wall that stays put).
pub struct Fixture {
    model: Model,
    config: SandboxConfig,
    wall: WallGeometry,
    floor_z: f64,
    /// Joint angles at t = 0 (the shipped `robot.initial_posture`), DOF order.
    pub standing_q: Vec<f64>,
    /// Right hand (RARMEE) at t = 0, world.
    hand0: Vector3<f64>,
    closed_loop: OnceLock<Vec<FrameState>>,
}

impl Fixture {
    fn new() -> Fixture {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml");
        let config = load_config(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let setup = setup(&config).unwrap_or_else(|e| panic!("{e}"));
        let standing_q = sandbox::config::Robot::load(&config).unwrap_or_else(|e| panic!("{e}")).initial_angles;
        let (_, hand0) = fk(&setup.model, &standing_q);
        Fixture {
            wall: setup.wall,
            floor_z: setup.floor_z,
            model: Model::clone(&setup.model),
            config,
            standing_q,
            hand0,
            closed_loop: OnceLock::new(),
        }
    }

    /// Body poses (world) for joint angles `joints` with the waist at the origin.
    pub fn body_poses(&self, joints: &[f64]) -> Vec<Isometry3<f64>> {
        fk(&self.model, joints).0
    }

    /// Robot at `body_poses` in front of the wall; `overlays` adds a 4 N reaction arrow at the
    /// hand, a wiped stripe on the wall and the CoM floor marker.
    pub fn scene(&self, body_poses: &[Isometry3<f64>], overlays: bool) -> Scene {
        let state = FrameState {
            t: 0.0,
            body_poses: body_poses.to_vec(),
            hand: self.hand0,
            push_force: if overlays { 4.0 } else { 0.0 },
            com: Vector3::new(0.01, 0.0, 0.0),
        };
        let stripe = if overlays {
            Stripe::from_points(
                (0..=40)
                    .map(|i| {
                        let t = i as f64 / 40.0;
                        let p = self.hand0 + Vector3::new(0.0, 0.03 * (t * std::f64::consts::TAU).sin(), -0.05 * t);
                        stripe_point(&self.wall, &p)
                    })
                    .collect(),
            )
        } else {
            Stripe::default()
        };
        let mut scene = Scene::default();
        build_scene(&self.model, &self.wall, self.floor_z, &state, &stripe, &mut scene);
        if !overlays {
            scene.floor_markers.clear();
        }
        scene
    }

    /// [`Fixture::scene`] for a static posture.
    pub fn standing(&self, joints: &[f64], overlays: bool) -> Scene {
        self.scene(&self.body_poses(joints), overlays)
    }

    /// The frame of the closed-loop run at `t` (a multiple of 1/30 s, ≤ 10 s), with the stripe
    /// wiped so far. The 10 s run is simulated once per test binary.
    pub fn closed_loop(&self, t: f64) -> Scene {
        let states = self.closed_loop.get_or_init(|| {
            let times: Vec<f64> = (0..=(10.0 * FPS) as usize).map(|k| k as f64 / FPS).collect();
            poses_at(&self.config, &times).unwrap_or_else(|e| panic!("closed loop: {e}"))
        });
        let k = (t * FPS).round() as usize;
        let stripe = Stripe::of(&self.wall, &states[..=k]);
        let mut scene = Scene::default();
        build_scene(&self.model, &self.wall, self.floor_z, &states[k], &stripe, &mut scene);
        scene
    }
}

fn fk(model: &Model, joints: &[f64]) -> (Vec<Isometry3<f64>>, Vector3<f64>) {
    let mut data = Data::new(model);
    let mut q = Configuration::neutral(model);
    q.joints = DVector::from_row_slice(joints);
    forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv()));
    let hand = model.frame_id("RARMEE").expect("RARMEE frame in hoap2.urdf");
    (data.body_pose.clone(), data.frame_pose[hand.index()].translation.vector)
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(Fixture::new)
}

/// One renderer for all tests (creating one costs ~0.5 s on llvmpipe).
fn render(scene: &Scene, camera: &Camera) -> RgbaImage {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    let r = R.get_or_init(|| {
        let r = Renderer::new(&SETTINGS).unwrap_or_else(|e| panic!("{e}"));
        eprintln!("visual tests on {}", r.adapter_info());
        Mutex::new(r)
    });
    let mut r = r.lock().unwrap_or_else(|p| p.into_inner());
    r.render(scene, camera).unwrap_or_else(|e| panic!("{e}"))
}

fn updating() -> bool {
    std::env::var_os("UPDATE_GOLDENS").is_some_and(|v| v != "0" && !v.is_empty())
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden")).join(format!("{name}.png"))
}

fn golden(name: &str) -> RgbaImage {
    let p = golden_path(name);
    match image::open(&p) {
        Ok(img) => img.to_rgba8(),
        Err(e) => panic!(
            "golden {} cannot be read ({e}); create it with UPDATE_GOLDENS=1 cargo test -p sandbox --test workspace visual::",
            p.display()
        ),
    }
}

/// `target/` of this build (the test binary is `target/<profile>/deps/visual-*`).
fn failure_dir() -> PathBuf {
    let from_exe = std::env::current_exe().ok().and_then(|e| e.ancestors().nth(3).map(PathBuf::from));
    from_exe
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target")))
        .join("visual-failures")
}

fn score(expected: &RgbaImage, actual: &RgbaImage) -> Comparison {
    compare(expected, actual, Tolerance::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn write_failure(name: &str, expected: &RgbaImage, actual: &RgbaImage) -> String {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let a = dir.join(format!("{name}_actual.png"));
    let d = dir.join(format!("{name}_diff.png"));
    actual.save(&a).unwrap_or_else(|e| panic!("{}: {e}", a.display()));
    diff_image(expected, actual, Tolerance::default()).save(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
    format!("{} and {}", a.display(), d.display())
}

#[test]
fn goldens_match() {
    let f = fixture();
    let mut failures = Vec::new();
    for (name, build) in CASES {
        let (scene, camera) = build(f);
        let actual = render(&scene, &camera);
        if updating() {
            let p = golden_path(name);
            actual.save(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            eprintln!("updated {}", p.display());
            continue;
        }
        let expected = golden(name);
        let c = score(&expected, &actual);
        eprintln!(
            "{name}: {:.4} % bad pixels (limit {:.2} %), max delta {}",
            100.0 * c.fraction,
            100.0 * c.tolerance.max_fraction,
            c.max_delta
        );
        if !c.passes() {
            let files = write_failure(name, &expected, &actual);
            eprintln!("{name}: FAILED, wrote {files}");
            failures.push(format!("{name} ({:.3} % bad; {files})", 100.0 * c.fraction));
        }
    }
    assert!(failures.is_empty(), "visual regressions: {}", failures.join("; "));
}

/// The reference the perturbation tests must fail against: the committed golden, or the fresh
/// render while goldens are being regenerated (so UPDATE_GOLDENS runs do not race the file).
fn standing_reference() -> RgbaImage {
    if updating() {
        render(&fixture().standing(&fixture().standing_q, false), &test_camera())
    } else {
        golden("standing")
    }
}

#[test]
fn perturbed_rarm1_by_3_degrees_fails_and_sub_degree_noise_passes() {
    let f = fixture();
    let reference = standing_reference();
    let mut fails_at = Vec::new();
    for deg in [0.25, 1.0, 3.0, -3.0] {
        let mut q = f.standing_q.clone();
        q[RARM1] += f64::to_radians(deg);
        let img = render(&f.standing(&q, false), &test_camera());
        let c = score(&reference, &img);
        eprintln!("RARM1 {deg:+}°: {:.4} % bad pixels, max delta {}", 100.0 * c.fraction, c.max_delta);
        if !c.passes() {
            fails_at.push(deg);
        }
    }
    assert!(
        fails_at.contains(&3.0) && fails_at.contains(&-3.0),
        "a 3° shoulder change must fail: failed only at {fails_at:?}"
    );
    assert!(!fails_at.contains(&0.25), "a 0.25° change (sub-pixel) must pass");
}

#[test]
fn camera_moved_by_1_cm_fails_and_by_0_5_mm_passes() {
    let f = fixture();
    let reference = standing_reference();
    let scene = f.standing(&f.standing_q, false);
    for axis in [Vector3::x(), Vector3::y(), Vector3::z(), -Vector3::x(), -Vector3::y(), -Vector3::z()] {
        for (dist, must_fail) in [(0.0005_f32, false), (0.01, true)] {
            let base = test_camera();
            let moved = Camera { eye: base.eye + axis * dist, target: base.target + axis * dist, ..base };
            let c = score(&reference, &render(&scene, &moved));
            eprintln!(
                "camera {:+.4} m along {:?}: {:.4} % bad pixels, max delta {}",
                dist,
                axis.as_slice(),
                100.0 * c.fraction,
                c.max_delta
            );
            assert_eq!(!c.passes(), must_fail, "camera moved {dist} m along {:?}: {c:?}", axis.as_slice());
        }
    }
}

#[test]
fn same_inputs_give_identical_pixels() {
    let (scene, camera) = CASES[1].1(fixture());
    let a = render(&scene, &camera);
    let b = render(&scene, &camera);
    assert!(a == b, "two renders of the same scene differ");
}

#[test]
fn frame_shows_robot_wall_floor_and_sky() {
    // Coarse content checks that survive any GPU: the sky (top rows) is brighter and bluer
    // than black, and the scene is not one flat colour.
    let (scene, camera) = CASES[0].1(fixture());
    let img = render(&scene, &camera);
    let top = img.get_pixel(2, 2).0;
    assert!(top[2] > 150 && top[2] >= top[0], "sky colour {top:?}");
    let distinct: std::collections::BTreeSet<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 500, "only {} distinct colours", distinct.len());
}

#[test]
fn no_backend_gives_the_install_hint() {
    let err =
        Renderer::with_backends(&SETTINGS, wgpu::Backends::empty()).err().expect("no backend cannot give an adapter");
    let msg = err.to_string();
    assert!(matches!(err, RenderError::NoAdapter { .. }), "{msg}");
    assert!(msg.contains("apt-get install mesa-vulkan-drivers"), "{msg}");
}

#[test]
fn bad_settings_and_scenes_are_errors_naming_the_field() {
    for (s, field) in [
        (RenderSettings { width: 0, ..SETTINGS }, "width"),
        (RenderSettings { msaa: 3, ..SETTINGS }, "msaa"),
        (RenderSettings { shadow_map_size: 4, ..SETTINGS }, "shadow_map_size"),
    ] {
        match Renderer::new(&s) {
            Err(RenderError::InvalidSettings { field: f, .. }) => assert_eq!(f, field),
            Err(e) => panic!("{field}: unexpected error {e}"),
            Ok(_) => panic!("{field}: accepted {s:?}"),
        }
    }
    let mut r = Renderer::new(&SETTINGS).unwrap_or_else(|e| panic!("{e}"));
    let nan_cam = Camera { fov_y_deg: f32::NAN, ..test_camera() };
    let err = r.render(&Scene::default(), &nan_cam).unwrap_err().to_string();
    assert!(err.contains("fov_y_deg"), "{err}");
    let mut scene = Scene::default();
    scene.arrows.push(Arrow {
        origin: Point3::new(0.0, f32::INFINITY, 0.0),
        vector: Vector3::x(),
        radius: 0.01,
        color: [1.0; 4],
    });
    let err = r.render(&scene, &test_camera()).unwrap_err().to_string();
    assert!(err.contains("arrows[0]"), "{err}");
}

#[test]
fn instance_buffer_grows_only_when_needed() {
    let mut r = Renderer::new(&SETTINGS).unwrap_or_else(|e| panic!("{e}"));
    let small = fixture().standing(&fixture().standing_q, true);
    let first = r.render(&small, &test_camera()).unwrap();
    let cap0 = r.instance_capacity();
    // 2000 spheres on a grid: more than the initial capacity.
    let mut big = small.clone();
    for i in 0..2000 {
        big.instances.push(Instance {
            shape: Shape::Sphere { radius: 0.004 },
            pose: Isometry3::translation(0.3 + 0.01 * (i % 40) as f32, -0.2 + 0.01 * (i / 40) as f32, -0.2),
            color: [0.2, 0.8, 0.2, 1.0],
        });
    }
    r.render(&big, &test_camera()).unwrap();
    let cap1 = r.instance_capacity();
    assert!(cap1 > cap0 && cap1 >= 2000, "{cap0} -> {cap1}");
    // Back to the small scene: same capacity, same pixels as before the big frame.
    let again = r.render(&small, &test_camera()).unwrap();
    assert_eq!(r.instance_capacity(), cap1);
    assert!(again == first, "a reused, larger buffer changed the image");
}

/// Not a check: writes every case at 640×480 and at test size to
/// `target/visual-preview/` for a human to look at
/// (`cargo test -p sandbox --test workspace visual:: -- --ignored preview`).
#[test]
#[ignore]
fn preview() {
    let dir = failure_dir().with_file_name("visual-preview");
    std::fs::create_dir_all(&dir).unwrap();
    let mut big = Renderer::new(&RenderSettings::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut frames = Vec::new();
    for (i, (name, build)) in CASES.iter().enumerate() {
        let (scene, camera) = build(fixture());
        let img = big.render(&scene, &camera).unwrap();
        img.save(dir.join(format!("{name}.png"))).unwrap();
        render(&scene, &camera).save(dir.join(format!("{name}_small.png"))).unwrap();
        frames.push((i as f64, img));
    }
    rns_render::contact_sheet(&frames, 2).save(dir.join("sheet.png")).unwrap();
    eprintln!("wrote {}", dir.display());
}

#[test]
fn tolerates_what_another_gpu_changes_but_not_a_pixel_shift() {
    // Proxies for driver differences: a 2× finer shadow map (other PCF / depth rounding) and a
    // quarter-pixel camera jitter (other rasteriser snapping and sample positions) must pass;
    // a whole-pixel shift must not. Turning MSAA off entirely is only reported (≈ 0.2 % here,
    // at the limit): far more antialiasing difference than two 4× MSAA drivers show.
    let f = fixture();
    let reference = standing_reference();
    let scene = f.standing(&f.standing_q, false);
    let base = test_camera();
    let report = |what: &str, c: &Comparison| {
        eprintln!("{what}: {:.4} % bad pixels, max delta {}", 100.0 * c.fraction, c.max_delta);
    };
    let mut fine =
        Renderer::new(&RenderSettings { shadow_map_size: 2048, ..SETTINGS }).unwrap_or_else(|e| panic!("{e}"));
    let c = score(&reference, &fine.render(&scene, &base).unwrap());
    report("shadow map 2048 instead of 1024", &c);
    assert!(c.passes(), "{c:?}");
    let mut no_msaa = Renderer::new(&RenderSettings { msaa: 1, ..SETTINGS }).unwrap_or_else(|e| panic!("{e}"));
    report("no MSAA instead of 4x", &score(&reference, &no_msaa.render(&scene, &base).unwrap()));
    // One pixel at the target distance: 2 d tan(fov/2) / height.
    let d = (base.target - base.eye).norm();
    let pixel = 2.0 * d * (0.5 * base.fov_y_deg.to_radians()).tan() / SETTINGS.height as f32;
    let right = (base.target - base.eye).cross(&base.up).normalize();
    for (px, must_pass) in [(0.25_f32, true), (1.0, false)] {
        let shift = right * (px * pixel);
        let moved = Camera { eye: base.eye + shift, target: base.target + shift, ..base };
        let c = score(&reference, &render(&scene, &moved));
        report(&format!("camera shifted {px} px sideways"), &c);
        assert_eq!(c.passes(), must_pass, "{px} px: {c:?}");
    }
}

/// The closed-loop goldens guard the motion: the frame 2.5 s earlier or later (hand 15 mm along
/// z, CoM 10 mm along y, the arrow and stripe grown or shrunk) fails against each golden.
#[test]
fn closed_loop_frames_2_5_s_apart_fail_against_each_other() {
    if updating() {
        return;
    }
    let f = fixture();
    let times = [0.0, 2.5, 5.0, 7.5, 10.0];
    let names =
        ["closed_loop_t00_0", "closed_loop_t02_5", "closed_loop_t05_0", "closed_loop_t07_5", "closed_loop_t10_0"];
    for i in 0..times.len() - 1 {
        let (a, b) = (golden(names[i]), render(&f.closed_loop(times[i + 1]), &test_camera()));
        let c = score(&a, &b);
        eprintln!("{} vs frame at {} s: {:.4} % bad pixels", names[i], times[i + 1], 100.0 * c.fraction);
        assert!(!c.passes(), "{} does not tell t = {} s apart: {c:?}", names[i], times[i + 1]);
    }
}

/// Not a check: the antialiasing comparison of docs/rendering.md. Renders the shipped view of the
/// closed-loop frame at t = 5 s at 640×480 with 4× MSAA (the old default), without
/// antialiasing, and with the shipped settings, and tiles three crops of each, enlarged 3×
/// (nearest neighbour, so the pixels are seen), into `target/visual-preview/aa_crops.png`;
/// with `UPDATE_README_IMAGES=1` also into `docs/img/aa_crops.png`
/// (`cargo test -p sandbox --test workspace visual:: -- --ignored antialiasing_crops`).
#[test]
#[ignore]
fn antialiasing_crops() {
    let f = fixture();
    let (shipped, camera) = f.config.render.renderer_settings();
    let scene = f.closed_loop(5.0);
    let variants = [
        ("4x MSAA (old default)", RenderSettings { msaa: 4, fxaa: false, ..shipped }),
        ("no antialiasing", RenderSettings { msaa: 1, fxaa: false, ..shipped }),
        (if shipped.fxaa { "FXAA (new default)" } else { "shipped settings" }, shipped),
    ];
    // Crops (x, y, w, h) of the 640×480 frame: the hand on the wall, the feet and the CoM
    // marker, the wall's edge against the floor.
    let crops = [(330, 70, 110, 90), (215, 320, 110, 90), (470, 250, 110, 90)];
    const K: u32 = 3;
    const LABEL_H: u32 = 22;
    let (cw, ch) = (110 * K, 90 * K);
    let mut sheet = RgbaImage::from_pixel(
        crops.len() as u32 * (cw + 4) + 4,
        variants.len() as u32 * (ch + LABEL_H + 4) + 4,
        image::Rgba([255, 255, 255, 255]),
    );
    for (row, (label, settings)) in variants.iter().enumerate() {
        let mut r = Renderer::new(settings).unwrap_or_else(|e| panic!("{e}"));
        let img = r.render(&scene, &camera).unwrap_or_else(|e| panic!("{e}"));
        let y0 = 4 + row as u32 * (ch + LABEL_H + 4);
        rns_render::draw_text(&mut sheet, 6, i64::from(y0 + 4), label, 2, image::Rgba([0, 0, 0, 255]));
        for (col, &(x, y, w, h)) in crops.iter().enumerate() {
            let crop = image::imageops::crop_imm(&img, x, y, w, h).to_image();
            let big = image::imageops::resize(&crop, w * K, h * K, image::imageops::FilterType::Nearest);
            let x0 = 4 + col as u32 * (cw + 4);
            image::imageops::replace(&mut sheet, &big, i64::from(x0), i64::from(y0 + LABEL_H));
        }
    }
    let dir = failure_dir().with_file_name("visual-preview");
    std::fs::create_dir_all(&dir).unwrap();
    sheet.save(dir.join("aa_crops.png")).unwrap();
    if std::env::var_os("UPDATE_README_IMAGES").is_some() {
        let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/img/aa_crops.png"));
        sheet.save(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        eprintln!("wrote {}", p.display());
    }
    eprintln!("wrote {}", dir.join("aa_crops.png").display());
}

/// Pixels of `a` and `b` (same size) that differ by more than 40/255 in some channel.
fn changed_pixels(a: &RgbaImage, b: &RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| (0..3).any(|c| p.0[c].abs_diff(q.0[c]) > 40)).count()
}

/// One 640×480 renderer with the shipped settings (the annotation tests look at what a user
/// sees, through the shipped camera).
fn render_shipped(scene: &Scene) -> RgbaImage {
    static R: OnceLock<Mutex<(Renderer, Camera)>> = OnceLock::new();
    let r = R.get_or_init(|| {
        let (settings, camera) = fixture().config.render.renderer_settings();
        Mutex::new((Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}")), camera))
    });
    let mut r = r.lock().unwrap_or_else(|p| p.into_inner());
    let camera = r.1;
    r.0.render(scene, &camera).unwrap_or_else(|e| panic!("{e}"))
}

/// The CoM marker lies between the feet, where the legs hide it from every camera behind the
/// robot: it must still show (drawn through the legs), at the test size and at the shipped one.
#[test]
fn com_marker_shows_in_every_closed_loop_frame() {
    let f = fixture();
    for t in [0.0, 2.5, 5.0, 7.5, 10.0] {
        let scene = f.closed_loop(t);
        let mut bare = scene.clone();
        bare.floor_markers.clear();
        let small = changed_pixels(&render(&scene, &test_camera()), &render(&bare, &test_camera()));
        let big = changed_pixels(&render_shipped(&scene), &render_shipped(&bare));
        eprintln!("t = {t} s: CoM marker changes {small} px at 160×120, {big} px at 640×480");
        assert!(small >= 5 && big >= 120, "CoM marker hardly visible at t = {t} s: {small} / {big} px");
    }
}

/// The reaction arrow shows whenever |f| > 0.2 N (not hidden by the hand or the forearm).
#[test]
fn reaction_arrow_shows_from_0_2_newtons() {
    let f = fixture();
    let poses = f.body_poses(&f.standing_q);
    let scene_with = |push: f64| {
        let state =
            FrameState { t: 0.0, body_poses: poses.clone(), hand: f.hand0, push_force: push, com: Vector3::zeros() };
        let mut s = Scene::default();
        build_scene(&f.model, &f.wall, f.floor_z, &state, &Stripe::default(), &mut s);
        s
    };
    let none = render_shipped(&scene_with(0.0));
    let mut last = 0;
    for push in [0.2, 0.5, 1.0, 2.0, 3.0] {
        let n = changed_pixels(&render_shipped(&scene_with(push)), &none);
        eprintln!("arrow at {push} N: {n} px changed at 640×480");
        assert!(n >= 40, "arrow at {push} N: only {n} px");
        assert!(n > last, "a longer arrow must show more: {n} px at {push} N after {last}");
        last = n;
    }
}

/// The wiped stripe shows from the first frame of the wipe (through the hand that covers it).
#[test]
fn stripe_shows_from_the_start_of_the_wipe() {
    let f = fixture();
    let states = f.closed_loop.get_or_init(|| {
        let times: Vec<f64> = (0..=(10.0 * FPS) as usize).map(|k| k as f64 / FPS).collect();
        poses_at(&f.config, &times).unwrap_or_else(|e| panic!("closed loop: {e}"))
    });
    let first = states.iter().position(|s| s.push_force > sandbox::overlay::WIPING_FORCE_N).expect("the hand presses");
    for k in [first, first + 1] {
        let scene = f.closed_loop(k as f64 / FPS);
        assert!(!scene.polylines.is_empty(), "frame {k}: no stripe");
        let mut bare = scene.clone();
        bare.polylines.clear();
        let n = changed_pixels(&render_shipped(&scene), &render_shipped(&bare));
        eprintln!("stripe at frame {k} (t = {:.3} s): {n} px changed at 640×480", k as f64 / FPS);
        assert!(n >= 20, "stripe at frame {k}: only {n} px");
    }
}

/// The shipped antialiasing (1 sample + FXAA) against the previous default, 4× MSAA, at the
/// shipped size and view: the frames must be the same by the goldens' metric. (Without any
/// antialiasing is reported for comparison.)
#[test]
fn shipped_antialiasing_looks_like_4x_msaa_at_640x480() {
    let f = fixture();
    let (shipped, camera) = f.config.render.renderer_settings();
    let mut msaa = Renderer::new(&RenderSettings { msaa: 4, fxaa: false, ..shipped }).unwrap_or_else(|e| panic!("{e}"));
    let mut none = Renderer::new(&RenderSettings { msaa: 1, fxaa: false, ..shipped }).unwrap_or_else(|e| panic!("{e}"));
    for t in [0.0, 5.0, 10.0] {
        let scene = f.closed_loop(t);
        let reference = msaa.render(&scene, &camera).unwrap();
        let c = score(&reference, &render_shipped(&scene));
        let n = score(&reference, &none.render(&scene, &camera).unwrap());
        eprintln!(
            "t = {t} s vs 4x MSAA: shipped {:.3} % bad (max delta {}), no AA {:.3} % bad (max delta {}), limit 0.2 %",
            100.0 * c.fraction,
            c.max_delta,
            100.0 * n.fraction,
            n.max_delta
        );
        assert!(c.passes(), "t = {t} s, shipped vs 4x MSAA: {c:?}");
    }
}

/// The renderer leaves out spheres that lie wholly inside another solid (`Renderer::
/// set_enclosed_spheres_drawn`): on HOAP-2 the joint and bracket spheres inside the joint
/// housings, 38 of its 90 spheres. They must change no pixel: the shipped run's frames, every
/// half second over 10 s, are bit for bit the same with them drawn.
#[test]
fn spheres_inside_solids_change_no_pixel() {
    let f = fixture();
    let (settings, camera) = f.config.render.renderer_settings();
    let mut all = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
    all.set_enclosed_spheres_drawn(true);
    for k in 0..=20 {
        let t = 0.5 * k as f64;
        let scene = f.closed_loop(t);
        let (culled, full) = (render_shipped(&scene), all.render(&scene, &camera).unwrap_or_else(|e| panic!("{e}")));
        let differing = culled.pixels().zip(full.pixels()).filter(|(a, b)| a != b).count();
        if differing > 0 {
            let path = write_failure(&format!("enclosed_spheres_t{t:04.1}"), &full, &culled);
            panic!("t = {t} s: {differing} pixels differ with the enclosed spheres drawn; {path}");
        }
    }
}

/// `sandbox` draws the frames of a run incrementally (`Renderer::set_incremental`): each frame
/// redraws only the tiles around what moved — the robot, its shadow, the arrow, the stripe —
/// and keeps the rest of the frame before. They must be bit for bit the frames a full redraw
/// gives, at the shipped settings and camera, over the first 4 s of the closed loop (the robot
/// sways; from 0.667 s on the arrow and the stripe appear and grow), and most of each frame
/// must be kept (else it saves nothing).
#[test]
fn incremental_frames_are_full_redraws_bit_for_bit() {
    let f = fixture();
    let (settings, camera) = f.config.render.renderer_settings();
    let mut inc = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
    inc.set_incremental(true);
    let frames = (4.0 * FPS) as usize;
    let mut redrawn = Vec::new();
    let mut img = RgbaImage::new(1, 1);
    let check = |k: usize, img: &RgbaImage| {
        let full = render_shipped(&f.closed_loop(k as f64 / FPS));
        let differing = img.pixels().zip(full.pixels()).filter(|(a, b)| a != b).count();
        if differing > 0 {
            let path = write_failure(&format!("incremental_frame_{k:03}"), &full, img);
            panic!("frame {k}: {differing} pixels differ from a full redraw; {path}");
        }
    };
    for k in 0..=frames {
        let scene = f.closed_loop(k as f64 / FPS);
        if inc.render_pipelined(&scene, &camera, &mut img).unwrap_or_else(|e| panic!("{e}")) {
            check(k - 1, &img);
        }
        redrawn.push(inc.last_frame_redrawn());
    }
    assert!(inc.finish_pipelined(&mut img).unwrap_or_else(|e| panic!("{e}")));
    check(frames, &img);
    let mean = redrawn[1..].iter().sum::<f32>() / frames as f32;
    let max = redrawn[1..].iter().cloned().fold(0.0, f32::max);
    eprintln!("incremental frames redrew {:.0} % of the image on average, at most {:.0} %", 100.0 * mean, 100.0 * max);
    assert_eq!(redrawn[0], 1.0, "the first frame is drawn whole");
    assert!(max < 0.6, "a frame redrew {max} of the image");
    // docs/rendering.md quotes the mean (32 %): a change that redraws more, or less, must update it.
    assert!(
        (0.29..0.35).contains(&mean),
        "the frames redrew {:.1} % of the image on average, not about 32 %",
        100.0 * mean
    );
}
