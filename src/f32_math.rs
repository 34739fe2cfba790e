//! Sine, cosine and cube root computed in single precision only, for the `f32` maps
//! ([`crate::maps::f32`]) and the `f32` controller.
//!
//! # Why not `libm`'s
//!
//! `libm`'s `sinf`, `cosf`, `sincosf` and `cbrtf` (ports of musl's) compute in `f64`: the
//! argument reduction multiplies by π/2 in double, the kernels are double polynomials, and
//! `cbrtf`'s iterations are double. On a single-precision FPU (the Crazyflie's Cortex-M4F) every
//! one of those is a software routine of 90–400 instructions, so one `sincosf` costs up to
//! 2,962 instructions and one `cbrtf` up to 1,613 (BENCHMARKS.md, the MCU section before this
//! module): with seven sine–cosine pairs and a dozen cube roots per controller step, they were
//! most of its 20,000. The functions here use `f32` arithmetic and integer arithmetic only.
//!
//! # Accuracy
//!
//! Each result is within 4 unit roundoffs of `f32` (2⁻²⁴) relative to the exact value, the
//! budget the generator's error bound of the `f32` maps assumes for its transcendental
//! functions (`quadflat_codegen::rounding::TRANSCENDENTAL_ROUNDINGS`); the tests check it
//! against the `f64` functions over dense sweeps, including the arguments closest to multiples
//! of π/2 where a reduction in `f32` arithmetic alone would lose every digit.
//!
//! - [`sincos`]: for `|x| ≤ π/4` the polynomials directly. Otherwise the reduction
//!   `x = k·π/2 + r`, `|r| ≤ π/4`, is exact integer arithmetic (Payne and Hanek's, with one
//!   window): with `x = m·2^e` (`m` the 24-bit significand, −24 ≤ e ≤ 104), the 96 bits of 2/π
//!   from bit `max(1, e − 1)` on times `m` are `x · 2/π` modulo 4 (the bits before add multiples
//!   of 4) in fixed point, with an error below 2⁻⁷⁰; `k` mod 4 is its nearest integer's and `r`
//!   the rest, multiplied by `⌊π/2 · 2⁶³⌋` in fixed point and rounded to `f32` once. So `r`
//!   carries one rounding and the result two or three (`r`, the kernel's last addition, its
//!   small terms), for every finite `x`; infinities and NaN give NaN.
//! - Kernels on `|r| ≤ π/4`: the Taylor series, `sin` to `r⁹` and `cos` to `r¹⁰`; the first
//!   omitted terms are below 2.5·10⁻⁹ and 1.2·10⁻¹⁰ relative (`(π/4)¹¹/11!`, `(π/4)¹²/12!`),
//!   a twentieth of a unit roundoff. `cos r = w + ((1 − w) − r²/2 + r⁴ q)` with `w = 1 − r²/2`
//!   (the rounding of `w` recovered exactly, as in musl's `__cos`).
//! - [`cbrt`]: the exponent divided by three on the bits (musl's `cbrtf` start, about 5 correct
//!   bits), one Halley step `t (2x + t³)/(x + 2t³)` (about 15 bits), then one more as a correction
//!   `t + t ((x − t³)/(x + 2t³))` (the quotient first: `t (x − t³)` would underflow for small `x`), whose rounding errors are scaled by the small correction. Zero,
//!   `|x|` below 10⁻³⁰ or from 10³⁰ on (where the cubes would leave the normal range), infinities and NaN go to `libm::cbrtf`.

/// The first 256 bits of 2/π, most significant first (fdlibm's table `ipio2` begins `A2F983
/// 6E4E44 1529FC 2757D1 F534DD C0DB62 95993C 439041 FE5163 ABDEBB C561`): enough for every
/// exponent of `f32` (the module doc).
const TWO_OVER_PI: [u32; 8] = [
    0xa2f9_836e,
    0x4e44_1529,
    0xfc27_57d1,
    0xf534_ddc0,
    0xdb62_9599,
    0x3c43_9041,
    0xfe51_63ab,
    0xdebb_c561,
];
/// `⌊π/2 · 2⁶³⌋`: the first 64 bits of π/2 (π = 0x3.243F6A8885A308D3…).
const PI_OVER_TWO_63: u64 = 0xc90f_daa2_2168_c234;

/// The 32 bits of 2/π from bit `first` on (0-based, from the first bit after the point).
#[inline]
fn two_over_pi_bits(first: usize) -> u128 {
    let (word, offset) = (first / 32, first % 32);
    let pair = (u64::from(TWO_OVER_PI[word]) << 32) | u64::from(TWO_OVER_PI[word + 1]);
    u128::from((pair << offset) >> 32)
}

/// Bits `first … first + 95` of 2/π, as an integer.
#[inline]
fn two_over_pi_window(first: usize) -> u128 {
    (two_over_pi_bits(first) << 64)
        | (two_over_pi_bits(first + 32) << 32)
        | two_over_pi_bits(first + 64)
}

/// Where [`cbrt`] iterates: its cubes stay normal `f32`s and its sums finite.
const CBRT_RANGE: (f32, f32) = (1.0e-30, 1.0e30);

/// `sin r` for `|r| ≤ π/4` (a few ulp beyond is harmless).
#[inline]
fn sin_kernel(r: f32) -> f32 {
    const S1: f32 = -1.0 / 6.0;
    const S2: f32 = 1.0 / 120.0;
    const S3: f32 = -1.0 / 5_040.0;
    const S4: f32 = 1.0 / 362_880.0;
    let z = r * r;
    r + r * z * (S1 + z * (S2 + z * (S3 + z * S4)))
}

/// `cos r` for `|r| ≤ π/4`.
#[inline]
fn cos_kernel(r: f32) -> f32 {
    const C2: f32 = 1.0 / 24.0;
    const C3: f32 = -1.0 / 720.0;
    const C4: f32 = 1.0 / 40_320.0;
    const C5: f32 = -1.0 / 3_628_800.0;
    let z = r * r;
    let half = 0.5 * z;
    let w = 1.0 - half;
    w + (((1.0 - w) - half) + z * z * (C2 + z * (C3 + z * (C4 + z * C5))))
}

/// `2^n` for `n` in the normal range of `f32` (−126 ≤ n ≤ 127), exactly.
#[inline]
fn power_of_two(n: i32) -> f32 {
    debug_assert!((-126..=127).contains(&n));
    #[allow(clippy::cast_sign_loss)] // 127 + n ≥ 1
    f32::from_bits(((127 + n) as u32) << 23)
}

/// `(k mod 4, r)` with `|x| = k·π/2 + r`, `|r| ≤ π/4`, for finite `|x| > π/4` (see the module
/// doc): `r` rounded once.
#[inline]
fn reduce(ax: f32) -> (u32, f32) {
    let bits = ax.to_bits();
    let significand = u128::from((bits & 0x007f_ffff) | 0x0080_0000);
    // ax = significand · 2^e with e = exponent − 150 ∈ [−24, 104].
    #[allow(clippy::cast_possible_wrap)]
    let e = ((bits >> 23) as i32) - 150;
    // The bits of 2/π from j0 = max(1, e − 1) on (1-based): those before contribute multiples
    // of 4 to ax · 2/π, which leave k mod 4 and r unchanged.
    #[allow(clippy::cast_sign_loss)]
    let first = (e - 2).max(0) as usize;
    // ax · 2/π mod 4 in fixed point with 95 − e + j0 ∈ [94, 120] fractional bits, below 2¹²⁰
    // (a 24-bit significand times 96 bits).
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    let fraction_bits = (95 + 1 + first as i32 - e) as u32;
    let product = significand * two_over_pi_window(first);
    let half = 1_u128 << (fraction_bits - 1);
    let k = (product + half) >> fraction_bits;
    // The rest, ax · 2/π − k ∈ [−1/2, 1/2), in units of 2^−fraction_bits: never zero (that
    // would need 2^fraction_bits to divide significand · window, i.e. a window with 71 or more
    // trailing zeros; the test `no_window_of_two_over_pi_ends_in_71_zeros` checks there is none).
    let (negative, rest) = match product.checked_sub(k << fraction_bits) {
        Some(rest) => (false, rest),
        None => (true, (k << fraction_bits) - product),
    };
    debug_assert!(rest != 0);
    let shift = rest.leading_zeros();
    #[allow(clippy::cast_possible_truncation)] // the top 64 bits
    let top = ((rest << shift) >> 64) as u64;
    // r = top · 2^(64 − shift − fraction_bits) · π/2 = high · 2^(65 − shift − fraction_bits).
    #[allow(clippy::cast_possible_truncation)]
    let high = ((u128::from(top) * u128::from(PI_OVER_TWO_63)) >> 64) as u64;
    #[allow(clippy::cast_precision_loss)] // the one rounding of r
    let scaled = (high as f32) * power_of_two(-63); // in [0.5, 2): exact
    #[allow(clippy::cast_possible_wrap)]
    let r = scaled * power_of_two(128 - shift as i32 - fraction_bits as i32);
    #[allow(clippy::cast_possible_truncation)] // k mod 4
    let quadrant = (k & 3) as u32;
    (quadrant, if negative { -r } else { r })
}

/// `(sin x, cos x)` in `f32` arithmetic (the module doc: within 4 unit roundoffs).
#[must_use]
#[inline]
pub fn sincos(x: f32) -> (f32, f32) {
    let ax = x.abs();
    let (quadrant, r) = if ax <= core::f32::consts::FRAC_PI_4 {
        (0, ax)
    } else if ax.is_finite() {
        reduce(ax)
    } else {
        return (f32::NAN, f32::NAN);
    };
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    let (sin_ax, cos_ax) = match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    // sin is odd, cos even (the kernels at +0 give +0: sin(−0) = −0).
    (
        if x.is_sign_negative() {
            -sin_ax
        } else {
            sin_ax
        },
        cos_ax,
    )
}

/// `sin x` in `f32` arithmetic (as [`sincos`]).
#[must_use]
#[inline]
pub fn sin(x: f32) -> f32 {
    sincos(x).0
}

/// `cos x` in `f32` arithmetic (as [`sincos`]).
#[must_use]
#[inline]
pub fn cos(x: f32) -> f32 {
    sincos(x).1
}

/// `∛x` in `f32` arithmetic (the module doc: within 4 unit roundoffs).
#[must_use]
#[inline]
pub fn cbrt(x: f32) -> f32 {
    let ax = x.abs();
    if !(CBRT_RANGE.0..CBRT_RANGE.1).contains(&ax) {
        return libm::cbrtf(x);
    }
    // musl's start: the biased exponent divided by three, 709958130 = (127 − 127/3 − 0.0331)·2²³.
    let mut t = f32::from_bits(ax.to_bits() / 3 + 709_958_130);
    let cube = t * t * t;
    t *= (ax + ax + cube) / (ax + cube + cube);
    let cube = t * t * t;
    t += t * ((ax - cube) / (ax + cube + cube));
    if x.is_sign_negative() {
        -t
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::eprintln;

    use super::{cbrt, cos, sin, sincos, two_over_pi_window, CBRT_RANGE, TWO_OVER_PI};

    /// The budget of the module doc, in unit roundoffs of `f32` relative to the exact value: the
    /// generator's assumption for the maps' sine and cosine.
    const BUDGET: f64 = quadflat_codegen::rounding::TRANSCENDENTAL_ROUNDINGS;
    const UNIT_ROUNDOFF: f64 = 1.0 / 16_777_216.0;

    fn roundings(got: f32, exact: f64) -> f64 {
        if exact == 0.0 {
            return if got == 0.0 { 0.0 } else { f64::INFINITY };
        }
        (f64::from(got) - exact).abs() / (UNIT_ROUNDOFF * exact.abs())
    }

    /// Worst relative error of `sincos` (and `sin`, `cos`) against `libm`'s `f64` functions.
    fn worst_sincos(arguments: impl Iterator<Item = f32>) -> (f64, f32) {
        let mut worst = (0.0_f64, 0.0_f32);
        for x in arguments {
            let (s, c) = sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits())
            );
            let exact = libm::sincos(f64::from(x));
            let e = roundings(s, exact.0).max(roundings(c, exact.1));
            if e > worst.0 {
                worst = (e, x);
            }
        }
        worst
    }

    #[test]
    fn sincos_is_within_budget_on_a_dense_sweep() {
        // Every 127th f32 from 0 to 2²⁴ (10⁷; negative arguments by the symmetry checked below).
        let (worst, at) = worst_sincos(
            (0..16_777_216.0_f32.to_bits())
                .step_by(127)
                .map(f32::from_bits),
        );
        eprintln!("below 2^24: worst {worst:.3} unit roundoffs at x = {at:e}");
        assert!(
            worst <= BUDGET,
            "worst {worst} unit roundoffs at x = {at:e}"
        );
        // Every 101st f32 from 2²⁴ to the largest: every window of 2/π.
        let large = (16_777_216.0_f32.to_bits()..=f32::MAX.to_bits()).step_by(101);
        let (worst, at) = worst_sincos(large.map(f32::from_bits));
        eprintln!("from 2^24 on: worst {worst:.3} unit roundoffs at x = {at:e}");
        assert!(
            worst <= BUDGET,
            "worst {worst} unit roundoffs at x = {at:e}"
        );
    }

    /// The f32 arguments nearest to multiples of π/2 below 2²⁴ (the f32 on either side of every
    /// 7th multiple): there |sin| or |cos| is tiny and a reduction that is not exact to far
    /// below the argument's ulp loses every digit.
    #[test]
    fn sincos_is_within_budget_next_to_multiples_of_half_pi() {
        let near = (1..10_680_000_u32).step_by(7).flat_map(|k| {
            let multiple = f64::from(k) * core::f64::consts::FRAC_PI_2;
            #[allow(clippy::cast_possible_truncation)]
            let x = multiple as f32;
            [
                f32::from_bits(x.to_bits() - 1),
                x,
                f32::from_bits(x.to_bits() + 1),
            ]
        });
        let (worst, at) = worst_sincos(near);
        eprintln!("next to multiples of pi/2: worst {worst:.3} unit roundoffs at x = {at:e}");
        assert!(
            worst <= BUDGET,
            "worst {worst} unit roundoffs at x = {at:e}"
        );
    }

    /// The table's first 53 bits are `f64`'s 2/π (correctly rounded, so equal once the table's
    /// 54th bit is rounded in), and the remainder of the reduction is never zero (its comment).
    #[test]
    fn two_over_pi_is_the_constant_and_no_window_of_it_ends_in_71_zeros() {
        let top = (u64::from(TWO_OVER_PI[0]) << 32) | u64::from(TWO_OVER_PI[1]);
        // 2/π = 0.101…₂: its 53 significant bits from the first, rounded at the 54th.
        let rounded = (top >> 11) + ((top >> 10) & 1);
        assert_eq!(
            rounded,
            (core::f64::consts::FRAC_2_PI * 2.0_f64.powi(53)) as u64
        );
        for first in 0..=102 {
            assert!(
                two_over_pi_window(first).trailing_zeros() < 71,
                "window {first}"
            );
        }
    }

    #[test]
    fn sincos_has_the_symmetries_and_the_special_values() {
        // π/4 in f32 and the f32 after it: the last argument of the kernels alone, the first
        // reduced one.
        let quarter = core::f32::consts::FRAC_PI_4;
        for x in [
            0.1_f32,
            quarter,
            f32::from_bits(quarter.to_bits() + 1),
            1.0,
            3.0,
            40.0,
            1.0e5,
            1.6e7,
            1.0e20,
            3.0e38,
        ] {
            let (s, c) = sincos(x);
            let (sn, cn) = sincos(-x);
            assert_eq!((sn.to_bits(), cn.to_bits()), ((-s).to_bits(), c.to_bits()));
        }
        assert_eq!(sincos(0.0).0.to_bits(), 0.0_f32.to_bits());
        assert_eq!(sincos(-0.0).0.to_bits(), (-0.0_f32).to_bits());
        assert_eq!(sincos(0.0).1, 1.0);
        assert_eq!(sincos(1.0e-30), (1.0e-30, 1.0));
        let tiny = f32::from_bits(1); // the smallest subnormal
        assert_eq!(sincos(tiny), (tiny, 1.0));
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = sincos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}: {s} {c}");
        }
    }

    #[test]
    fn cbrt_is_within_budget_over_the_normal_range() {
        let mut worst = (0.0_f64, 0.0_f32);
        // Every 97th positive normal f32 (libm's below 1e-30 and from 1e30 on), and its negative.
        let (lo, hi) = (f32::MIN_POSITIVE.to_bits(), f32::MAX.to_bits());
        for x in (lo..hi).step_by(97).map(f32::from_bits) {
            let got = cbrt(x);
            assert_eq!(cbrt(-x).to_bits(), (-got).to_bits());
            let e = roundings(got, libm::cbrt(f64::from(x)));
            if e > worst.0 {
                worst = (e, x);
            }
        }
        eprintln!("worst {:.3} unit roundoffs at x = {:e}", worst.0, worst.1);
        assert!(
            worst.0 <= BUDGET,
            "worst {} unit roundoffs at x = {:e}",
            worst.0,
            worst.1
        );
    }

    #[test]
    fn cbrt_of_perfect_cubes_and_special_values() {
        for n in 1..=200_u16 {
            let root = f32::from(n) / 8.0;
            // root³ is exact in f32 (at most 24 bits): the cube root must come back within the
            // budget, and the small ones exactly.
            let cube = root * root * root;
            let got = cbrt(cube);
            assert!(
                roundings(got, f64::from(root)) <= BUDGET,
                "∛{cube} = {got}, not {root}"
            );
        }
        assert_eq!(cbrt(27.0), 3.0);
        assert_eq!(cbrt(-8.0), -2.0);
        assert_eq!(cbrt(0.0).to_bits(), 0.0_f32.to_bits());
        assert_eq!(cbrt(-0.0).to_bits(), (-0.0_f32).to_bits());
        let tiny = f32::from_bits(1);
        assert_eq!(cbrt(tiny), libm::cbrtf(tiny));
        assert_eq!(cbrt(f32::INFINITY), f32::INFINITY);
        assert_eq!(cbrt(f32::NEG_INFINITY), f32::NEG_INFINITY);
        assert!(cbrt(f32::NAN).is_nan());
        for x in [CBRT_RANGE.0 / 2.0, CBRT_RANGE.1, 3.0e38] {
            assert_eq!(cbrt(x), libm::cbrtf(x));
        }
    }
}
