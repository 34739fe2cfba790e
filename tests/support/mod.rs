//! Shared helpers of the root package's integration tests: smooth flat-output trajectories with
//! analytic derivatives, and finite-difference stencils.
#![allow(dead_code)] // each test binary uses its own subset

use quadflat::maps::layout::{jet, params as p};
use quadflat::model::Params;
use quadflat::testing::XorShift;
use quadflat::trajectory::Helix;

pub mod variants;

/// A smooth flat-output trajectory σ(t) = (x, y, z, ψ) with analytic derivatives.
pub trait Trajectory {
    /// The 18-component jet [x ẋ ẍ x⃛ x⁗, y …, z …, ψ ψ̇ ψ̈] at time t.
    fn jet(&self, t: f64) -> [f64; 18];
    fn name(&self) -> String;
}

/// The paper's helix (Section V), from its start.
impl Trajectory for Helix {
    fn jet(&self, t: f64) -> [f64; 18] {
        Helix::jet(self, t)
    }

    fn name(&self) -> String {
        "helix".into()
    }
}

/// Four polynomials σ_i(t) = Σ c_k t^k with seeded pseudo-random coefficients, small enough that
/// over t ∈ [0, 1.5] the thrust stays positive and the tilt well below 80°.
pub struct RandomPolynomial {
    pub seed: u64,
    coefficients: [[f64; 8]; 4],
}

impl RandomPolynomial {
    pub fn new(seed: u64) -> Self {
        let mut rng = XorShift::new(seed);
        let mut coefficients = [[0.0; 8]; 4];
        for (axis, coeffs) in coefficients.iter_mut().enumerate() {
            // Coefficient of t^k scaled by 1/k! so every derivative stays of order one; yaw
            // a little gentler. Magnitudes bound |σ̈| by roughly 2 m/s² on the horizon.
            let scale = if axis == 3 { 0.5 } else { 1.0 };
            let mut factorial = 1.0;
            for (k, c) in coeffs.iter_mut().enumerate() {
                if k > 0 {
                    factorial *= k as f64;
                }
                *c = scale * rng.symmetric() / factorial;
            }
        }
        RandomPolynomial { seed, coefficients }
    }

    /// d^order/dt^order of Σ c_k t^k at t.
    fn derivative(coeffs: &[f64; 8], order: usize, t: f64) -> f64 {
        let mut acc = 0.0;
        for k in (order..coeffs.len()).rev() {
            let falling: f64 = ((k - order + 1)..=k).map(|j| j as f64).product();
            acc = acc * t + coeffs[k] * falling;
        }
        acc
    }
}

impl Trajectory for RandomPolynomial {
    fn jet(&self, t: f64) -> [f64; 18] {
        let mut out = [0.0; jet::LEN];
        for (axis, coefficients) in self.coefficients.iter().enumerate() {
            for order in 0..jet::CHAIN_LEN[axis] {
                out[jet::CHAIN_START[axis] + order] = Self::derivative(coefficients, order, t);
            }
        }
        out
    }

    fn name(&self) -> String {
        format!("random polynomial (seed {})", self.seed)
    }
}

/// The paper's parameters as the maps take them: [m, g, Ixx, Iyy, Izz].
pub const PARAMS: [f64; 5] = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3];

/// [`PARAMS`] as the hand-written model takes them.
pub fn params() -> Params {
    Params {
        mass: PARAMS[p::M],
        gravity: PARAMS[p::G],
        inertia: [PARAMS[p::IXX], PARAMS[p::IYY], PARAMS[p::IZZ]],
    }
}

/// The body acceleration that Euler's equations give for torques `u2` at body rates `[p, q, r]`
/// with principal inertia `[ixx, iyy, izz]`: ω̇ = I⁻¹ (u2 − ω × I ω).
pub fn euler_angular_acceleration(
    u2: [f64; 3],
    [p, q, r]: [f64; 3],
    [ixx, iyy, izz]: [f64; 3],
) -> Vec<f64> {
    vec![
        (u2[0] - (izz - iyy) * q * r) / ixx,
        (u2[1] - (ixx - izz) * r * p) / iyy,
        (u2[2] - (iyy - ixx) * p * q) / izz,
    ]
}

/// Fourth-order central difference f'(t) ≈ [f(t−2h) − 8 f(t−h) + 8 f(t+h) − f(t+2h)] / (12 h),
/// componentwise. Truncation error h⁴ f⁽⁵⁾/30, rounding error about 1.5 ε max|f| / h.
pub fn central_difference<const N: usize>(f: impl Fn(f64) -> [f64; N], t: f64, h: f64) -> [f64; N] {
    let (m2, m1, p1, p2) = (f(t - 2.0 * h), f(t - h), f(t + h), f(t + 2.0 * h));
    core::array::from_fn(|i| (m2[i] - 8.0 * m1[i] + 8.0 * p1[i] - p2[i]) / (12.0 * h))
}

/// Largest componentwise error |a_i − b_i| / max(|b_i|, ‖b‖∞, floor) (normwise-relative, with
/// `floor` the natural unit of the quantity so that exact zeros compare absolutely), with the
/// index where it occurs.
pub fn max_relative_error(a: &[f64], b: &[f64], floor: f64) -> (f64, usize) {
    assert_eq!(a.len(), b.len());
    let norm = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst = (0.0, 0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let e = (x - y).abs() / y.abs().max(norm).max(floor);
        // A NaN anywhere counts as an infinite error.
        let e = if e.is_nan() { f64::INFINITY } else { e };
        if e > worst.0 {
            worst = (e, i);
        }
    }
    worst
}

/// All the trajectories the derivative-consistency tests walk along.
pub fn trajectories() -> Vec<Box<dyn Trajectory>> {
    let from_start = Helix {
        start_time: 0.0,
        ..Helix::PAPER
    };
    let mut all: Vec<Box<dyn Trajectory>> = vec![Box::new(from_start)];
    for seed in 1..=6 {
        all.push(Box::new(RandomPolynomial::new(seed)));
    }
    all
}

/// Sample times along a trajectory.
pub fn sample_times() -> impl Iterator<Item = f64> {
    (0..=15).map(|k| 0.1 * k as f64)
}

/// Asserts normwise-relative agreement (see `max_relative_error`); `floor` is the quantity's unit.
/// Returns the error so that each test can print its worst case.
pub fn assert_close(
    what: &str,
    traj: &str,
    t: f64,
    got: &[f64],
    expected: &[f64],
    tol: f64,
    floor: f64,
) -> f64 {
    let (err, at) = max_relative_error(got, expected, floor);
    assert!(
        err <= tol,
        "{what} along {traj} at t = {t}: component {at}: got {} expected {} (relative error {err:e} > {tol:e})",
        got[at],
        expected[at]
    );
    err
}

/// One comparison at one point: what, computed, expected, tolerance, floor (the unit).
pub type Comparison = (&'static str, Vec<f64>, Vec<f64>, f64, f64);

/// Asserts every comparison `compare` makes at every sample time of every trajectory, and
/// prints the worst error of the test (quoted in the closing notes; visible with --nocapture).
pub fn along_trajectories(test: &str, compare: impl Fn(&dyn Trajectory, f64) -> Vec<Comparison>) {
    let mut worst = 0.0f64;
    for traj in trajectories() {
        for t in sample_times() {
            for (what, got, expected, tol, floor) in compare(traj.as_ref(), t) {
                let error = assert_close(what, &traj.name(), t, &got, &expected, tol, floor);
                worst = worst.max(error);
            }
        }
    }
    println!("{test}: worst error {worst:e}");
}
