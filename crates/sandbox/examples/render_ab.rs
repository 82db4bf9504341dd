//! TEMPORARY A/B harness (to be deleted): alternates renderer variants chosen by SBX_* env vars.
use nalgebra::{DVector, Isometry3, Point3, Vector3};
use rns_control::{forward_kinematics, Configuration, Data, Model};
use sandbox::render::{
    robot_instances, Arrow, Camera, FloorMarker, Instance, Polyline, RenderSettings, Renderer, Scene, Shape,
};
use std::time::Instant;
const STANDING: [f64; 20] = [
    0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.5, 0.2, 0.0, -1.0,
    1.745329, 0.0, 0.0, -0.523599,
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
fn main() {
    // args: list of variants, each "VAR1=1,VAR2=0" or "base"
    let variants: Vec<String> = std::env::args().skip(1).collect();
    let scene = scene();
    let camera = Camera::default();
    let settings = RenderSettings::default();
    let mut rs = Vec::new();
    for v in &variants {
        for kv in v.split(',') {
            if let Some((k, val)) = kv.split_once('=') {
                std::env::set_var(k, val);
            }
        }
        let mut st = settings;
        if v.contains("MSAA1") {
            st.msaa = 1;
        }
        if v.contains("SM512") {
            st.shadow_map_size = 512;
        }
        let mut r = Renderer::new(&st).unwrap();
        let img = r.render(&scene, &camera).unwrap();
        img.save(format!("/tmp/ab_{}.png", v.replace([',', '='], "_"))).unwrap();
        rs.push(r);
        for kv in v.split(',') {
            if let Some((k, _)) = kv.split_once('=') {
                std::env::remove_var(k);
            }
        }
    }
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); rs.len()];
    let mut img = image::RgbaImage::new(settings.width, settings.height);
    for _round in 0..4 {
        for (i, r) in rs.iter_mut().enumerate() {
            for _ in 0..10 {
                let t = Instant::now();
                r.render_into(&scene, &camera, &mut img).unwrap();
                times[i].push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    for (v, t) in variants.iter().zip(times.iter_mut()) {
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!("{v:40} min {:6.2} p25 {:6.2} med {:6.2} ms", t[0], t[t.len() / 4], t[t.len() / 2]);
    }
}
