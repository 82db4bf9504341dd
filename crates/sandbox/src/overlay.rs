//! What a video frame shows besides the robot, and where: the wall, the wall's reaction on the
//! hand as an arrow, the wiped stripe on the wall face and the CoM's ground projection. The
//! frame pipeline ([`crate::video`]) and the Rerun recording (`output::rerun`) both draw them
//! from here, so the two show the same geometry.

use nalgebra::{Isometry3, Point3, Vector3};
use rns_control::Model;
use rns_render::{robot_instances, Arrow, FloorMarker, Instance, Polyline, Scene, Shape};

/// Arrow length per newton of hand force, m/N (3 N → 9 cm, 0.2 N → 6 mm).
pub const ARROW_M_PER_N: f64 = 0.03;
/// Height of the reaction arrow above the contact point, m: clear of the hand (a 15 mm sphere
/// behind the contact point) and of the forearm below it, which would otherwise hide it.
pub const ARROW_LIFT_M: f64 = 0.026;
/// Push force above which the hand counts as wiping (for the stripe), N.
pub const WIPING_FORCE_N: f64 = 0.05;
/// Spacing of the stored stripe points, m. The hand moves about 0.2 mm per frame: storing every
/// frame's point would draw hundreds of overlapping tube pieces for a 60 mm path.
pub const STRIPE_STEP_M: f64 = 0.002;

/// The wall as drawn: its face plane and extent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallGeometry {
    /// x of the face the hand touches, m.
    pub face_x: f64,
    /// Thickness along +x behind the face, m.
    pub thickness: f64,
    /// Centre of the face (y, z), m.
    pub center_yz: [f64; 2],
    /// Extent (width along y, height along z), m.
    pub size: [f64; 2],
}

/// What the simulation knows at a frame instant.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameState {
    /// Simulated time, s.
    pub t: f64,
    /// World pose of every model body.
    pub body_poses: Vec<Isometry3<f64>>,
    /// Right-hand point (frame `RARMEE`), m.
    pub hand: Vector3<f64>,
    /// Push force of the hand on the wall along +x, N.
    pub push_force: f64,
    /// Centre of mass, m.
    pub com: Vector3<f64>,
}

/// The wiped path so far: the hand points on the wall face while the hand presses
/// (push > [`WIPING_FORCE_N`]), one run per continuous press, points about [`STRIPE_STEP_M`]
/// apart (less at most the hand's motion between two frames) and the last one at the hand.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stripe {
    runs: Vec<Vec<Point3<f32>>>,
    pressing: bool,
}

impl Stripe {
    /// Adds the hand point of `state` if the hand presses.
    pub fn record(&mut self, wall: &WallGeometry, state: &FrameState) {
        if state.push_force <= WIPING_FORCE_N {
            self.pressing = false;
            return;
        }
        let p = stripe_point(wall, &state.hand);
        if !self.pressing {
            self.runs.push(Vec::new());
            self.pressing = true;
        }
        let Some(run) = self.runs.last_mut() else { return };
        let n = run.len();
        // The last point follows the hand until it is a step away from the one before.
        if n >= 2 && (run[n - 2] - p).norm() < STRIPE_STEP_M as f32 {
            run[n - 1] = p;
        } else {
            run.push(p);
        }
    }

    /// The runs of points (each run is drawn as one tube).
    pub fn runs(&self) -> &[Vec<Point3<f32>>] {
        &self.runs
    }

    /// A stripe of one run through `points` (tests, pictures).
    pub fn from_points(points: Vec<Point3<f32>>) -> Stripe {
        Stripe { runs: vec![points], pressing: false }
    }

    /// The stripe of the frames `states` (in time order).
    pub fn of<'a>(wall: &WallGeometry, states: impl IntoIterator<Item = &'a FrameState>) -> Stripe {
        let mut s = Stripe::default();
        for st in states {
            s.record(wall, st);
        }
        s
    }
}

/// Colour of the reaction arrow.
pub const ARROW_COLOR: [f32; 4] = [0.85, 0.15, 0.1, 1.0];
/// Colour of the wiped stripe.
pub const STRIPE_COLOR: [f32; 4] = [0.1, 0.45, 0.9, 1.0];
/// Colour of the CoM floor marker (a disc of 15 mm radius).
pub const COM_MARKER_COLOR: [f32; 4] = [1.0, 0.82, 0.1, 1.0];

/// Builds the scene of one frame into `scene` (cleared first): the wall, the robot, the
/// wall's reaction on the hand as an arrow just above the contact point, the wiped stripe on
/// the wall face and the CoM's ground projection. The arrow, the stripe and the marker are
/// annotations: where the robot hides them they show through it (see [`Scene`]).
pub fn build_scene(
    model: &Model,
    wall: &WallGeometry,
    floor_z: f64,
    state: &FrameState,
    stripe: &Stripe,
    scene: &mut Scene,
) {
    scene.instances.clear();
    scene.arrows.clear();
    scene.polylines.clear();
    scene.floor_markers.clear();
    scene.floor_height = floor_z as f32;
    let wall_center = Vector3::new(wall.face_x + 0.5 * wall.thickness, wall.center_yz[0], wall.center_yz[1]);
    scene.instances.push(Instance {
        shape: Shape::Box {
            half_extents: nalgebra::Vector3::new(0.5 * wall.thickness, 0.5 * wall.size[0], 0.5 * wall.size[1]).cast(),
        },
        pose: Isometry3::translation(wall_center.x, wall_center.y, wall_center.z).cast(),
        color: [0.78, 0.80, 0.86, 1.0],
    });
    robot_instances(model, &state.body_poses, &mut scene.instances);
    if state.push_force > 1e-3 {
        // The wall's reaction on the hand points along −x: drawn from the wall face towards the
        // robot, just above the hand, so that neither the hand nor the forearm hides it.
        let len = state.push_force * ARROW_M_PER_N;
        let tail = Vector3::new(wall.face_x, state.hand.y, state.hand.z + ARROW_LIFT_M);
        scene.arrows.push(Arrow {
            origin: Point3::from(tail).cast(),
            vector: Vector3::new(-len, 0.0, 0.0).cast(),
            radius: 0.004,
            color: ARROW_COLOR,
        });
    }
    for run in stripe.runs() {
        scene.polylines.push(Polyline { points: run.clone(), radius: 0.005, color: STRIPE_COLOR });
    }
    let xy = [state.com.x as f32, state.com.y as f32];
    scene.floor_markers.push(FloorMarker { xy, radius: 0.015, color: COM_MARKER_COLOR });
}

/// Where a stripe point lies: on the wall face, a hair in front so it is not hidden by the wall.
pub fn stripe_point(wall: &WallGeometry, hand: &Vector3<f64>) -> Point3<f32> {
    Point3::new((wall.face_x - 0.002) as f32, hand.y as f32, hand.z as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stripe_points_are_spaced_and_end_at_the_hand() {
        let wall = WallGeometry { face_x: 0.2, thickness: 0.02, center_yz: [0.0, 0.0], size: [0.4, 0.4] };
        let state = |z: f64, push: f64| FrameState {
            t: 0.0,
            body_poses: Vec::new(),
            hand: Vector3::new(0.2, 0.0, z),
            push_force: push,
            com: Vector3::zeros(),
        };
        let mut s = Stripe::default();
        s.record(&wall, &state(0.0, 0.01)); // not pressing yet
        assert!(s.runs().is_empty());
        for i in 0..=100 {
            s.record(&wall, &state(0.0002 * i as f64, 1.0)); // 20 mm in 0.2 mm steps
        }
        let run = &s.runs()[0];
        // A point is fixed when the next one would be a step away from the one before it: the
        // fixed points are a step apart less at most one sample's motion (0.2 mm).
        assert_eq!(run.len(), 12, "about every 2 mm plus the live end: {run:?}");
        assert!((run.last().unwrap().z - 0.02).abs() < 1e-6, "ends at the hand");
        for w in run.windows(2).take(run.len() - 2) {
            let d = (w[1] - w[0]).norm();
            assert!(d <= STRIPE_STEP_M as f32 + 1e-6 && d >= (STRIPE_STEP_M - 0.0002) as f32 - 1e-6, "{d}");
        }
        // Lifting the hand ends the run; pressing again starts another.
        s.record(&wall, &state(0.03, 0.0));
        s.record(&wall, &state(0.05, 1.0));
        assert_eq!(s.runs().len(), 2);
        assert_eq!(s.runs()[1].len(), 1, "a new press is one point (drawn as a dot)");
    }
}
