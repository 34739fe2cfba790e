//! The integrator's attitude shortcuts, on top of the model's [`Attitude`] (which stays the
//! plain oracle of the flat maps): the sines and cosines of an RK4 stage's attitude by angle
//! addition from the step's start, and Rᵀ w by elementary rotations.

use quadflat::model::Attitude;

/// Largest angle increment [rad] for which [`StageAttitude::displaced`] uses the short Taylor
/// polynomials of [`small_sincos`] instead of `libm::sincos` (see there for the error bound).
/// RK4 stage increments are (h/2 or h)·Φ̇: 1e-4 s · 39 rad/s is still inside.
const SMALL_INCREMENT: f64 = 1.0 / 256.0;

/// (sin d, cos d) for |d| ≤ [`SMALL_INCREMENT`] = 2⁻⁸ by Taylor polynomials of degree 5 and 4.
/// The first omitted terms, |d|⁷/7! ≤ 2.8e-21 (a relative 7e-19 of sin d, less for smaller d)
/// and d⁶/6! ≤ 4.9e-18, are far below the rounding of the results (2⁻⁵³ ≈ 1.1e-16 relative).
#[inline(always)]
fn small_sincos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sin = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0));
    let cos = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0));
    (sin, cos)
}

/// What the plant's integrator and disturbance need of an attitude beyond model (1).
pub trait StageAttitude {
    /// The attitude at the angles `self + delta` (each sum rounded as `angle + delta` is), for
    /// the small increments of an integrator stage: when every increment is at most 2⁻⁸ rad, the
    /// sines and cosines come from this attitude's by angle addition with (sin δ, cos δ) from a
    /// short polynomial (a few roundings of ~2⁻⁵³, as accurate as `libm::sincos` to within
    /// 2 ulp); otherwise from `libm::sincos` of the new angles.
    fn displaced(&self, delta: [f64; 3]) -> Attitude;

    /// Rᵀ w: a world-frame vector `w` in body coordinates, as the three elementary rotations
    /// Ry(θ)ᵀ Rx(φ)ᵀ Rz(ψ)ᵀ w (12 products instead of the 9 of R plus the 9 of Rᵀ w).
    fn to_body(&self, w: &[f64; 3]) -> [f64; 3];
}

impl StageAttitude for Attitude {
    #[inline(always)]
    fn displaced(&self, delta: [f64; 3]) -> Attitude {
        let [phi, theta, psi] = self.angles();
        let angles = [phi + delta[0], theta + delta[1], psi + delta[2]];
        let small = delta.iter().all(|d| d.abs() <= SMALL_INCREMENT);
        if !small {
            return Attitude::new(angles[0], angles[1], angles[2]);
        }
        // One branch for the three angles, so the polynomials vectorise.
        let increments = delta.map(small_sincos);
        let [(sf, cf), (st, ct), (sp, cp)] = self.sin_cos();
        let [(sdf, cdf), (sdt, cdt), (sdp, cdp)] = increments;
        Attitude::from_sin_cos(
            angles,
            [
                (sf * cdf + cf * sdf, cf * cdf - sf * sdf),
                (st * cdt + ct * sdt, ct * cdt - st * sdt),
                (sp * cdp + cp * sdp, cp * cdp - sp * sdp),
            ],
        )
    }

    #[inline]
    fn to_body(&self, w: &[f64; 3]) -> [f64; 3] {
        let [(sf, cf), (st, ct), (sp, cp)] = self.sin_cos();
        // Rz(ψ)ᵀ, then Rx(φ)ᵀ, then Ry(θ)ᵀ.
        let (a, b) = (cp * w[0] + sp * w[1], cp * w[1] - sp * w[0]);
        let (b, c) = (cf * b + sf * w[2], cf * w[2] - sf * b);
        [ct * a - st * c, b, st * a + ct * c]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// `displaced` against a fresh `Attitude::new` at the rounded sums. Both sides round: the
    /// angle addition takes a few roundings of 2⁻⁵³ on values ≤ 1 (≤ 4.4e-16 together with
    /// libm's own < 1 ulp), and `new` sees fl(angle + δ), which differs from the exact sum that
    /// `displaced` represents by up to 2⁻⁵³ |angle|. Tolerance 1e-15 + 2⁻⁵² |angle|; a wrong sign
    /// or a missing Taylor term is off by orders of magnitude more (δ⁵/120 = 8e-15 at 2⁻⁸).
    #[test]
    fn displaced_matches_fresh_trigonometry() {
        let bases = [
            [0.0, 0.0, 0.0],
            [0.31, -0.72, 2.1],
            [-1.2, 1.3, -3.0],
            [1e-9, -4e-7, 51.7],
        ];
        let deltas = [
            [0.0, 0.0, 0.0],
            [1e-4, -3e-5, 2e-6],
            [1.0 / 256.0, -1.0 / 256.0, 0.002],
            [-1e-12, 7e-4, -0.003],
            // One increment past 2⁻⁸: the fallback to libm::sincos, exactly `new` at the
            // rounded sums.
            [1e-4, 0.005, 0.0],
            [0.05, -0.4, 1.7],
        ];
        for base in bases {
            let from = Attitude::new(base[0], base[1], base[2]);
            for delta in deltas {
                let sums: [f64; 3] = core::array::from_fn(|i| base[i] + delta[i]);
                let got = from.displaced(delta);
                let want = Attitude::new(sums[0], sums[1], sums[2]);
                assert_eq!(got.angles(), sums);
                let pairs = |a: &Attitude| a.sin_cos().map(|(s, c)| [s, c]).concat();
                for (k, (g, w)) in pairs(&got).iter().zip(pairs(&want)).enumerate() {
                    let tol = 1e-15 + sums[k / 2].abs() * f64::EPSILON;
                    assert!(
                        (g - w).abs() <= tol,
                        "base {base:?} delta {delta:?} entry {k}: {g} vs {w}"
                    );
                    if delta.iter().any(|d| d.abs() > SMALL_INCREMENT) {
                        assert_eq!(*g, w);
                    }
                }
            }
        }
    }

    /// The Taylor polynomials against libm at the edge of their range, where the truncation is
    /// largest (a relative 7e-19 for sin): equal to within 2 ulp of the values.
    #[test]
    fn small_sincos_is_accurate_up_to_its_bound() {
        for d in [SMALL_INCREMENT, -SMALL_INCREMENT, 0.00123, -1e-4, 1e-8, 0.0] {
            let (s, c) = small_sincos(d);
            let (ls, lc) = libm::sincos(d);
            assert_relative_eq!(s, ls, epsilon = 0.0, max_relative = 2.0 * f64::EPSILON);
            assert_relative_eq!(c, lc, epsilon = 2.0 * f64::EPSILON, max_relative = 0.0);
        }
    }

    /// Rᵀ w by elementary rotations against the transposed matrix product, at a generic attitude
    /// (values ≤ 3, a handful of roundings each: tolerance 1e-15).
    #[test]
    fn to_body_is_r_transposed() {
        let a = Attitude::new(-0.35, 1.1, 4.2);
        let r = a.rotation();
        let w = [1.3, -2.2, 0.7];
        let got = a.to_body(&w);
        for j in 0..3 {
            let want: f64 = (0..3).map(|i| r[i][j] * w[i]).sum();
            assert_relative_eq!(got[j], want, epsilon = 1e-15);
        }
    }
}
