//! Increments from rate outputs, for IMUs that deliver angular rate and specific force instead
//! of angle and velocity increments.
//!
//! The navigator integrates increments (notation contract: `Δθ = ∫ ω_ib^b dt`, `Δv = ∫ f^b dt`
//! over `(t_{k-1}, t_k]`). A rate file says less than that, and what it says depends on the
//! instrument, so the model is a choice ([`RateModel`]):
//!
//! * [`RateModel::Sampled`]: each row is the rate **at** its time stamp (a sampled rate
//!   sensor). The increment is the trapezoidal rule `Δθ_k = ½ (ω_{k-1} + ω_k)(t_k - t_{k-1})`,
//!   exact for rates linear in time over the interval; its error per sample is
//!   `-(T³/12) ω''` (the rule's remainder), and it cannot see coning inside an interval — the
//!   coning term the navigator forms from successive increments is then that of linearly
//!   interpolated rates (Savage 1998 part 1 discusses the same loss for rate-integrating
//!   designs). This is the model of pyins' `compute_increments_from_imu` for `'rate'` data.
//! * [`RateModel::Mean`]: each row is the **mean** rate over the interval ending at its stamp
//!   (what an integrating sensor divided by its interval gives, and what `schuler simulate
//!   --rates` writes). `Δθ_k = ω̄_k (t_k - t_{k-1})` is then exact.
//!
//! Measured with exact rates at the stamps and the sampled model: one hour of smooth
//! sine-velocity motion at 100 Hz (`tests/navigation.rs`) 5.5e-5 m horizontal, 9e-10 deg, as
//! from increments (5.3e-5 m); the 489 s example flight with 25 Hz vibration
//! (`tests/test_navigate_cli.py`) 2.2e-2 m, 2.8e-4 deg against 6.0e-3 m, 1.9e-6 deg from
//! increments: the rule's loss grows with the motion's frequency content.

use nalgebra::Vector3;

/// What a rate sample stands for (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RateModel {
    /// The rate at the time stamp; trapezoidal rule.
    #[default]
    Sampled,
    /// The mean rate over the interval ending at the stamp; exact.
    Mean,
}

/// Turns a stream of rate samples into increments over the intervals between them, starting at
/// a given time (the navigator's initial time).
///
/// ```
/// use nalgebra::Vector3;
/// use schuler::navigation::{RateIncrements, RateModel};
/// let mut r = RateIncrements::new(RateModel::Sampled, 0.0);
/// r.observe(0.0, &Vector3::new(1.0, 0.0, 0.0), &Vector3::zeros()); // the rate at the start
/// let (dtheta, _) = r.increments(0.5, &Vector3::new(2.0, 0.0, 0.0), &Vector3::zeros());
/// assert_eq!(dtheta.x, 0.75); // (1 + 2) / 2 * 0.5
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateIncrements {
    model: RateModel,
    start: f64,
    previous: Option<(f64, Vector3<f64>, Vector3<f64>)>,
}

impl RateIncrements {
    /// A converter for increments over intervals after `start` \[s\].
    pub fn new(model: RateModel, start: f64) -> Self {
        RateIncrements {
            model,
            start,
            previous: None,
        }
    }

    /// Take a sample at or before the start without producing an increment (with the sampled
    /// model, the last one before the start supplies the rate at the start of the first
    /// interval).
    pub fn observe(&mut self, t: f64, omega_ib_b: &Vector3<f64>, f_b: &Vector3<f64>) {
        self.previous = Some((t, *omega_ib_b, *f_b));
    }

    /// The increments `(Δθ, Δv)` \[rad, m/s\] over `(t_prev, t]`, `t_prev` the previous sample's
    /// time or the start, whichever is later. With the sampled model and no sample before, the
    /// first interval takes `ω_1 (t_1 - t_0)`. The caller keeps `t` increasing (the navigator
    /// checks it).
    pub fn increments(
        &mut self,
        t: f64,
        omega_ib_b: &Vector3<f64>,
        f_b: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (t_prev, omega_prev, f_prev) = self.previous.unwrap_or((self.start, *omega_ib_b, *f_b));
        let dt = t - t_prev.max(self.start);
        self.previous = Some((t, *omega_ib_b, *f_b));
        match self.model {
            RateModel::Mean => (omega_ib_b * dt, f_b * dt),
            RateModel::Sampled => (
                (omega_prev + omega_ib_b) * (0.5 * dt),
                (f_prev + f_b) * (0.5 * dt),
            ),
        }
    }

    /// The model.
    pub fn model(&self) -> RateModel {
        self.model
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_is_exact_for_linear_rates_and_mean_for_means() {
        // omega(t) = a + b t: the integral over (t0, t1] is a dt + b (t1^2 - t0^2)/2.
        let (a, b) = (
            Vector3::new(0.1, -0.2, 0.3),
            Vector3::new(0.01, 0.02, -0.03),
        );
        let rate = |t: f64| a + b * t;
        let mut r = RateIncrements::new(RateModel::Sampled, 1.0);
        r.observe(0.5, &rate(0.5), &Vector3::zeros());
        r.observe(1.0, &rate(1.0), &Vector3::zeros());
        let mut t0 = 1.0;
        for k in 1..=10 {
            let t1 = 1.0 + 0.1 * f64::from(k);
            let (dtheta, _) = r.increments(t1, &rate(t1), &Vector3::zeros());
            let exact = a * (t1 - t0) + b * (0.5 * (t1 * t1 - t0 * t0));
            assert!((dtheta - exact).norm() < 1e-16, "{k}");
            t0 = t1;
        }
        let mut m = RateIncrements::new(RateModel::Mean, 0.0);
        let (_, dv) = m.increments(0.25, &Vector3::zeros(), &Vector3::new(0.0, 0.0, -9.8));
        assert_eq!(dv.z, -2.45);
        let (_, dv) = m.increments(0.5, &Vector3::zeros(), &Vector3::new(0.0, 0.0, -9.8));
        assert_eq!(dv.z, -2.45);
    }
}
