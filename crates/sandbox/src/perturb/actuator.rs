//! The actuator model: the joint torques the plant gets, `k'` whole steps after the controller
//! computed them.

use nalgebra::DVector;

/// A delay line of `k' + 1` torque vectors. Allocation free after [`Actuator::new`].
#[derive(Clone, Debug)]
pub struct Actuator {
    ring: Vec<DVector<f64>>,
    step: usize,
}

impl Actuator {
    /// Torques of `n` joints delayed by `delay_steps`.
    pub fn new(n: usize, delay_steps: usize) -> Self {
        Self { ring: vec![DVector::zeros(n); delay_steps + 1], step: 0 }
    }

    /// True when torques are applied in the step they are computed.
    pub fn is_exact(&self) -> bool {
        self.ring.len() == 1
    }

    /// Takes the torques computed at this step and returns those the plant applies now: `τ_{n−k'}`,
    /// and `τ_0` while n < k' (the robot was held at rest before t = 0, where the controller
    /// computes the torques of step 0). Without a delay, `tau` itself.
    pub fn apply<'a>(&'a mut self, tau: &'a DVector<f64>) -> &'a DVector<f64> {
        let len = self.ring.len();
        if len == 1 {
            return tau;
        }
        if self.step == 0 {
            for slot in &mut self.ring {
                slot.copy_from(tau);
            }
        } else {
            self.ring[self.step % len].copy_from(tau);
        }
        self.step += 1;
        &self.ring[self.step % len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torques_arrive_exactly_k_steps_later() {
        for k in [0usize, 1, 4] {
            let mut a = Actuator::new(3, k);
            assert_eq!(a.is_exact(), k == 0);
            let taus: Vec<DVector<f64>> = (0..20).map(|i| DVector::from_element(3, i as f64 + 0.5)).collect();
            for (n, t) in taus.iter().enumerate() {
                let applied = a.apply(t).clone();
                assert_eq!(applied, taus[n.saturating_sub(k)], "k' = {k}, step {n}");
            }
        }
    }
}
