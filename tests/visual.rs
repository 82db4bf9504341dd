use nalgebra::{Isometry3, Point3, Vector3, Translation3, UnitQuaternion};
use sandbox::render::*;

fn bx(x: f32, y: f32, z: f32, hx: f32, hy: f32, hz: f32, c: [f32; 4]) -> Instance {
    Instance { shape: Shape::Box { half_extents: Vector3::new(hx, hy, hz) }, pose: Isometry3::translation(x, y, z), color: c }
}

#[test]
fn scratch() {
    let grey = [0.8, 0.8, 0.82, 1.0];
    let blue = [0.2, 0.35, 0.75, 1.0];
    let mut s = Scene::default();
    s.instances.push(bx(0.0, 0.0, 0.0, 0.04, 0.07, 0.03, grey));
    s.instances.push(bx(0.0, 0.0, 0.12, 0.05, 0.08, 0.09, blue));
    s.instances.push(Instance { shape: Shape::Sphere { radius: 0.05 }, pose: Isometry3::translation(0.0, 0.0, 0.27), color: grey });
    for y in [-0.04f32, 0.04] {
        s.instances.push(Instance { shape: Shape::Cylinder { radius: 0.022, half_length: 0.09 }, pose: Isometry3::translation(0.0, y, -0.11), color: grey });
        s.instances.push(bx(0.01, y, -0.2, 0.05, 0.03, 0.01, blue));
    }
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 1.3);
    s.instances.push(Instance { shape: Shape::Cylinder { radius: 0.018, half_length: 0.08 }, pose: Isometry3::from_parts(Translation3::new(0.08, -0.1, 0.17), rot), color: grey });
    s.instances.push(bx(0.23, 0.0, 0.1, 0.01, 0.4, 0.35, [0.85, 0.8, 0.7, 1.0]));
    s.arrows.push(Arrow { origin: Point3::new(0.16, -0.1, 0.19), vector: Vector3::new(-0.1, 0.0, 0.0), radius: 0.004, color: [0.9, 0.1, 0.1, 1.0] });
    s.polylines.push(Polyline { points: (0..20).map(|i| Point3::new(0.218, -0.15 + 0.01 * i as f32, 0.15 + 0.03 * (i as f32 * 0.5).sin())).collect(), radius: 0.004, color: [0.1, 0.7, 0.2, 1.0] });
    s.floor_markers.push(FloorMarker { xy: [0.0, 0.02], radius: 0.015, color: [0.95, 0.6, 0.0, 1.0] });
    let settings = RenderSettings::default();
    let mut r = Renderer::new(&settings).unwrap();
    println!("{}", r.adapter_info());
    let t = std::time::Instant::now();
    let img = r.render(&s, &Camera::default()).unwrap();
    println!("first {:?}", t.elapsed());
    let t = std::time::Instant::now();
    let img2 = r.render(&s, &Camera::default()).unwrap();
    println!("second {:?}", t.elapsed());
    assert_eq!(img, img2);
    img.save("/tmp/scratch.png").unwrap();
}
