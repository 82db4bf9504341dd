//! The wall the right hand wipes: settings, the virtual spring-damper law and the hand–wall
//! friction (Coulomb, with an elasto-plastic stiction model on the spring wall).

use nalgebra::{Vector2, Vector3};

/// How the wall pushes back on the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallModel {
    /// A virtual spring-damper on the hand point along −x while it is past the face
    /// ([`spring_push`]); the hand has no collider, so Rapier makes no wall contact.
    Spring,
    /// A Rapier contact between a ball collider on the hand (radius
    /// [`PlantFrames::hand_radius`](crate::PlantFrames::hand_radius), its front point at the hand
    /// frame) and the wall's cuboid collider; the force comes from the contact solver, with
    /// Rapier's own Coulomb friction (coefficient [`WallSettings::friction`]).
    RapierContact,
}

/// The wall: a kinematic Rapier body with a cuboid collider whose face (perpendicular to x,
/// facing −x, towards the robot) is at `x = x_hand(0) + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct WallSettings {
    /// Build the wall at all. Without it the hand force is always zero.
    pub enabled: bool,
    /// Face position beyond the right hand's x at t = 0, m (0 = touching, > 0 = in front).
    pub offset: f64,
    /// Spring stiffness of [`WallModel::Spring`], N/m.
    pub stiffness: f64,
    /// Damping of [`WallModel::Spring`] on the penetration rate, N·s/m.
    pub damping: f64,
    /// Contact model.
    pub model: WallModel,
    /// Half extents of the wall cuboid `[x (half thickness), y, z]`, m; centred in y and z on
    /// the hand at t = 0.
    pub half_extents: [f64; 3],
    /// Coulomb friction coefficient μ between the hand and the wall (0 = frictionless, the
    /// paper's wall). Spring model: [`friction_update`]; contact model: the colliders' friction.
    pub friction: f64,
    /// Stiffness `k_t` of the spring model's stiction spring (hand point to its anchor on the
    /// wall), N/m: the hand sticks while `|k_t (p − a) + c_t v| ≤ μ F_n`.
    pub friction_stiffness: f64,
    /// Damping `c_t` of the stiction spring, N·s/m.
    pub friction_damping: f64,
}

impl Default for WallSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            offset: 0.0,
            stiffness: 1000.0,
            damping: 5.0,
            model: WallModel::Spring,
            half_extents: [0.01, 0.2, 0.2],
            friction: 0.0,
            friction_stiffness: 10_000.0,
            friction_damping: 20.0,
        }
    }
}

/// The push force of the hand on the wall, N (≥ 0, along +x), for a hand point at `x` moving
/// at `xdot` and a face at `face_x`: `k·δ + c·δ̇` with the penetration `δ = x − face_x`, zero
/// while `δ ≤ 0`, and clamped at zero so that the wall never pulls the hand (a damper leaving
/// the wall faster than `k δ / c` would otherwise make the force negative).
#[inline]
pub fn spring_push(x: f64, xdot: f64, face_x: f64, stiffness: f64, damping: f64) -> f64 {
    let depth = x - face_x;
    if depth <= 0.0 {
        return 0.0;
    }
    (stiffness * depth + damping * xdot).max(0.0)
}

/// What the hand–wall contact did over the last step, as a plant reports it
/// ([`Plant::wall_contact`](crate::Plant::wall_contact)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallContact {
    /// The hand touches the wall (a normal force > 0).
    pub touching: bool,
    /// Friction force of the wall **on the hand**, world axes, N (in the wall plane: x = 0).
    pub friction: Vector3<f64>,
    /// Velocity of the hand's sliding over the wall, world axes, m/s (in the wall plane; zero
    /// while it sticks).
    pub slip_velocity: Vector3<f64>,
    /// Touching, with friction (μ > 0), and sticking: the friction force is inside the cone
    /// `|f_t| < μ F_n`. False while sliding, off the wall, or on a frictionless wall.
    pub sticking: bool,
}

/// The state of the spring model's friction: the anchor point `a` on the wall plane `(y, z)`
/// where the hand stuck, `None` while the hand is off the wall (it sticks where it touches).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrictionAnchor(pub Option<Vector2<f64>>);

/// One step of the spring wall's friction (an elasto-plastic stiction model, solved by return
/// mapping): the hand point at `p = (y, z)` on the wall plane, moving at `v`, pressed with the
/// normal force `normal` (N, ≥ 0), with the anchor `anchor` of the last step. Returns the
/// friction force on the hand `(f_y, f_z)` and whether it sticks, and moves the anchor; `dt` is
/// the step, for the slip velocity (`(a⁺ − a) / dt`, also returned).
///
/// - Off the wall (`normal ≤ 0`) or frictionless (`mu = 0`): no force, the anchor is dropped;
///   a frictionless contact slides with the hand's velocity.
/// - Trial force `f = −k_t (p − a) − c_t v` (the stiction spring to the anchor). Inside the
///   Coulomb cone `|f| ≤ μ F_n`: the hand sticks, the anchor stays.
/// - Outside: the hand slides. The force is returned to the cone, `f = μ F_n f/|f|` (it opposes
///   the spring's stretch and the velocity), and the anchor moves to `a⁺ = p + f / k_t`, where
///   the spring carries exactly that force: the backward-Euler (implicit) update of the slip,
///   so the anchor never overshoots and the force never flips sign within a stroke. The sign
///   changes only when the hand reverses and the spring unloads through zero, continuously.
pub fn friction_update(
    anchor: &mut FrictionAnchor,
    p: Vector2<f64>,
    v: Vector2<f64>,
    normal: f64,
    settings: &WallSettings,
    dt: f64,
) -> (Vector2<f64>, Vector2<f64>, bool) {
    let mu = settings.friction;
    if normal <= 0.0 {
        anchor.0 = None;
        return (Vector2::zeros(), Vector2::zeros(), false);
    }
    if mu == 0.0 {
        anchor.0 = None;
        return (Vector2::zeros(), v, false);
    }
    let a = *anchor.0.get_or_insert(p);
    let (k, c) = (settings.friction_stiffness, settings.friction_damping);
    let trial = -(p - a) * k - v * c;
    let cap = mu * normal;
    let size = trial.norm();
    if size <= cap {
        return (trial, Vector2::zeros(), true);
    }
    let f = trial * (cap / size);
    let moved = p + f / k;
    anchor.0 = Some(moved);
    (f, (moved - a) / dt, false)
}

/// The spring wall's whole force on the hand at one state, as both plants apply it: the normal
/// push of [`spring_push`] at the hand point `p` moving at `v` (world axes), and the friction of
/// [`friction_update`] in the wall plane (which moves `anchor`). Returns the force of the hand
/// **on the wall** `(push, −f_y, −f_z)` (what a wrist sensor reads; `Plant::hand_push_force`)
/// and the contact's report.
pub fn spring_wall_force(
    anchor: &mut FrictionAnchor,
    p: Vector3<f64>,
    v: Vector3<f64>,
    face_x: f64,
    settings: &WallSettings,
    dt: f64,
) -> (Vector3<f64>, WallContact) {
    let push = spring_push(p.x, v.x, face_x, settings.stiffness, settings.damping);
    let tangent = |x: Vector3<f64>| Vector2::new(x.y, x.z);
    let (f, slip, sticking) = friction_update(anchor, tangent(p), tangent(v), push, settings, dt);
    // (−0 would print as "-0.0" in the logs of a frictionless run.)
    let on_wall = if f == Vector2::zeros() { Vector3::new(push, 0.0, 0.0) } else { Vector3::new(push, -f.x, -f.y) };
    let contact = WallContact {
        touching: push > 0.0,
        friction: Vector3::new(0.0, f.x, f.y),
        slip_velocity: Vector3::new(0.0, slip.x, slip.y),
        sticking,
    };
    (on_wall, contact)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_law() {
        // Outside the wall: nothing, whatever the speed.
        assert_eq!(spring_push(0.19, 1.0, 0.2, 1000.0, 5.0), 0.0);
        assert_eq!(spring_push(0.2, 1.0, 0.2, 1000.0, 5.0), 0.0);
        // 2 mm in, at rest: k δ = 2 N (rounding of 0.202 - 0.2 only).
        assert!((spring_push(0.202, 0.0, 0.2, 1000.0, 5.0) - 2.0).abs() < 1e-12);
        // Moving in at 0.1 m/s adds c δ̇ = 0.5 N.
        assert!((spring_push(0.202, 0.1, 0.2, 1000.0, 5.0) - 2.5).abs() < 1e-12);
        // Leaving fast: k δ + c δ̇ = 2 - 5 < 0 is clamped to 0.
        assert_eq!(spring_push(0.202, -1.0, 0.2, 1000.0, 5.0), 0.0);
    }

    fn rough(mu: f64) -> WallSettings {
        WallSettings { friction: mu, ..WallSettings::default() }
    }

    /// Stick inside the cone (the spring force, anchor kept), slide outside it (the force on the
    /// cone, opposing the stretch, the anchor moved to where the spring carries it).
    #[test]
    fn friction_sticks_inside_the_cone_and_slides_outside() {
        let w = rough(0.3);
        let mut a = FrictionAnchor::default();
        // First touch: the anchor is where the hand is, no force at rest.
        let (f, s, stick) = friction_update(&mut a, Vector2::new(0.0, 0.1), Vector2::zeros(), 3.0, &w, 1e-3);
        assert!(stick && f == Vector2::zeros() && s == Vector2::zeros());
        // 0.05 mm up: k_t δ = 0.5 N < μ F_n = 0.9 N, sticks.
        let (f, _, stick) = friction_update(&mut a, Vector2::new(0.0, 0.10005), Vector2::zeros(), 3.0, &w, 1e-3);
        assert!(stick && (f.y + 0.5).abs() < 1e-9 && f.x == 0.0, "{f}");
        // 0.2 mm up: 2 N > 0.9 N: slides, force −0.9 N along z, anchor 0.09 mm below the hand.
        let (f, slip, stick) = friction_update(&mut a, Vector2::new(0.0, 0.1002), Vector2::zeros(), 3.0, &w, 1e-3);
        assert!(!stick && (f.y + 0.9).abs() < 1e-12, "{f}");
        let anchor = a.0.unwrap();
        assert!((anchor.y - (0.1002 - 0.9 / 1e4)).abs() < 1e-15);
        assert!((slip.y - (anchor.y - 0.1) / 1e-3).abs() < 1e-9);
        // Off the wall: nothing, anchor dropped.
        let (f, _, stick) = friction_update(&mut a, Vector2::new(0.0, 0.2), Vector2::zeros(), 0.0, &w, 1e-3);
        assert!(!stick && f == Vector2::zeros() && a.0.is_none());
        // Frictionless: nothing, the hand slides with its velocity.
        let (f, slip, stick) =
            friction_update(&mut a, Vector2::zeros(), Vector2::new(0.0, 1.0), 3.0, &rough(0.0), 1e-3);
        assert!(!stick && f == Vector2::zeros() && slip.y == 1.0 && a.0.is_none());
    }

    /// A hand dragged at a constant 10 mm/s (diagonally, in y and z) under 3.1 N: after the give of
    /// the stiction spring it slides with exactly `μ F_n` against its velocity at every step, the
    /// anchor trails it by `μ F_n / k_t` and slides at the hand's speed; stopped, it sticks at once
    /// and the force stays where the spring holds it.
    #[test]
    fn a_hand_dragged_at_constant_speed_feels_mu_fn_against_its_velocity() {
        let (w, dt, fn_) = (rough(0.3), 1e-3, 3.1);
        let v = Vector2::new(0.006, 0.008);
        let dir = v / v.norm();
        let mut a = FrictionAnchor::default();
        let mut p = Vector2::new(0.01, 0.02);
        let mut sliding_from = None;
        for k in 0..1000 {
            let (f, slip, stick) = friction_update(&mut a, p, v, fn_, &w, dt);
            assert!(f.norm() <= 0.3 * fn_ * (1.0 + 1e-12), "step {k}: outside the cone");
            if !stick {
                sliding_from.get_or_insert(k);
                assert!((f + dir * (0.3 * fn_)).norm() < 1e-12, "step {k}: {f}");
                if k > sliding_from.unwrap() + 1 {
                    assert!((slip - v).norm() < 1e-9, "step {k}: slip {slip}");
                    let lag = (p - a.0.unwrap()).dot(&dir);
                    assert!((lag - 0.3 * fn_ / w.friction_stiffness).abs() < 1e-12, "step {k}: lag {lag}");
                }
            }
            p += v * dt;
        }
        // It sticks while k_t |v| t + c_t |v| ≤ μ F_n: the first 7.3 ms at 10 mm/s.
        assert_eq!(sliding_from, Some(8));
        // Stopped (the last position, less one step's give back): sticks, and the spring still
        // pulls back with nearly the cone's force, k_t (μ F_n / k_t − |v| dt) = 0.83 N.
        let (f, slip, stick) = friction_update(&mut a, p - v * (2.0 * dt), Vector2::zeros(), fn_, &w, dt);
        assert!(stick && slip == Vector2::zeros() && (f.dot(&dir) + 0.83).abs() < 1e-9, "{f}");
    }
}
