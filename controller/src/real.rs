//! The scalar the controller computes in: `f64` (the default, the paper's runs) or `f32` (a
//! flight computer with a single-precision FPU, e.g. the Crazyflie's Cortex-M4F).
//!
//! [`Real`] is what the per-sample code needs and no more: the field operations and
//! comparisons, the handful of `libm` functions the laws, the differentiator and the guards call
//! (`f64`: `sqrt`, `cbrt`, `pow`, `round`, `sincos`, `atan2`; `f32`: `sqrtf`, `powf`, `roundf`,
//! `atan2f`, and for the cube root and the sine and cosine [`quadflat::f32_math`]'s, which
//! compute in `f32` where `libm`'s compute in `f64`), the maps of [`quadflat::maps::Scalar`], and
//! the conversions from and to `f64` at the controller's edges. The configuration stays `f64`; what the
//! controller derives from it (gains, time scales, Taylor coefficients, limits) is computed in
//! `f64` when it is built and rounded to the scalar once ([`Real::from_f64`]).
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub};

use quadflat::maps::Scalar;

/// A floating-point type the controller runs in: implemented for `f64` and `f32` (sealed: its
/// supertrait `Compiled` compiles the controller's step for each, in this crate).
pub trait Real:
    Scalar
    + crate::controller::sealed::Compiled
    + Debug
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + MulAssign
{
    const ZERO: Self;
    const ONE: Self;
    /// π, rounded to this type.
    const PI: Self;
    /// 2π, rounded to this type.
    const TAU: Self;

    /// `x` rounded to the nearest value of this type (exact for `f64`).
    fn from_f64(x: f64) -> Self;
    /// This value as an `f64` (exact for both types), for errors and diagnostics.
    fn to_f64(self) -> f64;
    /// A small integer (a sign −1, 0, 1), exactly.
    fn from_i32(n: i32) -> Self;
    fn is_finite(self) -> bool;
    fn is_nan(self) -> bool;
    fn abs(self) -> Self;
    /// The smaller of the two (the other if one is NaN), as `f64::min`.
    fn min(self, other: Self) -> Self;
    /// The larger of the two (the other if one is NaN), as `f64::max`.
    fn max(self, other: Self) -> Self;
    /// `self` restricted to `[lo, hi]`, as `f64::clamp`.
    fn clamp(self, lo: Self, hi: Self) -> Self;
    fn sqrt(self) -> Self;
    fn cbrt(self) -> Self;
    fn powf(self, exponent: Self) -> Self;
    /// Rounded to the nearest integer, halves away from zero.
    fn round(self) -> Self;
    /// `(sin self, cos self)` by one argument reduction.
    fn sincos(self) -> (Self, Self);
    /// `atan2(self, x)`: the angle of `(x, self)`.
    fn atan2(self, x: Self) -> Self;
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const PI: f64 = core::f64::consts::PI;
    const TAU: f64 = core::f64::consts::TAU;

    #[inline(always)]
    fn from_f64(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_i32(n: i32) -> f64 {
        f64::from(n)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        libm::fabs(self)
    }
    #[inline(always)]
    fn min(self, other: f64) -> f64 {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> f64 {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        libm::sqrt(self)
    }
    #[inline(always)]
    fn cbrt(self) -> f64 {
        libm::cbrt(self)
    }
    #[inline(always)]
    fn powf(self, exponent: f64) -> f64 {
        libm::pow(self, exponent)
    }
    #[inline(always)]
    fn round(self) -> f64 {
        libm::round(self)
    }
    #[inline(always)]
    fn sincos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const PI: f32 = core::f32::consts::PI;
    const TAU: f32 = core::f32::consts::TAU;

    #[inline(always)]
    #[allow(clippy::cast_possible_truncation)] // the rounding to f32 is the point
    fn from_f64(x: f64) -> f32 {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    #[allow(clippy::cast_precision_loss)] // a sign: −1, 0 or 1
    fn from_i32(n: i32) -> f32 {
        n as f32
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline(always)]
    fn abs(self) -> f32 {
        libm::fabsf(self)
    }
    #[inline(always)]
    fn min(self, other: f32) -> f32 {
        f32::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: f32) -> f32 {
        f32::max(self, other)
    }
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> f32 {
        f32::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn sqrt(self) -> f32 {
        libm::sqrtf(self)
    }
    #[inline(always)]
    fn cbrt(self) -> f32 {
        quadflat::f32_math::cbrt(self)
    }
    #[inline(always)]
    fn powf(self, exponent: f32) -> f32 {
        libm::powf(self, exponent)
    }
    #[inline(always)]
    fn round(self) -> f32 {
        libm::roundf(self)
    }
    #[inline(always)]
    fn sincos(self) -> (f32, f32) {
        quadflat::f32_math::sincos(self)
    }
    #[inline(always)]
    fn atan2(self, x: f32) -> f32 {
        libm::atan2f(self, x)
    }
}

/// `x` of an `f64` array rounded to the scalar `R`, component by component.
#[inline(always)]
pub(crate) fn array_from_f64<R: Real, const N: usize>(x: &[f64; N]) -> [R; N] {
    x.map(R::from_f64)
}
