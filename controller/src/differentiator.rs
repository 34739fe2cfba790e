//! Discrete arbitrary-order Levant robust exact differentiator.
//!
//! Continuous form (A. Levant, "Higher-order sliding modes, differentiation and output-feedback
//! control", IJC 76(9/10), 2003, written in its equivalent non-recursive form as in Livne & Levant
//! 2014 below), for a signal f with `|f^(n+1)| ≤ L`:
//!
//! ```text
//! ż_i = −λ̃_{n−i} L^((i+1)/(n+1)) ⌊z0 − f⌉^((n−i)/(n+1)) + z_{i+1},   i = 0..n−1
//! ż_n = −λ̃_0 L sgn(z0 − f)                                            (⌊e⌉^p = |e|^p sgn e)
//! ```
//!
//! Discretization (M. Livne, A. Levant, "Proper discretization of homogeneous differentiators",
//! Automatica 50(8), 2014): with sample time τ and `e = z0(t_j) − f(t_j)`,
//!
//! ```text
//! z_i(t_{j+1}) = z_i + τ (−λ̃_{n−i} L^((i+1)/(n+1)) ⌊e⌉^((n−i)/(n+1)) + z_{i+1})
//!                    + Σ_{l=i+2..n} z_l τ^(l−i)/(l−i)!
//! z_n(t_{j+1}) = z_n − τ λ̃_0 L sgn e
//! ```
//!
//! The Taylor terms make the scheme exact on polynomials of degree n, so in the absence of noise
//! the asymptotic accuracy keeps the theoretical order `|z_i − f^(i)| ≤ μ_i L τ^(n−i+1)`.
//!
//! **Known input**: when a part u of `f^(n+1)` is known
//! (the controller's own command: x⁗ = v under the controller's model with the feedback law),
//! `ż_n = u − λ̃_0 L sgn(z0 − f)` and the Taylor terms carry `u τ^(n+1−i)/(n+1−i)!`, so L need
//! only bound the unknown part `|f^(n+1) − u|`. With noise of size ε on f, Levant's accuracy
//! `|z_i − f^(i)| ~ μ_i L^(i/(n+1)) ε^((n+1−i)/(n+1))` then scales with that smaller L (the
//! model-aided differentiator of `DifferentiatorConfig::model_input`;
//! [`Differentiator::update_with_input`]).
//!
//! Coefficients: the non-recursive λ̃ follow from Levant's recursive sequence λ0..λ5 = 1.1, 1.5, 2,
//! 3, 5, 7 (one sequence valid for every order up to 5) by substituting each recursive stage into
//! the next: `λ̃_n = λ_n`, `λ̃_{k−1} = λ_{k−1} λ̃_k^((k−1)/k)`. For n = 3 this gives the published
//! non-recursive set 1.1, 3.06, 4.16, 3 (checked by a test); see [`coefficients`].
//!
//! The estimates and the update run in the controller's scalar [`Real`]; the gains and the
//! Taylor coefficients are computed in `f64` and rounded to it once, in [`Differentiator::new`].
use crate::real::{array_from_f64, Real};

/// Highest supported differentiator order.
pub const MAX_ORDER: usize = 5;

/// Levant's recursive-form parameters λ0..λ5.
const RECURSIVE: [f64; MAX_ORDER + 1] = [1.1, 1.5, 2.0, 3.0, 5.0, 7.0];

/// Non-recursive coefficients `[λ̃_0, …, λ̃_n]` for order n (1..=MAX_ORDER), computed from
/// Levant's recursive-form parameters λ0..λ5 (1.1, 1.5, 2, 3, 5, 7) by the conversion in the module doc (at construction: it calls `pow`).
pub fn coefficients(order: usize) -> [f64; MAX_ORDER + 1] {
    let mut c = [0.0; MAX_ORDER + 1];
    c[order] = RECURSIVE[order];
    for k in (1..=order).rev() {
        c[k - 1] = RECURSIVE[k - 1] * libm::pow(c[k], (k - 1) as f64 / k as f64);
    }
    c
}

/// One channel's differentiator state and precomputed constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Differentiator<R = f64> {
    order: usize,
    tau: R,
    /// Estimates z_0..z_n of f, ḟ, …, f^(n) at the current sample.
    z: [R; MAX_ORDER + 1],
    /// `τ λ̃_{n−i} L^((i+1)/(n+1))`, i = 0..n.
    gain: [R; MAX_ORDER + 1],
    /// `τ^k / k!`, k = 0..n+1.
    taylor: [R; MAX_ORDER + 2],
}

impl<R: Real> Differentiator<R> {
    /// Order n in 1..=MAX_ORDER (checked by the configuration), Lipschitz constant L > 0,
    /// sample time τ > 0; estimates start at zero (see [`Differentiator::set`]).
    pub fn new(order: usize, lipschitz: f64, tau: f64) -> Self {
        let lambda = coefficients(order);
        let mut gain = [0.0; MAX_ORDER + 1];
        let mut taylor = [0.0; MAX_ORDER + 2];
        let mut t = 1.0;
        for i in 0..=order {
            let exponent = (i + 1) as f64 / (order + 1) as f64;
            gain[i] = tau * lambda[order - i] * libm::pow(lipschitz, exponent);
            taylor[i] = t;
            t *= tau / (i + 1) as f64;
        }
        taylor[order + 1] = t;
        Differentiator {
            order,
            tau: R::from_f64(tau),
            z: [R::ZERO; MAX_ORDER + 1],
            gain: array_from_f64(&gain),
            taylor: array_from_f64(&taylor),
        }
    }

    /// Overwrite the estimates (entries beyond the order are ignored).
    pub fn set(&mut self, estimates: &[R; MAX_ORDER + 1]) {
        let n = self.order + 1;
        self.z[..n].copy_from_slice(&estimates[..n]);
    }

    /// The estimates of f, ḟ, …, f^(n) at the current sample (zeros beyond n).
    pub fn estimates(&self) -> &[R; MAX_ORDER + 1] {
        &self.z
    }

    /// `|e|^(1/(n+1))` by root compositions (`pow` only for n = 4, the fifth root).
    fn root(&self, a: R) -> R {
        match self.order {
            1 => a.sqrt(),
            2 => a.cbrt(),
            3 => a.sqrt().sqrt(),
            5 => a.cbrt().sqrt(),
            _ => a.powf(R::from_f64(0.2)),
        }
    }

    /// Advance from the current sample to the next one, given the measurement f at the current
    /// sample.
    pub fn update(&mut self, f: R) {
        let n = self.order;
        let e = self.z[0] - f;
        let sign = if e > R::ZERO {
            R::ONE
        } else if e < R::ZERO {
            -R::ONE
        } else {
            R::ZERO
        };
        let w = self.root(e.abs());
        // |e|^((n−i)/(n+1)) for i = n−1 down to 0 is w, w², …: build it from the bottom up.
        let mut next = self.z;
        let mut power = R::ONE;
        next[n] = self.z[n] - self.gain[n] * sign;
        for i in (0..n).rev() {
            power *= w;
            let mut acc = self.z[i] + self.tau * self.z[i + 1] - self.gain[i] * power * sign;
            for l in (i + 2)..=n {
                acc += self.z[l] * self.taylor[l - i];
            }
            next[i] = acc;
        }
        self.z = next;
    }

    /// [`Differentiator::update`] with the known part `input` of `f^(n+1)` over the sample
    /// (module doc, "Known input"): its Taylor terms `input τ^(n+1−i)/(n+1−i)!` added to each
    /// z_i.
    pub fn update_with_input(&mut self, f: R, input: R) {
        self.update(f);
        let n = self.order;
        for (i, z) in self.z[..=n].iter_mut().enumerate() {
            *z += input * self.taylor[n + 1 - i];
        }
    }
}

#[cfg(test)]
mod tests;
