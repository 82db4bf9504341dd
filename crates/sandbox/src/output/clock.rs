//! The time of a step as the outputs write it.
//!
//! The simulation's own clock is `k as f64 * dt`, whose rounding shows in the outputs as float
//! noise (step 175 of dt = 0.002 s is 0.35000000000000003). The outputs write the time of step
//! k as the double nearest to k × dt computed exactly in decimal from dt's shortest round-trip
//! form: 0.35 for that step, so `df[df.t_s == 0.35]` finds its row. It differs from the
//! simulation's clock by at most one unit in the last place; the physics keeps its own clock.

use std::io::Write as _;

/// The output clock of a run with step `dt` (see the module docs). Allocation-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepClock {
    /// dt = mantissa × 10^exp10 exactly (in decimal), when dt is finite and positive.
    decimal: Option<(u64, i32)>,
    dt: f64,
}

impl StepClock {
    /// The clock of step `dt`.
    pub fn new(dt: f64) -> Self {
        let mut buf = ryu::Buffer::new();
        let text = buf.format(dt);
        let (digits, exp) = match text.split_once('e') {
            Some((d, e)) => (d, e.parse::<i32>().ok()),
            None => (text, Some(0)),
        };
        let frac = digits.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
        let mantissa: Option<u64> = digits.replace('.', "").parse().ok();
        let decimal = match (mantissa, exp) {
            (Some(m), Some(e)) if dt.is_finite() && dt > 0.0 => Some((m, e - frac)),
            _ => None,
        };
        Self { decimal, dt }
    }

    /// The time of step `k`, s.
    pub fn time(&self, k: usize) -> f64 {
        let Some((m, e)) = self.decimal else { return k as f64 * self.dt };
        let mut buf = [0u8; 64];
        let mut cursor = std::io::Cursor::new(&mut buf[..]);
        if write!(cursor, "{}e{e}", u128::from(m) * k as u128).is_err() {
            return k as f64 * self.dt;
        }
        let n = cursor.position() as usize;
        std::str::from_utf8(&buf[..n]).ok().and_then(|s| s.parse().ok()).unwrap_or(k as f64 * self.dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_times_have_no_float_noise_and_stay_within_an_ulp() {
        let c = StepClock::new(0.002);
        assert_eq!(175.0 * 0.002, 0.35000000000000003, "the noise this removes");
        assert_eq!(c.time(175), 0.35);
        assert_eq!(c.time(1777), 3.554);
        assert_eq!(c.time(0), 0.0);
        for k in 0..20_000 {
            let t = c.time(k);
            let text = ryu::Buffer::new().format(t).to_string();
            let decimals = text.split_once('.').map_or(0, |(_, f)| f.len());
            assert!(decimals <= 3, "step {k}: {text}");
            let raw = k as f64 * 0.002;
            assert!((t - raw).abs() <= raw * f64::EPSILON, "step {k}: {t} vs {raw}");
        }
        assert_eq!(StepClock::new(2.5e-4).time(3), 7.5e-4);
        assert_eq!(StepClock::new(1e-5).time(7), 7e-5);
        assert_eq!(StepClock::new(1.0).time(3), 3.0);
    }
}
