//! The real humanoids standing (every joint at 0, the lowest sole on the floor), drawn from
//! their STL visuals and compared with `tests/golden/<robot>_standing.png` by the goldens'
//! metric (`rns_render::compare`: 3×3 blur, a channel off by more than 24/255 is bad, at most
//! 0.2 % bad pixels). Two wrong frames prove that the metric sees what matters: Talos with its
//! mirrored right arm and leg drawn unmirrored, and G1 with one mesh file missing, both fail.

use std::collections::BTreeSet;

use image::RgbaImage;
use rns_control::{Geometry, Model};
use rns_render::{RenderSettings, Renderer, RobotMeshes};

use crate::support::{self, Framing};

/// The goldens' frames: portrait, for a standing robot; 4× MSAA and a 1024² shadow map as the
/// workspace's goldens.
const SETTINGS: RenderSettings =
    RenderSettings { width: 240, height: 320, msaa: 4, fxaa: false, shadows: true, shadow_map_size: 1024 };

/// Distinct mesh URIs of `model`'s visuals.
fn mesh_uris(model: &Model) -> BTreeSet<&str> {
    model
        .bodies()
        .iter()
        .flat_map(|b| &b.visuals)
        .filter_map(|v| match &v.geometry {
            Geometry::Mesh { filename, .. } => Some(filename.as_str()),
            _ => None,
        })
        .collect()
}

/// `model` standing, framed by `framing`, drawn by a renderer that loaded its meshes.
fn render_standing(model: &Model, framing: &Framing) -> (RgbaImage, Renderer) {
    let mut r = Renderer::with_robot(&SETTINGS, model, None).unwrap_or_else(|e| panic!("{e}"));
    let scene = support::scene(model, &support::neutral_poses(model), framing);
    let img = r.render(&scene, &framing.camera).unwrap_or_else(|e| panic!("{e}"));
    (img, r)
}

/// Renders `model` standing and compares it with golden `name` (or writes it, when updating).
fn check_golden(name: &str, model: &Model) {
    let meshes = RobotMeshes::load(model, None);
    let not_drawn: Vec<&String> = meshes.warnings().iter().filter(|w| w.contains("not drawn")).collect();
    assert!(not_drawn.is_empty(), "{name}: every mesh visual loads: {not_drawn:#?}");
    assert_eq!(meshes.file_count(), mesh_uris(model).len(), "{name}: one mesh per distinct file");
    let framing = support::framing(model, &meshes);
    let t0 = std::time::Instant::now();
    let (actual, r) = render_standing(model, &framing);
    eprintln!(
        "{name}: {} mesh files, {} triangles a frame, rendered in {:.2} s with the renderer's set-up, on {}",
        meshes.file_count(),
        meshes.triangle_count(),
        t0.elapsed().as_secs_f64(),
        r.adapter_info()
    );
    for w in r.warnings() {
        eprintln!("{name}: warning: {w}");
    }
    if support::updating() {
        let p = support::golden_path(name);
        actual.save(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        eprintln!("updated {}", p.display());
        return;
    }
    let expected = support::golden(name);
    let c = support::score(&expected, &actual);
    eprintln!(
        "{name}: {:.4} % bad pixels (limit {:.2} %), max delta {}",
        100.0 * c.fraction,
        20.0 / 100.0,
        c.max_delta
    );
    if !c.passes() {
        let files = support::write_failure(name, &expected, &actual);
        panic!("{name}: {:.3} % bad pixels against the golden; wrote {files}", 100.0 * c.fraction);
    }
}

/// What a wrong frame is compared with: the committed golden, or the fresh render while goldens
/// are being regenerated (so that an update does not race the file).
fn reference(name: &str, model: &Model, framing: &Framing) -> RgbaImage {
    if support::updating() {
        render_standing(model, framing).0
    } else {
        support::golden(name)
    }
}

#[test]
fn g1_standing_matches_its_golden() {
    check_golden("g1_standing", &support::load(&support::g1_urdf()));
}

#[test]
fn talos_standing_matches_its_golden() {
    check_golden("talos_standing", &support::load(&support::talos_urdf()));
}

/// Talos's right arm and leg are its left ones mirrored (`scale="1 -1 1"`): drawn unmirrored,
/// they stand on the wrong side of their joints and are wound the wrong way.
#[test]
fn talos_with_its_mirrored_limbs_unmirrored_fails_the_golden() {
    let path = support::talos_urdf();
    let model = support::load(&path);
    let framing = support::framing(&model, &RobotMeshes::load(&model, None));
    let unmirrored = support::load_edited(&path, |xml| {
        xml.replace("scale=\"1 -1 1\"", "scale=\"1 1 1\"").replace("scale=\"1 -1.0 1\"", "scale=\"1 1.0 1\"")
    });
    let (wrong, _) = render_standing(&unmirrored, &framing);
    let c = support::score(&reference("talos_standing", &model, &framing), &wrong);
    eprintln!("Talos unmirrored: {:.3} % bad pixels, max delta {}", 100.0 * c.fraction, c.max_delta);
    assert!(!c.passes(), "the unmirrored right limbs must fail the golden: {c:?}");
}

/// G1 with its left knee's mesh file missing: the visual is reported, not drawn, and the frame
/// fails the golden.
#[test]
fn g1_with_a_mesh_file_missing_fails_the_golden() {
    let path = support::g1_urdf();
    let model = support::load(&path);
    let framing = support::framing(&model, &RobotMeshes::load(&model, None));
    let missing =
        support::load_edited(&path, |xml| xml.replace("meshes/left_knee_link.STL", "meshes/no_such_knee.STL"));
    let (wrong, r) = render_standing(&missing, &framing);
    for w in r.warnings() {
        eprintln!("{w}");
    }
    assert_eq!(r.warnings().len(), 1, "only the missing file: {:#?}", r.warnings());
    let w = r.warnings().iter().find(|w| w.contains("not drawn")).expect("a warning for the missing file");
    assert!(w.contains("no_such_knee.STL") && w.contains("left_knee_link"), "{w}");
    let c = support::score(&reference("g1_standing", &model, &framing), &wrong);
    eprintln!("G1 without its left knee: {:.3} % bad pixels, max delta {}", 100.0 * c.fraction, c.max_delta);
    assert!(!c.passes(), "a missing knee must fail the golden: {c:?}");
}
