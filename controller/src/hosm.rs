//! Higher-order sliding-mode (HOSM) laws of Eq. (11) and Levant's quasi-continuous alternative.
//!
//! Every law is written in its *normalized* form `U(s, ṡ, …, s^(ρ−1)) ∈ [−1, 1]`, homogeneous of
//! degree 0 with the weights `deg s^(k) = ρ − k`; the applied control is `v_sm = −γ λ^ρ U(s, ṡ/λ, …,
//! s^(ρ−1)/λ^(ρ−1))` (see [`SlidingLaw`]).
//!
//! Time scale λ (Levant's homogeneity): if `s(t)` is a closed-loop solution of `s^(ρ) = h(t) + v_sm`
//! for λ = 1, then `s̃(t) = s(λt)` solves the closed loop with time scale λ and disturbance
//! `λ^ρ h(λt)`, because `s̃^(ρ)(t) = λ^ρ s^(ρ)(λt)` and `s^(k)(λt) = s̃^(k)(t)/λ^k`. So from the same
//! `s(0)` (derivatives scaled by λ^k) the transient is the same curve run λ times faster: the
//! convergence time is divided by λ, and the admissible disturbance bound is multiplied by λ^ρ.
//!
//! The laws run in the controller's scalar [`Real`] (`f64` or `f32`); their constants (`γ λ^ρ`,
//! `λ^−k`, the coefficients' powers) are computed in `f64` from the configuration and rounded to
//! it once, when a [`SlidingLaw`] is built.
use crate::real::{array_from_f64, Real};

/// The sign of x as −1, 0 or 1 with `sign(0) = 0` (and `sign(NaN) = 0`, so a law never emits
/// NaN): two compares, no branch.
#[inline]
fn sign<R: Real>(x: R) -> i32 {
    i32::from(x > R::ZERO) - i32::from(x < R::ZERO)
}

/// `sgn` of Eq. (11): [`sign`] as a float.
#[inline]
fn sgn<R: Real>(x: R) -> R {
    R::from_i32(sign(x))
}

/// `|s|^(3/4)`, as `(|s|^(1/4))^3` with two square roots (no `powf`).
#[inline]
fn abs_pow_3_4<R: Real>(s: R) -> R {
    let w = s.abs().sqrt().sqrt();
    w * w * w
}

/// `sign(a + β r sgn_b)` for `r = d^(1/p) ≥ 0`, decided without the root: when the two terms have
/// opposite signs, `|a| ≷ β r ⇔ |a|^p ≷ β^p d` (`a_p = |a|^p`, `beta_p = β^p` given by the caller),
/// i.e. the sign of `a_p − β^p d` (a correctly rounded difference has the exact difference's sign).
/// All cases are computed and selected without branches (the signs chatter).
#[inline]
fn sign_sum<R: Real>(a: R, a_p: R, sgn_b: i32, beta_p: R, d: R) -> i32 {
    let sa = sign(a);
    // With sa = −sgn_b ≠ 0: sa if |a| wins, sgn_b = −sa if β r wins, 0 on a tie.
    let opposed = sa * sign(a_p - beta_p * d);
    if sgn_b == 0 || d == R::ZERO || sa == sgn_b {
        sa
    } else if sa == 0 {
        sgn_b
    } else {
        opposed
    }
}

/// Levant's nested 4-sliding controller, Eq. (11) with coefficients `beta = [β1, β2, β3]`
/// (paper: ½, 1, 3):
/// `U = sgn(s⃛ + β3 (s̈⁶ + ṡ⁴ + |s|³)^(1/12) sgn(s̈ + β2 (ṡ⁴ + |s|³)^(1/6) sgn(ṡ + β1 |s|^(3/4) sgn s)))`.
///
/// Only signs are needed, so each `sgn(a + β d^(1/p) sgn b)` compares `|a|^p` with `β^p d`
/// instead of taking the root (exact in real arithmetic; the powers stay finite and normal for
/// |s^(k)| in about 1e-25..1e25 in `f64` — in `f32` the twelfth power of s⃛ only for about
/// 1e-3..1e3 — outside which the result is still a valid ±1/0, never NaN).
pub fn nested4<R: Real>(s: &[R; 4], beta: &[f64; 3]) -> R {
    nested4_with(s, &NestedPowers::new(beta))
}

/// The powers `β1⁴, β2⁶, β3¹²` the root-free comparisons of [`nested4`] need (computed in
/// `f64`, rounded to `R`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct NestedPowers<R>([R; 3]);

impl<R: Real> NestedPowers<R> {
    fn new(beta: &[f64; 3]) -> Self {
        let b1_2 = beta[0] * beta[0];
        let b2_2 = beta[1] * beta[1];
        let b3_4 = (beta[2] * beta[2]) * (beta[2] * beta[2]);
        NestedPowers(array_from_f64(&[
            b1_2 * b1_2,
            b2_2 * b2_2 * b2_2,
            b3_4 * b3_4 * b3_4,
        ]))
    }
}

/// [`nested4`] with the coefficients' powers precomputed.
#[inline]
fn nested4_with<R: Real>(s: &[R; 4], beta_p: &NestedPowers<R>) -> R {
    let [s0, s1, s2, s3] = *s;
    let [b1_4, b2_6, b3_12] = beta_p.0;
    let a3 = s0.abs() * s0 * s0; // |s|³
    let s1_2 = s1 * s1;
    let s1_4 = s1_2 * s1_2;
    let s2_2 = s2 * s2;
    let s2_6 = s2_2 * s2_2 * s2_2;
    let s3_4 = (s3 * s3) * (s3 * s3);
    // σ1 = sgn(ṡ + β1 (|s|³)^(1/4) sgn s)
    let sigma1 = sign_sum(s1, s1_4, sign(s0), b1_4, a3);
    // σ2 = sgn(s̈ + β2 (ṡ⁴ + |s|³)^(1/6) σ1)
    let d2 = s1_4 + a3;
    let sigma2 = sign_sum(s2, s2_6, sigma1, b2_6, d2);
    // U = sgn(s⃛ + β3 (s̈⁶ + ṡ⁴ + |s|³)^(1/12) σ2)
    R::from_i32(sign_sum(s3, s3_4 * s3_4 * s3_4, sigma2, b3_12, s2_6 + d2))
}

/// `φ/N` with the convention `0/0 = 0` (at the origin of the quasi-continuous law).
#[inline]
fn ratio<R: Real>(phi: R, n: R) -> R {
    if n > R::ZERO {
        phi / n
    } else {
        R::ZERO
    }
}

/// Levant's quasi-continuous 4-sliding controller (A. Levant, "Quasi-continuous high-order
/// sliding-mode controllers", IEEE TAC 50(11), 2005), with `beta = [β1, β2, β3]` (Levant's r = 4
/// example: ½, 1, 3, the same as the nested law's):
/// `φ1 = ṡ + β1|s|^(3/4) sgn s`, `N1 = |ṡ| + β1|s|^(3/4)`,
/// `φ2 = s̈ + β2 N1^(2/3) φ1/N1`, `N2 = |s̈| + β2 N1^(2/3)`,
/// `φ3 = s⃛ + β3 N2^(1/2) φ2/N2`, `N3 = |s⃛| + β3 N2^(1/2)`, `U = φ3/N3`.
/// Continuous everywhere except at `s = ṡ = s̈ = s⃛ = 0` (where `U = 0`); `|U| ≤ 1`.
pub fn quasi_continuous4<R: Real>(s: &[R; 4], beta: &[R; 3]) -> R {
    let [s0, s1, s2, s3] = *s;
    let a = beta[0] * abs_pow_3_4(s0);
    let phi1 = s1 + a * sgn(s0);
    let n1 = s1.abs() + a;
    let c1 = n1.cbrt();
    let b2 = beta[1] * c1 * c1; // β2 N1^(2/3)
    let phi2 = s2 + b2 * ratio(phi1, n1);
    let n2 = s2.abs() + b2;
    let b3 = beta[2] * n2.sqrt(); // β3 N2^(1/2)
    let phi3 = s3 + b3 * ratio(phi2, n2);
    let n3 = s3.abs() + b3;
    ratio(phi3, n3)
}

/// The second-order sliding-mode law of Eq. (11) for ψ: `U = sgn(ṡ + β |s|^(1/2) sgn s)` (paper: β = 1).
pub fn second_order<R: Real>(s: &[R; 2], beta: R) -> R {
    sgn(s[1] + beta * s[0].abs().sqrt() * sgn(s[0]))
}

/// Which normalized law a channel uses.
#[derive(Clone, Copy, Debug, PartialEq)]
enum LawKind<R> {
    Nested4(NestedPowers<R>),
    QuasiContinuous4([R; 3]),
    SecondOrder(R),
}

/// One channel's law with its gain and time scale folded in:
/// `v_sm = −γ λ^ρ U(s, ṡ/λ, …, s^(ρ−1)/λ^(ρ−1))` (Eq. 11 for λ = 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingLaw<R = f64> {
    kind: LawKind<R>,
    /// `γ λ^ρ`.
    scaled_gain: R,
    /// `λ^−k`, k = 0..3 (entries beyond ρ − 1 unused).
    inverse_scale: [R; 4],
}

impl<R: Real> SlidingLaw<R> {
    fn with_kind(kind: LawKind<R>, relative_degree: i32, gain: f64, time_scale: f64) -> Self {
        let inv = 1.0 / time_scale;
        SlidingLaw {
            kind,
            scaled_gain: R::from_f64(gain * libm::pow(time_scale, f64::from(relative_degree))),
            inverse_scale: array_from_f64(&[1.0, inv, inv * inv, inv * inv * inv]),
        }
    }

    /// Nested 4-SMC, Eq. (11), relative degree 4.
    pub fn nested(gain: f64, time_scale: f64, beta: [f64; 3]) -> Self {
        Self::with_kind(
            LawKind::Nested4(NestedPowers::new(&beta)),
            4,
            gain,
            time_scale,
        )
    }

    /// Quasi-continuous 4-SMC, relative degree 4.
    pub fn quasi_continuous(gain: f64, time_scale: f64, beta: [f64; 3]) -> Self {
        Self::with_kind(
            LawKind::QuasiContinuous4(array_from_f64(&beta)),
            4,
            gain,
            time_scale,
        )
    }

    /// Second-order SMC (the ψ law of Eq. 11), relative degree 2.
    pub fn second_order(gain: f64, time_scale: f64, beta: f64) -> Self {
        Self::with_kind(LawKind::SecondOrder(R::from_f64(beta)), 2, gain, time_scale)
    }

    /// `v_sm` for the sliding vector `[s, ṡ, s̈, s⃛]` (a relative-degree-2 law reads `s, ṡ` only).
    pub fn control(&self, s: &[R; 4]) -> R {
        let k = &self.inverse_scale;
        let u = match self.kind {
            LawKind::Nested4(beta_p) => {
                nested4_with(&[s[0], s[1] * k[1], s[2] * k[2], s[3] * k[3]], &beta_p)
            }
            LawKind::QuasiContinuous4(beta) => {
                quasi_continuous4(&[s[0], s[1] * k[1], s[2] * k[2], s[3] * k[3]], &beta)
            }
            LawKind::SecondOrder(beta) => second_order(&[s[0], s[1] * k[1]], beta),
        };
        -self.scaled_gain * u
    }
}

#[cfg(test)]
mod tests;
