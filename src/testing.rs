//! Support shared by the workspace's tests (feature `testing`): a textbook RK4 step and a tiny
//! deterministic random generator. Not part of the maps' API.

use crate::model::{state_derivative, Params};

/// One classical fourth-order Runge–Kutta step of `ẋ = f(t, x)` from `(t, x)` over `h`.
///
/// The textbook form, deliberately: the simulator's plant (`quadsim::plant`) has its own
/// optimised step and is tested against this one.
pub fn rk4<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let along = |k: &[f64; N], a: f64| -> [f64; N] { core::array::from_fn(|i| x[i] + a * k[i]) };
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &along(&k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &along(&k2, 0.5 * h));
    let k4 = f(t + h, &along(&k3, h));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// One RK4 step of model (1) with the command `(u1, u2)` held (zero-order hold).
pub fn rk4_model(chi: &[f64; 12], u1: f64, u2: &[f64; 3], h: f64, params: &Params) -> [f64; 12] {
    rk4(|_, x| state_derivative(x, u1, u2, params), 0.0, chi, h)
}

/// xorshift64*: a tiny deterministic generator, so the tests need no `rand` dependency.
#[derive(Clone, Debug)]
pub struct XorShift(u64);

impl XorShift {
    /// The generator of `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        XorShift(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [-1, 1).
    pub fn symmetric(&mut self) -> f64 {
        let bits = self.next_u64() >> 11;
        (bits as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a pure quadrature RK4 is Simpson's rule, exact to degree 3: x' = 4 t³ from x(1) = 1
    /// gives (1 + h)⁴. On x' = x it gives the degree-4 Taylor polynomial of e^h. (Up to the few
    /// roundings of the stages: 1e-15 relative.)
    #[test]
    fn rk4_is_simpson_for_quadratures_and_taylor_for_growth() {
        let h = 0.5;
        let cubic = rk4(|t, _| [4.0 * t * t * t], 1.0, &[1.0], h);
        approx::assert_relative_eq!(cubic[0], 1.5_f64.powi(4), max_relative = 1e-15);
        let growth = rk4(|_, x| [x[0]], 0.0, &[1.0], h);
        let taylor = 1.0 + h + h * h / 2.0 + h * h * h / 6.0 + h * h * h * h / 24.0;
        approx::assert_relative_eq!(growth[0], taylor, max_relative = 1e-15);
    }

    #[test]
    fn symmetric_is_in_range_and_deterministic() {
        let (mut a, mut b) = (XorShift::new(7), XorShift::new(7));
        for _ in 0..1000 {
            let x = a.symmetric();
            assert!((-1.0..1.0).contains(&x));
            assert_eq!(x.to_bits(), b.symmetric().to_bits());
        }
    }
}
