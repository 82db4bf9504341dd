//! The sensor model: what the controller measures of the plant's state.
//!
//! Per step n, in this order: the plant's true state → Gaussian noise (per channel, its own
//! stream) → encoder quantisation of θ → first-order low-pass of the hand force → a delay line of
//! `k` steps. The controller at step n gets measurement `m_{n−k}` (`m_0` while n < k: the robot
//! was at rest in its initial state before t = 0).

use nalgebra::{DVector, UnitQuaternion, Vector3};
use rns_control::Configuration;

use super::noise::{Noise, Stream};
use crate::config::SensingConfig;

/// One measurement: what the controller is given.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Base pose and joint angles θ.
    pub q: Configuration,
    /// `ν = [v_B; ω_B; θ̇]`.
    pub v: DVector<f64>,
    /// Push of the right hand on the wall, N.
    pub hand_push_force: Vector3<f64>,
}

/// A Gaussian channel: σ and its stream (no stream when σ = 0, so nothing is drawn).
#[derive(Clone, Debug)]
struct Channel {
    sigma: f64,
    noise: Option<Noise>,
}

impl Channel {
    fn new(sigma: f64, seed: u64, stream: Stream) -> Self {
        Self { sigma, noise: (sigma > 0.0).then(|| Noise::new(seed, stream)) }
    }

    #[inline]
    fn add(&mut self, x: &mut f64) {
        if let Some(n) = &mut self.noise {
            *x += self.sigma * n.gaussian();
        }
    }

    #[inline]
    fn vector(&mut self) -> Vector3<f64> {
        match &mut self.noise {
            Some(n) => Vector3::new(n.gaussian(), n.gaussian(), n.gaussian()) * self.sigma,
            None => Vector3::zeros(),
        }
    }
}

/// The sensor model of `[perturbation.sensing]` and `latency.sensor_steps`. Allocation free
/// after [`Sensor::new`].
#[derive(Clone, Debug)]
pub struct Sensor {
    angle: Channel,
    velocity: Channel,
    base_position: Channel,
    base_orientation: Channel,
    base_linear: Channel,
    base_angular: Channel,
    force: Channel,
    /// Encoder step 2π / counts, rad.
    quantum: Option<f64>,
    /// Low-pass coefficient `α = 1 − exp(−2π f_c dt)` and the filter state.
    alpha: Option<f64>,
    filtered: Option<Vector3<f64>>,
    /// Delay line of `k + 1` measurements; slot `n mod (k + 1)` holds `m_n`.
    ring: Vec<Measurement>,
    step: usize,
    exact: bool,
}

impl Sensor {
    /// The sensor of `cfg` with a delay of `delay_steps`, for states shaped like `q0`, `v0`.
    pub fn new(
        cfg: &SensingConfig,
        delay_steps: usize,
        seed: u64,
        dt: f64,
        q0: &Configuration,
        v0: &DVector<f64>,
    ) -> Self {
        let blank = Measurement { q: q0.clone(), v: v0.clone(), hand_push_force: Vector3::zeros() };
        Self {
            angle: Channel::new(cfg.joint_angle_noise, seed, Stream::JointAngle),
            velocity: Channel::new(cfg.joint_velocity_noise, seed, Stream::JointVelocity),
            base_position: Channel::new(cfg.base_position_noise, seed, Stream::BasePosition),
            base_orientation: Channel::new(cfg.base_orientation_noise, seed, Stream::BaseOrientation),
            base_linear: Channel::new(cfg.base_linear_velocity_noise, seed, Stream::BaseLinearVelocity),
            base_angular: Channel::new(cfg.base_angular_velocity_noise, seed, Stream::BaseAngularVelocity),
            force: Channel::new(cfg.force_noise, seed, Stream::Force),
            quantum: (cfg.encoder_counts > 0).then(|| std::f64::consts::TAU / f64::from(cfg.encoder_counts)),
            alpha: (cfg.force_cutoff_hz > 0.0).then(|| 1.0 - (-std::f64::consts::TAU * cfg.force_cutoff_hz * dt).exp()),
            filtered: None,
            ring: vec![blank; delay_steps + 1],
            step: 0,
            exact: cfg.is_off() && delay_steps == 0,
        }
    }

    /// True when the controller sees the plant's state exactly and at once.
    pub fn is_exact(&self) -> bool {
        self.exact
    }

    /// Measures the plant's state of this step and returns what the controller sees now.
    /// Call once per control step, from step 0 on.
    pub fn measure(&mut self, q: &Configuration, v: &DVector<f64>, push: &Vector3<f64>) -> &Measurement {
        let len = self.ring.len();
        let slot = self.step % len;
        {
            let m = &mut self.ring[slot];
            m.q.base = q.base;
            m.q.joints.copy_from(&q.joints);
            m.v.copy_from(v);
            m.hand_push_force = *push;
            m.q.base.translation.vector += self.base_position.vector();
            let dr = self.base_orientation.vector();
            if dr != Vector3::zeros() {
                m.q.base.rotation = UnitQuaternion::from_scaled_axis(dr) * m.q.base.rotation;
            }
            for th in m.q.joints.iter_mut() {
                self.angle.add(th);
                if let Some(d) = self.quantum {
                    *th = (*th / d).round() * d;
                }
            }
            let lin = self.base_linear.vector();
            let ang = self.base_angular.vector();
            for i in 0..3 {
                m.v[i] += lin[i];
                m.v[3 + i] += ang[i];
            }
            for w in m.v.iter_mut().skip(6) {
                self.velocity.add(w);
            }
            m.hand_push_force += self.force.vector();
            if let Some(a) = self.alpha {
                let y = match self.filtered {
                    None => m.hand_push_force,
                    Some(prev) => prev + (m.hand_push_force - prev) * a,
                };
                self.filtered = Some(y);
                m.hand_push_force = y;
            }
        }
        if self.step == 0 {
            // Before t = 0 the robot rested in its initial state: every older slot is m_0.
            for s in 1..len {
                let (head, tail) = self.ring.split_at_mut(s);
                tail[0].clone_from(&head[0]);
            }
        }
        self.step += 1;
        // Slot (n + 1) mod (k + 1) = (n − k) mod (k + 1): m_{n−k}, or m_0 while n < k.
        &self.ring[self.step % len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(n: usize, x: f64) -> (Configuration, DVector<f64>, Vector3<f64>) {
        let mut q = Configuration { base: nalgebra::Isometry3::identity(), joints: DVector::zeros(n) };
        q.base.translation.vector = Vector3::new(x, 2.0 * x, -x);
        q.base.rotation = UnitQuaternion::from_scaled_axis(Vector3::new(0.1 * x, 0.0, 0.2));
        for (j, th) in q.joints.iter_mut().enumerate() {
            *th = x + j as f64 * 0.01;
        }
        let v = DVector::from_fn(6 + n, |i, _| x * (i as f64 + 1.0));
        (q, v, Vector3::new(3.0 * x, 0.0, 0.0))
    }

    #[test]
    fn exact_sensor_passes_the_state_through_bit_for_bit() {
        let (q0, v0, _) = state(4, 0.0);
        let mut s = Sensor::new(&SensingConfig::default(), 0, 9, 1e-3, &q0, &v0);
        assert!(s.is_exact());
        for k in 0..5 {
            let (q, v, f) = state(4, 0.37 * k as f64 + 0.1);
            let m = s.measure(&q, &v, &f);
            assert_eq!((&m.q, &m.v, m.hand_push_force), (&q, &v, f));
        }
    }

    #[test]
    fn the_delay_shifts_by_exactly_k_steps() {
        for k in [1usize, 3, 7] {
            let (q0, v0, _) = state(4, 0.0);
            let mut s = Sensor::new(&SensingConfig::default(), k, 0, 1e-3, &q0, &v0);
            assert!(!s.is_exact());
            let states: Vec<_> = (0..30).map(|i| state(4, 0.1 + 0.013 * i as f64)).collect();
            for (n, (q, v, f)) in states.iter().enumerate() {
                let m = s.measure(q, v, f).clone();
                let (qe, ve, fe) = &states[n.saturating_sub(k)];
                assert_eq!((&m.q, &m.v, m.hand_push_force), (qe, ve, *fe), "k = {k}, step {n}");
            }
        }
    }

    #[test]
    fn noise_has_the_configured_sigma_on_every_channel() {
        let cfg = SensingConfig {
            joint_angle_noise: 2e-3,
            joint_velocity_noise: 0.05,
            base_position_noise: 1e-4,
            base_orientation_noise: 3e-3,
            base_linear_velocity_noise: 0.02,
            base_angular_velocity_noise: 0.04,
            force_noise: 0.3,
            ..Default::default()
        };
        let n = 20;
        let (q, v, f) = state(n, 0.2);
        let mut s = Sensor::new(&cfg, 0, 11, 1e-3, &q, &v);
        let samples = 20_000;
        // Per channel: Σe, Σe² over every axis and sample.
        let mut acc = [[0.0f64; 3]; 7];
        for _ in 0..samples {
            let m = s.measure(&q, &v, &f);
            let mut put = |c: usize, e: f64| {
                acc[c][0] += e;
                acc[c][1] += e * e;
                acc[c][2] += 1.0;
            };
            for j in 0..n {
                put(0, m.q.joints[j] - q.joints[j]);
                put(1, m.v[6 + j] - v[6 + j]);
            }
            let dp = m.q.base.translation.vector - q.base.translation.vector;
            let dr = (m.q.base.rotation * q.base.rotation.inverse()).scaled_axis();
            for i in 0..3 {
                put(2, dp[i]);
                put(3, dr[i]);
                put(4, m.v[i] - v[i]);
                put(5, m.v[3 + i] - v[3 + i]);
                put(6, m.hand_push_force[i] - f[i]);
            }
        }
        let sigmas = [2e-3, 0.05, 1e-4, 3e-3, 0.02, 0.04, 0.3];
        for (c, (a, sigma)) in acc.iter().zip(sigmas).enumerate() {
            let count = a[2];
            let mean = a[0] / count;
            let sd = (a[1] / count - mean * mean).sqrt();
            // 60 000 or 400 000 draws: the sample σ is within 1 % (≥ 3.5 standard errors), the
            // mean within 5 standard errors.
            assert!((sd / sigma - 1.0).abs() < 0.01, "channel {c}: σ {sd} vs {sigma}");
            assert!(mean.abs() < 5.0 * sigma / count.sqrt(), "channel {c}: mean {mean}");
        }
    }

    #[test]
    fn encoder_quantisation_rounds_to_whole_counts() {
        let counts = 4096u32;
        let cfg = SensingConfig { encoder_counts: counts, ..Default::default() };
        let (q, v, f) = state(20, 0.3);
        let mut s = Sensor::new(&cfg, 0, 0, 1e-3, &q, &v);
        let m = s.measure(&q, &v, &f).clone();
        let d = std::f64::consts::TAU / f64::from(counts);
        for (a, b) in m.q.joints.iter().zip(q.joints.iter()) {
            assert!((a - b).abs() <= 0.5 * d + 1e-15, "{a} vs {b}");
            let c = a / d;
            assert!((c - c.round()).abs() < 1e-9, "{c} is a whole count");
        }
        assert_eq!(m.v, v, "quantisation touches only the angles");
        assert_eq!(m.hand_push_force, f);
    }

    #[test]
    fn low_pass_has_the_first_order_step_response_and_noise_gain() {
        let (fc, dt) = (20.0, 1e-3);
        let cfg = SensingConfig { force_cutoff_hz: fc, ..Default::default() };
        let (q, v, _) = state(2, 0.0);
        let mut s = Sensor::new(&cfg, 0, 0, dt, &q, &v);
        s.measure(&q, &v, &Vector3::zeros());
        let tau = 1.0 / (std::f64::consts::TAU * fc);
        let steps = (tau / dt).round() as usize;
        let mut y = 0.0;
        for _ in 0..steps {
            y = s.measure(&q, &v, &Vector3::new(1.0, 0.0, 0.0)).hand_push_force.x;
        }
        // After one time constant (8 steps ≈ 7.96 ms), 1 − exp(−steps dt / τ).
        let want = 1.0 - (-(steps as f64) * dt / tau).exp();
        assert!((y - want).abs() < 1e-12, "{y} vs {want}");
        // White noise σ² through y += α (x − y): variance σ² α / (2 − α).
        let sigma = 1.0;
        let noisy = SensingConfig { force_noise: sigma, force_cutoff_hz: fc, ..Default::default() };
        let mut s = Sensor::new(&noisy, 0, 5, dt, &q, &v);
        let a = 1.0 - (-std::f64::consts::TAU * fc * dt).exp();
        let (mut s2, mut count) = (0.0, 0.0);
        for k in 0..200_000 {
            let y = s.measure(&q, &v, &Vector3::zeros()).hand_push_force;
            if k > 1000 {
                s2 += y.norm_squared();
                count += 3.0;
            }
        }
        let var = s2 / count;
        let want = sigma * sigma * a / (2.0 - a);
        assert!((var / want - 1.0).abs() < 0.05, "{var} vs {want}");
    }
}
