//! The wall the right hand wipes: settings and the virtual spring-damper law.

/// How the wall pushes back on the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallModel {
    /// A virtual spring-damper on the hand point along −x while it is past the face
    /// ([`spring_push`]); the hand has no collider, so Rapier makes no wall contact.
    Spring,
    /// A Rapier contact between a ball collider on the hand (radius [`HAND_RADIUS`], its front
    /// point at the hand frame) and the wall's cuboid collider; frictionless, the force comes
    /// from the contact solver.
    RapierContact,
}

/// Radius of the hand ball of [`WallModel::RapierContact`], m: the hand sphere of the URDF
/// visuals, whose front point is the hand frame `RARMEE`.
pub const HAND_RADIUS: f64 = 0.015;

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
}
