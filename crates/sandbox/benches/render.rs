//! Renderer throughput at the shipped settings (`RenderSettings::default()`: 640×480, 1 sample
//! and FXAA, shadows): `draw` = render (GPU finished, no readback, so no FXAA), `end_to_end` =
//! render, read back, FXAA, PNG encode as the frames of a run are encoded (RGB, fast);
//! `end_to_end_pipelined` = the same per frame with the readback and encoding of one frame
//! overlapping the rendering of the next (`Renderer::render_pipelined`, as `frames` does).
//! Scene: HOAP-2 standing (assets/hoap2.urdf) against the wall with a force arrow, a wiped
//! stripe and the CoM marker, the default camera. Frames per second = 1 / time per iteration.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Isometry3, Point3, Vector3};
use rns_control::{forward_kinematics, Configuration, Data, Model};
use rns_render::{
    robot_instances, Arrow, Camera, FloorMarker, Instance, Polyline, RenderSettings, Renderer, Scene, Shape,
};

/// Standing posture, DOF order RLEG1..6, LLEG1..6, RARM1..4, LARM1..4 (rad).
const STANDING: [f64; 20] = [
    0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, // right leg
    0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, // left leg
    0.5, 0.2, 0.0, -1.0, // right arm, against the wall
    1.745329, 0.0, 0.0, -0.523599, // left arm, hanging
];

fn scene() -> Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf");
    let model = Model::from_urdf_file(path).expect("assets/hoap2.urdf");
    let mut data = Data::new(&model);
    let mut q = Configuration::neutral(&model);
    q.joints = DVector::from_row_slice(&STANDING);
    forward_kinematics(&model, &mut data, &q, &DVector::zeros(model.nv()));
    let hand = model.frame_id("RARMEE").expect("RARMEE frame");
    let h: Point3<f32> = Point3::from(data.frame_pose[hand.index()].translation.vector.cast());
    let mut s = Scene::default();
    robot_instances(&model, &data.body_pose, &mut s.instances);
    s.instances.push(Instance {
        shape: Shape::Box { half_extents: Vector3::new(0.01, 0.2, 0.2) },
        pose: Isometry3::translation(h.x + 0.01, h.y, h.z),
        color: [0.85, 0.82, 0.74, 1.0],
    });
    s.arrows.push(Arrow {
        origin: h + Vector3::new(0.08, 0.0, 0.0),
        vector: Vector3::new(-0.08, 0.0, 0.0),
        radius: 0.003,
        color: [0.9, 0.15, 0.1, 1.0],
    });
    s.polylines.push(Polyline {
        points: (0..=40).map(|i| Point3::new(h.x - 0.002, h.y + 0.08 * (i as f32 * 0.157).sin(), h.z)).collect(),
        radius: 0.003,
        color: [0.1, 0.6, 0.9, 1.0],
    });
    s.floor_markers.push(FloorMarker { xy: [0.0, 0.0], radius: 0.012, color: [0.95, 0.6, 0.0, 1.0] });
    s
}

/// The PNG encoding of `sandbox::video::write_frame_png` (RGB, fast compression, Sub
/// filter), into memory so the disk does not enter the timing.
fn encode_png_fast(img: &image::RgbaImage, png: &mut Vec<u8>) -> usize {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    png.clear();
    let rgb: Vec<u8> = img.as_raw().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    PngEncoder::new_with_quality(&mut *png, CompressionType::Fast, FilterType::Sub)
        .write_image(&rgb, img.width(), img.height(), image::ExtendedColorType::Rgb8)
        .expect("png");
    png.len()
}

fn bench(c: &mut Criterion) {
    let settings = RenderSettings::default();
    let mut r = match Renderer::new(&settings) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    eprintln!("adapter: {}", r.adapter_info());
    let scene = scene();
    let camera = Camera::default();
    let mut group = c.benchmark_group("render_640x480_shipped");
    group.sample_size(30);
    group.bench_function("draw", |b| b.iter(|| r.draw(&scene, &camera).expect("draw")));
    let mut img = image::RgbaImage::new(settings.width, settings.height);
    let mut png = Vec::with_capacity(1 << 20);
    group.bench_function("end_to_end", |b| {
        b.iter(|| {
            r.render_into(&scene, &camera, &mut img).expect("render");
            encode_png_fast(&img, &mut png)
        })
    });
    // The frame pipeline of a run: frame k is read back and encoded while k + 1 renders.
    let mut r2 = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
    group.bench_function("end_to_end_pipelined", |b| {
        b.iter(|| {
            if r2.render_pipelined(&scene, &camera, &mut img).expect("render") {
                encode_png_fast(&img, &mut png);
            }
            png.len()
        })
    });
    group.finish();

    // Where the time goes (same scene and camera).
    let mut group = c.benchmark_group("render_640x480_variants");
    group.sample_size(10);
    // The full matrix (MSAA × FXAA × shadows, shadow-map sizes, PNG levels) with picture
    // differences is `--bench render_costs`; here the old default for comparison.
    for (name, s) in [
        ("no_shadows", RenderSettings { shadows: false, ..settings }),
        ("msaa4_no_fxaa_old_default", RenderSettings { msaa: 4, fxaa: false, ..settings }),
    ] {
        let mut r = Renderer::new(&s).unwrap_or_else(|e| panic!("{e}"));
        group.bench_function(format!("{name}_end_to_end"), |b| {
            b.iter(|| {
                r.render_into(&scene, &camera, &mut img).expect("render");
                encode_png_fast(&img, &mut png)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
