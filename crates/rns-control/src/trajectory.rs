//! Quintic trajectories: one segment ([`Quintic`]), a chain of segments for one axis
//! ([`PiecewiseQuintic`], alias [`Timeline`]) and three chained axes ([`Axes3`]).
//!
//! The paper's task references (section 4: CoM sway, hand motion, hand force) are fifth-order
//! polynomials: fixing position, velocity and acceleration at both ends makes the reference
//! acceleration continuous, so the feed-forward terms of eqs. (8) and (11) have no jumps.
//!
//! Evaluation is allocation free: a binary search over the segment end times, then Horner's rule.

use nalgebra::Vector3;
use thiserror::Error;

/// Position, velocity and acceleration of one axis at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Value (m, rad or N, depending on the axis).
    pub position: f64,
    /// First time derivative.
    pub velocity: f64,
    /// Second time derivative.
    pub acceleration: f64,
}

impl Sample {
    /// A value at rest (zero velocity and acceleration).
    pub const fn at_rest(position: f64) -> Self {
        Self { position, velocity: 0.0, acceleration: 0.0 }
    }
}

/// Position, velocity and acceleration of three axes (world axes) at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample3 {
    /// Value per axis.
    pub position: Vector3<f64>,
    /// First time derivative per axis.
    pub velocity: Vector3<f64>,
    /// Second time derivative per axis.
    pub acceleration: Vector3<f64>,
}

/// Why a segment or a chain of segments was refused.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum TrajectoryError {
    /// A time or boundary value is NaN or infinite.
    #[error("{what} must be a finite number (got {value})")]
    NonFinite {
        /// Which input: `"start time"`, `"end time"`, `"start value"`, `"end value"`, ...
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// `end <= start`.
    #[error("ends at {end:?} s, not after its start at {start:?} s (a segment needs a positive duration)")]
    NonPositiveDuration {
        /// Segment start, s.
        start: f64,
        /// Segment end, s.
        end: f64,
    },
    /// The segment starts after the previous one ends.
    #[error("starts at {start:?} s but the previous segment ends at {previous_end:?} s (gap between segments)")]
    Gap {
        /// Start of the refused segment, s.
        start: f64,
        /// End of the chain so far, s.
        previous_end: f64,
    },
    /// The segment starts before the previous one ends.
    #[error("starts at {start:?} s but the previous segment ends at {previous_end:?} s (segments overlap)")]
    Overlap {
        /// Start of the refused segment, s.
        start: f64,
        /// End of the chain so far, s.
        previous_end: f64,
    },
    /// The segment does not start at the value where the chain ends.
    #[error("starts at value {start_value:?} but the previous segment ends at {previous_value:?} (positions must be continuous)")]
    Discontinuous {
        /// Start position of the refused segment.
        start_value: f64,
        /// Final position of the chain so far.
        previous_value: f64,
    },
}

/// One fifth-order polynomial segment over `[t0, t1]` with given position, velocity and
/// acceleration at both ends.
///
/// Stored in normalised time `s = (t - t0) / T`, `T = t1 - t0`, as `p(s) = Σ c_i s^i`; the
/// coefficients come from the six boundary conditions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quintic {
    t0: f64,
    t1: f64,
    duration: f64,
    start: Sample,
    end: Sample,
    c: [f64; 6],
}

impl Quintic {
    /// The segment from `start` at `t0` to `end` at `t1`. Errors on non-finite input or
    /// `t1 <= t0`.
    pub fn new(t0: f64, t1: f64, start: Sample, end: Sample) -> Result<Self, TrajectoryError> {
        let finite = [
            ("start time", t0),
            ("end time", t1),
            ("start position", start.position),
            ("start velocity", start.velocity),
            ("start acceleration", start.acceleration),
            ("end position", end.position),
            ("end velocity", end.velocity),
            ("end acceleration", end.acceleration),
        ];
        if let Some(&(what, value)) = finite.iter().find(|(_, v)| !v.is_finite()) {
            return Err(TrajectoryError::NonFinite { what, value });
        }
        let duration = t1 - t0;
        if duration <= 0.0 || !duration.is_finite() {
            return Err(TrajectoryError::NonPositiveDuration { start: t0, end: t1 });
        }
        // Boundary values in normalised time: d/ds = T d/dt.
        let h = end.position - start.position;
        let (v0, v1) = (start.velocity * duration, end.velocity * duration);
        let (a0, a1) = (start.acceleration * duration * duration, end.acceleration * duration * duration);
        let c = [
            start.position,
            v0,
            0.5 * a0,
            10.0 * h - 6.0 * v0 - 4.0 * v1 - 0.5 * (3.0 * a0 - a1),
            -15.0 * h + 8.0 * v0 + 7.0 * v1 + 0.5 * (3.0 * a0 - 2.0 * a1),
            6.0 * h - 3.0 * v0 - 3.0 * v1 - 0.5 * (a0 - a1),
        ];
        Ok(Self { t0, t1, duration, start, end, c })
    }

    /// Rest-to-rest segment: zero velocity and acceleration at both ends (the paper's
    /// references).
    pub fn rest_to_rest(t0: f64, t1: f64, p0: f64, p1: f64) -> Result<Self, TrajectoryError> {
        Self::new(t0, t1, Sample::at_rest(p0), Sample::at_rest(p1))
    }

    /// Start time, s.
    pub fn start_time(&self) -> f64 {
        self.t0
    }

    /// End time, s.
    pub fn end_time(&self) -> f64 {
        self.t1
    }

    /// Boundary values at `t0`.
    pub fn start(&self) -> Sample {
        self.start
    }

    /// Boundary values at `t1`.
    pub fn end(&self) -> Sample {
        self.end
    }

    /// The polynomial and its first two derivatives at `t`, with `t` clamped into `[t0, t1]`
    /// (outside the interval a single segment has no meaning of its own; [`PiecewiseQuintic`]
    /// defines the holds). A NaN `t` gives NaN.
    pub fn sample(&self, t: f64) -> Sample {
        let s = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let c = &self.c;
        let p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
        let dp = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
        let ddp = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
        Sample { position: p, velocity: dp / self.duration, acceleration: ddp / (self.duration * self.duration) }
    }
}

/// Chained quintic segments for one axis.
///
/// Before the first segment the initial value is held, after the last one the final value, both
/// with zero velocity and acceleration; with no segment the initial value is held forever.
/// Segments are contiguous in time (each starts exactly where the previous one ends) and
/// continuous in position; at a knot the later segment is evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseQuintic {
    initial: f64,
    segments: Vec<Quintic>,
}

/// The one-axis timeline of the task description.
pub type Timeline = PiecewiseQuintic;

impl PiecewiseQuintic {
    /// A timeline holding `initial` (add segments with [`push`](Self::push) or
    /// [`push_rest_to_rest`](Self::push_rest_to_rest)).
    pub fn new(initial: f64) -> Self {
        Self { initial, segments: Vec::new() }
    }

    /// Appends `segment`. The first may start at any time and must start at the initial value;
    /// later ones must start exactly at the chain's end time and final value.
    pub fn push(&mut self, segment: Quintic) -> Result<(), TrajectoryError> {
        if let Some(last) = self.segments.last() {
            let (start, previous_end) = (segment.start_time(), last.end_time());
            if start > previous_end {
                return Err(TrajectoryError::Gap { start, previous_end });
            }
            if start < previous_end {
                return Err(TrajectoryError::Overlap { start, previous_end });
            }
        }
        let previous_value = self.final_value();
        if segment.start().position != previous_value {
            return Err(TrajectoryError::Discontinuous { start_value: segment.start().position, previous_value });
        }
        self.segments.push(segment);
        Ok(())
    }

    /// Appends a rest-to-rest segment over `[start, end]` from the chain's final value to `to`.
    pub fn push_rest_to_rest(&mut self, start: f64, end: f64, to: f64) -> Result<(), TrajectoryError> {
        let segment = Quintic::rest_to_rest(start, end, self.final_value(), to)?;
        self.push(segment)
    }

    /// The segments, in time order.
    pub fn segments(&self) -> &[Quintic] {
        &self.segments
    }

    /// Value held before the first segment.
    pub fn initial_value(&self) -> f64 {
        self.initial
    }

    /// Value held after the last segment (the initial value with no segment).
    pub fn final_value(&self) -> f64 {
        self.segments.last().map_or(self.initial, |s| s.end().position)
    }

    /// Start of the first segment, `None` with no segment.
    pub fn start_time(&self) -> Option<f64> {
        self.segments.first().map(Quintic::start_time)
    }

    /// End of the last segment, `None` with no segment.
    pub fn end_time(&self) -> Option<f64> {
        self.segments.last().map(Quintic::end_time)
    }

    /// Position, velocity and acceleration at `t`. O(log n), no allocation.
    pub fn sample(&self, t: f64) -> Sample {
        let Some(first) = self.segments.first() else {
            return Sample::at_rest(self.initial);
        };
        if t < first.start_time() {
            return Sample::at_rest(self.initial);
        }
        // First segment whose end lies after t; none means t is at or past the final end.
        let i = self.segments.partition_point(|s| s.end_time() <= t);
        match self.segments.get(i) {
            Some(segment) => segment.sample(t),
            None => Sample::at_rest(self.final_value()),
        }
    }
}

/// Three independent one-axis timelines (x, y, z).
#[derive(Clone, Debug, PartialEq)]
pub struct Axes3 {
    /// x axis.
    pub x: PiecewiseQuintic,
    /// y axis.
    pub y: PiecewiseQuintic,
    /// z axis.
    pub z: PiecewiseQuintic,
}

impl Axes3 {
    /// Three timelines holding `initial`.
    pub fn new(initial: Vector3<f64>) -> Self {
        Self {
            x: PiecewiseQuintic::new(initial.x),
            y: PiecewiseQuintic::new(initial.y),
            z: PiecewiseQuintic::new(initial.z),
        }
    }

    /// The axes in x, y, z order.
    pub fn axes(&self) -> [&PiecewiseQuintic; 3] {
        [&self.x, &self.y, &self.z]
    }

    /// The last segment end over the three axes, `None` if none has a segment.
    pub fn end_time(&self) -> Option<f64> {
        self.axes().iter().filter_map(|a| a.end_time()).reduce(f64::max)
    }

    /// Position, velocity and acceleration of the three axes at `t`. No allocation.
    pub fn sample(&self, t: f64) -> Sample3 {
        let (x, y, z) = (self.x.sample(t), self.y.sample(t), self.z.sample(t));
        Sample3 {
            position: Vector3::new(x.position, y.position, z.position),
            velocity: Vector3::new(x.velocity, y.velocity, z.velocity),
            acceleration: Vector3::new(x.acceleration, y.acceleration, z.acceleration),
        }
    }
}

impl Default for Axes3 {
    /// Three timelines holding zero.
    fn default() -> Self {
        Self::new(Vector3::zeros())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Boundary values are met to this (the coefficients are O(1) combinations of O(1)
    /// inputs, so the rounding error is a few ulps of 1).
    const BOUNDARY_TOL: f64 = 1e-12;

    fn random_segment(rng: &mut ChaCha8Rng) -> Quintic {
        let t0 = rng.random_range(-2.0..2.0);
        let t1 = t0 + rng.random_range(0.5..3.0);
        let mut sample = || Sample {
            position: rng.random_range(-1.0..1.0),
            velocity: rng.random_range(-1.0..1.0),
            acceleration: rng.random_range(-1.0..1.0),
        };
        let (a, b) = (sample(), sample());
        Quintic::new(t0, t1, a, b).unwrap()
    }

    fn assert_close(a: Sample, b: Sample, tol: f64, what: &str) {
        assert!((a.position - b.position).abs() <= tol, "{what}: position {a:?} vs {b:?}");
        assert!((a.velocity - b.velocity).abs() <= tol, "{what}: velocity {a:?} vs {b:?}");
        assert!((a.acceleration - b.acceleration).abs() <= tol, "{what}: acceleration {a:?} vs {b:?}");
    }

    #[test]
    fn quintic_meets_its_boundary_conditions() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let q = random_segment(&mut rng);
            assert_close(q.sample(q.start_time()), q.start(), BOUNDARY_TOL, "start");
            assert_close(q.sample(q.end_time()), q.end(), BOUNDARY_TOL, "end");
        }
    }

    #[test]
    fn quintic_default_rest_to_rest_shape() {
        let q = Quintic::rest_to_rest(1.0, 3.0, 0.5, 2.5).unwrap();
        assert_eq!(q.start(), Sample::at_rest(0.5));
        assert_eq!(q.end(), Sample::at_rest(2.5));
        // Symmetric about the midpoint: half-way value, peak velocity 15/8 h/T, zero acceleration.
        let mid = q.sample(2.0);
        assert!((mid.position - 1.5).abs() < 1e-15);
        assert!((mid.velocity - 15.0 / 8.0 * 2.0 / 2.0).abs() < 1e-14);
        assert!(mid.acceleration.abs() < 1e-14);
        // Clamped outside its interval.
        assert_eq!(q.sample(0.0), q.sample(1.0));
        assert_eq!(q.sample(9.0), q.sample(3.0));
    }

    #[test]
    fn quintic_derivatives_match_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        // Central differences with h = 1e-6 s. For these segments (|values| <= 1, T >= 0.5 s) the
        // third and fourth derivatives stay below ~4e4, so the truncation h^2/6 * |p^(n+1)| is
        // below 1e-8; rounding eps * |p| / h is below 1e-8 (|v| < 50). 1e-6 bounds both with margin
        // while a wrong derivative (an O(1) error) fails.
        let h = 1e-6;
        for _ in 0..100 {
            let q = random_segment(&mut rng);
            for k in 1..10 {
                let t = q.start_time() + (q.end_time() - q.start_time()) * k as f64 / 10.0;
                let (lo, mid, hi) = (q.sample(t - h), q.sample(t), q.sample(t + h));
                let fd_v = (hi.position - lo.position) / (2.0 * h);
                let fd_a = (hi.velocity - lo.velocity) / (2.0 * h);
                assert!((fd_v - mid.velocity).abs() < 1e-6 * (1.0 + mid.velocity.abs()), "v at {t}");
                assert!((fd_a - mid.acceleration).abs() < 1e-6 * (1.0 + mid.acceleration.abs()), "a at {t}");
            }
        }
    }

    #[test]
    fn quintic_refuses_bad_input() {
        let rest = Sample::at_rest(0.0);
        assert_eq!(
            Quintic::new(1.0, 1.0, rest, rest),
            Err(TrajectoryError::NonPositiveDuration { start: 1.0, end: 1.0 })
        );
        assert!(matches!(Quintic::new(2.0, 1.0, rest, rest), Err(TrajectoryError::NonPositiveDuration { .. })));
        let bad = Sample { velocity: f64::NAN, ..rest };
        assert!(matches!(
            Quintic::new(0.0, 1.0, rest, bad),
            Err(TrajectoryError::NonFinite { what: "end velocity", .. })
        ));
        assert!(matches!(
            Quintic::new(0.0, f64::INFINITY, rest, rest),
            Err(TrajectoryError::NonFinite { what: "end time", .. })
        ));
        // Finite times whose difference overflows.
        assert!(matches!(
            Quintic::new(-f64::MAX, f64::MAX, rest, rest),
            Err(TrajectoryError::NonPositiveDuration { .. })
        ));
    }

    fn chain() -> PiecewiseQuintic {
        // General boundary values at the knots: continuity must not rely on rest-to-rest ends.
        let mut tl = PiecewiseQuintic::new(0.2);
        let k1 = Sample { position: 1.0, velocity: -0.5, acceleration: 2.0 };
        let k2 = Sample { position: -0.3, velocity: 0.7, acceleration: -1.0 };
        tl.push(Quintic::new(1.0, 2.5, Sample::at_rest(0.2), k1).unwrap()).unwrap();
        tl.push(Quintic::new(2.5, 3.0, k1, k2).unwrap()).unwrap();
        tl.push(Quintic::new(3.0, 4.2, k2, Sample::at_rest(0.4)).unwrap()).unwrap();
        tl
    }

    #[test]
    fn piecewise_is_continuous_at_the_knots() {
        let tl = chain();
        for w in tl.segments().windows(2) {
            let knot = w[0].end_time();
            let left = w[0].sample(knot);
            let right = tl.sample(knot);
            assert_close(left, right, BOUNDARY_TOL, "knot");
            // Just before and after the knot p, v, a differ by at most 2 delta * |next derivative|;
            // the jerk of these segments stays below 1e3, delta = 1e-9 s, so 1e-5 has margin while
            // a jump at the knot (O(0.1) or more here) fails.
            let (before, after) = (tl.sample(knot - 1e-9), tl.sample(knot + 1e-9));
            assert_close(before, after, 1e-5, "around knot");
        }
    }

    #[test]
    fn piecewise_holds_before_and_after() {
        let tl = chain();
        assert_eq!(tl.start_time(), Some(1.0));
        assert_eq!(tl.end_time(), Some(4.2));
        assert_eq!(tl.sample(-5.0), Sample::at_rest(0.2));
        assert_eq!(tl.sample(0.999), Sample::at_rest(0.2));
        assert_eq!(tl.sample(4.2), Sample::at_rest(0.4));
        assert_eq!(tl.sample(1e9), Sample::at_rest(0.4));
        assert_eq!(tl.sample(f64::INFINITY), Sample::at_rest(0.4));
        let empty = PiecewiseQuintic::new(-1.5);
        assert_eq!(empty.end_time(), None);
        assert_eq!(empty.sample(3.0), Sample::at_rest(-1.5));
        // Inside, each instant is evaluated on its own segment.
        let inside = tl.sample(2.7);
        assert_eq!(inside, tl.segments()[1].sample(2.7));
    }

    #[test]
    fn piecewise_refuses_gaps_overlaps_and_jumps() {
        let mut tl = PiecewiseQuintic::new(0.0);
        tl.push_rest_to_rest(0.0, 1.0, 2.0).unwrap();
        assert_eq!(tl.push_rest_to_rest(1.5, 2.0, 0.0), Err(TrajectoryError::Gap { start: 1.5, previous_end: 1.0 }));
        assert_eq!(
            tl.push_rest_to_rest(0.5, 2.0, 0.0),
            Err(TrajectoryError::Overlap { start: 0.5, previous_end: 1.0 })
        );
        let jump = Quintic::rest_to_rest(1.0, 2.0, 1.0, 0.0).unwrap();
        assert_eq!(tl.push(jump), Err(TrajectoryError::Discontinuous { start_value: 1.0, previous_value: 2.0 }));
        // Refused segments leave the chain unchanged.
        assert_eq!(tl.segments().len(), 1);
        tl.push_rest_to_rest(1.0, 2.0, 0.0).unwrap();
        assert_eq!(tl.final_value(), 0.0);
    }

    #[test]
    fn axes3_samples_each_axis_and_ends_at_the_latest() {
        let mut a = Axes3::new(Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(a.end_time(), None);
        a.y.push_rest_to_rest(0.0, 2.0, 4.0).unwrap();
        a.z.push_rest_to_rest(0.0, 5.0, 0.0).unwrap();
        assert_eq!(a.end_time(), Some(5.0));
        let s = a.sample(1.0);
        assert_eq!(s.position.x, 1.0);
        assert_eq!(s.position.y, a.y.sample(1.0).position);
        assert_eq!(s.velocity.z, a.z.sample(1.0).velocity);
        assert_eq!(s.acceleration.y, a.y.sample(1.0).acceleration);
        assert_eq!(a.sample(10.0).position, Vector3::new(1.0, 4.0, 0.0));
        assert_eq!(a.sample(10.0).velocity, Vector3::zeros());
    }
}
