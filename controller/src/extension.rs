//! The dynamic extension of Eq. (7): `u1 = ξ`, with ξ̈ from the linearizing law.
//!
//! Over one sample ξ̈ is held, so the double integrator is advanced exactly:
//! `ξ ← ξ + ξ̇ Ts + ½ ξ̈ Ts²`, `ξ̇ ← ξ̇ + ξ̈ Ts`.
use crate::real::Real;

/// ξ and ξ̇ at the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extension<R = f64> {
    pub xi: R,
    pub xi_dot: R,
}

impl<R: Real> Extension<R> {
    /// The state one sample of length `ts` later, for ξ̈ held at `xi_ddot`.
    pub fn advanced(&self, xi_ddot: R, ts: R) -> Extension<R> {
        Extension {
            xi: self.xi + self.xi_dot * ts + R::from_f64(0.5) * xi_ddot * ts * ts,
            xi_dot: self.xi_dot + xi_ddot * ts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_a_held_second_derivative() {
        // ξ(t) = 2 + 3t − 2t² has ξ̈ = −4: after 7 steps of 0.1 s, ξ(0.7) = 2 + 2.1 − 0.98 and
        // ξ̇(0.7) = 3 − 2.8, up to rounding.
        let mut e = Extension {
            xi: 2.0,
            xi_dot: 3.0,
        };
        for _ in 0..7 {
            e = e.advanced(-4.0, 0.1);
        }
        approx::assert_abs_diff_eq!(e.xi, 3.12, epsilon = 1e-14);
        approx::assert_abs_diff_eq!(e.xi_dot, 0.2, epsilon = 1e-14);
    }
}
