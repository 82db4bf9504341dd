//! Deterministic random numbers: one ChaCha8 stream per perturbation, all from one seed.
//!
//! Each perturbation draws from its own stream ([`Stream`]), so switching one on or changing its
//! σ never changes the draws of another: a run with joint-angle noise and a run with joint-angle
//! and force noise see the same angle noise.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The independent streams of one seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Per-link mass factors of the controller's model.
    MassSpread = 1,
    /// Per-link CoM offsets of the controller's model.
    ComOffset = 2,
    /// Joint-angle noise.
    JointAngle = 3,
    /// Joint-velocity noise.
    JointVelocity = 4,
    /// Base-position noise.
    BasePosition = 5,
    /// Base-orientation noise.
    BaseOrientation = 6,
    /// Base linear-velocity noise.
    BaseLinearVelocity = 7,
    /// Base angular-velocity noise.
    BaseAngularVelocity = 8,
    /// Hand-force noise.
    Force = 9,
}

/// Uniform and standard-normal draws from one stream of a seed.
#[derive(Clone, Debug)]
pub struct Noise {
    rng: ChaCha8Rng,
    /// The second value of the last Box–Muller pair.
    spare: Option<f64>,
}

impl Noise {
    /// The stream `stream` of `seed`.
    pub fn new(seed: u64, stream: Stream) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream as u64);
        Self { rng, spare: None }
    }

    /// Uniform in [0, 1), 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [−1, 1).
    #[inline]
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }

    /// Standard normal N(0, 1) (Box–Muller: two draws per pair of uniforms).
    #[inline]
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_deterministic_and_independent() {
        let a: Vec<f64> = {
            let mut n = Noise::new(5, Stream::Force);
            (0..8).map(|_| n.gaussian()).collect()
        };
        let b: Vec<f64> = {
            let mut n = Noise::new(5, Stream::Force);
            (0..8).map(|_| n.gaussian()).collect()
        };
        let c: Vec<f64> = {
            let mut n = Noise::new(5, Stream::JointAngle);
            (0..8).map(|_| n.gaussian()).collect()
        };
        let d: Vec<f64> = {
            let mut n = Noise::new(6, Stream::Force);
            (0..8).map(|_| n.gaussian()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }

    #[test]
    fn standard_normal_moments() {
        let mut n = Noise::new(1, Stream::JointAngle);
        let count = 400_000;
        let (mut s1, mut s2, mut s4, mut within) = (0.0, 0.0, 0.0, 0usize);
        for _ in 0..count {
            let z = n.gaussian();
            s1 += z;
            s2 += z * z;
            s4 += z * z * z * z;
            within += usize::from(z.abs() < 1.0);
        }
        let m = count as f64;
        // Standard errors: mean 1/√N = 0.0016, variance √(2/N) = 0.0022, kurtosis ≈ √(96/N) = 0.015.
        assert!((s1 / m).abs() < 0.0064, "mean {}", s1 / m);
        assert!((s2 / m - 1.0).abs() < 0.009, "variance {}", s2 / m);
        assert!((s4 / m - 3.0).abs() < 0.06, "fourth moment {}", s4 / m);
        // P(|z| < 1) = 0.682689; standard error 0.0007.
        assert!((within as f64 / m - 0.682689).abs() < 0.003, "{}", within as f64 / m);
        let mut u = Noise::new(2, Stream::Force);
        let mean: f64 = (0..100_000).map(|_| u.symmetric()).sum::<f64>() / 1e5;
        assert!(mean.abs() < 0.008, "{mean}");
    }
}
