//! Disturbance observer for model-based sliding variables (issue 8, RotorPy's motion-capture
//! noise).
//!
//! With `derivative_source = Model` the controller's s̈ is the model's acceleration at the
//! measured state, `a = ẍ_model(χ, ξ)`, minus ẍ*; whatever the model misses (wind, drag left
//! over) is a bias δ of s̈ that no 4-SMC rejects (docs/ROTORPY_DESIGN.md, cause 1). Per axis, a
//! linear observer of the measured position with the model's acceleration as its known input,
//!
//! ```text
//! p̂' = v̂ + l1 e,   v̂' = a + d̂ + l2 e,   d̂' = l3 e,   e = x_measured − p̂,
//! ```
//!
//! with the triple pole −ω (`l1 = 3ω, l2 = 3ω², l3 = ω³`), estimates δ as d̂, which the
//! controller adds to s̈. ω is the observer's bandwidth: d̂ follows disturbances below it, and the
//! position noise reaches d̂ through a third-order low-pass at ω (for white noise of density N
//! m/√Hz, d̂'s noise is of order N ω^(5/2)), instead of through a differentiator whose L must
//! bound the whole x⁗. Forward Euler at Ts (ω Ts ≪ 1), in the controller's scalar [`Real`] (the
//! gains computed in `f64` and rounded to it once).
use crate::real::{array_from_f64, Real};

/// One axis: estimates of position, velocity and the unmodelled acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceObserver<R = f64> {
    /// p̂, v̂, d̂.
    estimate: [R; 3],
    /// `Ts · [3ω, 3ω², ω³]`.
    gains: [R; 3],
    tau: R,
}

impl<R: Real> DisturbanceObserver<R> {
    /// Bandwidth ω > 0 \[rad/s\] and sample time τ > 0 (checked by the configuration), started
    /// at position `p`, velocity `v` and no disturbance.
    pub fn new(bandwidth: f64, tau: f64, p: R, v: R) -> Self {
        let w = bandwidth;
        DisturbanceObserver {
            estimate: [p, v, R::ZERO],
            gains: array_from_f64(&[tau * 3.0 * w, tau * 3.0 * w * w, tau * w * w * w]),
            tau: R::from_f64(tau),
        }
    }

    /// The unmodelled acceleration d̂ at the current sample.
    pub fn disturbance(&self) -> R {
        self.estimate[2]
    }

    /// Advance to the next sample, given the measured position and the model's acceleration
    /// at the current one.
    pub fn update(&mut self, measured: R, acceleration: R) {
        let [p, v, d] = self.estimate;
        let e = measured - p;
        self.estimate = [
            p + self.tau * v + self.gains[0] * e,
            v + self.tau * (acceleration + d) + self.gains[1] * e,
            d + self.gains[2] * e,
        ];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant unmodelled acceleration δ = 0.7 m/s² on top of a known a = sin t: after
    /// thirty time constants d̂ is δ to the forward-Euler discretization's O(Ts) (measured
    /// 9e-4; the continuous error decays as t² e^(−ω t)); without the known input it would be
    /// off by sin t.
    #[test]
    fn estimates_a_constant_unmodelled_acceleration() {
        let (w, tau, delta) = (10.0, 1e-3, 0.7);
        // x = −sin t + δ t²/2: ẍ = sin t + δ.
        let mut o = DisturbanceObserver::new(w, tau, 0.0, -1.0);
        for j in 0..3000 {
            let t = j as f64 * tau;
            o.update(-libm::sin(t) + 0.5 * delta * t * t, libm::sin(t));
        }
        assert!(
            (o.disturbance() - delta).abs() < 3e-3,
            "{}",
            o.disturbance()
        );
    }

    /// White position noise of standard deviation σ per sample: d̂'s standard deviation is far
    /// below what differencing the samples twice would give (σ √6 / Ts², 2.7e4 m/s² here).
    #[test]
    fn filters_position_noise() {
        let (w, tau, sigma) = (12.0, 1e-3, 0.011);
        let mut o = DisturbanceObserver::new(w, tau, 0.0, 0.0);
        // A fixed pseudo-random sequence (xorshift), uniform in ±σ√3 (variance σ²).
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut sum = 0.0;
        let n = 200_000;
        for j in 0..n {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            o.update(sigma * libm::sqrt(3.0) * (2.0 * u - 1.0), 0.0);
            if j >= 10_000 {
                sum += o.disturbance() * o.disturbance();
            }
        }
        let rms = libm::sqrt(sum / (n - 10_000) as f64);
        // N = σ √(2 Ts) = 4.9e-4 m/√Hz, N ω^(5/2) = 0.24 m/s²: the order of the module doc.
        assert!(rms > 0.02 && rms < 1.0, "{rms}");
    }
}
