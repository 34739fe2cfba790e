//! `FeedforwardSource::ReferenceRate` against Eq. (10)'s `FeedforwardSource::Reference`.
//!
//! Two controllers that differ only in the source are stepped on the same states and
//! references. With feedforward linearization (z = z*) and differentiators on the measured
//! outputs, the sliding variables, hence v_sm, depend on the measurements and the reference
//! only, never on v: so `v_rate − v_reference` is exactly `v*_rate − v*_reference` (up to the
//! rounding of the sums), which is what these tests bound.
use quad_controller::{
    Controller, ControllerConfig, DerivativeSource, DifferentiatorConfig, FeedforwardSource,
    Linearization,
};
use quadflat::maps::{self, layout::jet};

const TS: f64 = 1e-3;

fn controller(feedforward: FeedforwardSource) -> Controller {
    let config = ControllerConfig {
        sample_time: TS,
        derivative_source: DerivativeSource::Differentiator(DifferentiatorConfig::PAPER),
        feedforward,
        ..ControllerConfig::paper(Linearization::Feedforward)
    };
    Controller::new(config).unwrap()
}

/// v of both controllers on each sample of `reference(t_k)`, the vehicle on the reference's
/// flat state: `(v_reference, v_rate)` per step.
fn both(reference: impl Fn(f64) -> [f64; 18], steps: usize) -> Vec<([f64; 4], [f64; 4])> {
    let params = ControllerConfig::paper(Linearization::Feedforward)
        .nominal
        .to_array();
    let mut eq10 = controller(FeedforwardSource::Reference);
    let mut rate = controller(FeedforwardSource::ReferenceRate);
    let r0 = reference(0.0);
    let chi0 = maps::flat_to_state(&r0, &params).chi;
    eq10.reset(0.0, &chi0, &r0).unwrap();
    rate.reset(0.0, &chi0, &r0).unwrap();
    (0..steps)
        .map(|k| {
            let t = k as f64 * TS;
            let r = reference(t);
            let chi = maps::flat_to_state(&r, &params).chi;
            let a = eq10.step(t, &chi, &r).unwrap().diagnostics.v;
            let b = rate.step(t, &chi, &r).unwrap().diagnostics.v;
            (a, b)
        })
        .collect()
}

/// Polynomial p(t) = Σ c_n tⁿ and its derivatives 0..=5 at t.
fn poly(c: &[f64], t: f64) -> [f64; 6] {
    let mut d = [0.0; 6];
    for (order, out) in d.iter_mut().enumerate() {
        for (n, &cn) in c.iter().enumerate().skip(order) {
            let falling: f64 = (n - order + 1..=n).map(|m| m as f64).product();
            *out += cn * falling * t.powi((n - order) as i32);
        }
    }
    d
}

/// Degree-6 polynomials per axis (x⁽⁵⁾ varies) hovering about (0, 0, 1); ψ cubic.
const X: [f64; 7] = [0.1, 0.4, -0.3, 0.5, 2.0, -3.0, 4.0];
const Y: [f64; 7] = [-0.2, 0.1, 0.6, -0.7, -1.5, 2.5, -3.5];
const Z: [f64; 7] = [1.0, -0.1, 0.2, 0.3, 1.0, 1.5, -2.0];
const PSI: [f64; 4] = [0.1, 0.2, -0.5, 1.5];

fn polynomial_reference(t: f64) -> [f64; 18] {
    let mut r = [0.0; 18];
    for (c, coefficients) in [&X[..], &Y[..], &Z[..]].into_iter().enumerate() {
        let d = poly(coefficients, t);
        r[jet::CHAIN_START[c]..jet::CHAIN_START[c] + 5].copy_from_slice(&d[..5]);
    }
    let psi = poly(&PSI, t);
    [r[jet::PSI], r[jet::PSI_D1], r[jet::PSI_D2]] = [psi[0], psi[1], psi[2]];
    r
}

#[test]
fn on_a_consistent_reference_the_rate_is_the_snap_within_half_a_sample_of_its_derivative() {
    let steps = 500;
    let v = both(polynomial_reference, steps);
    // The first sample after reset has no previous reference: Eq. (10) in both, bit for bit.
    assert_eq!(v[0].0, v[0].1);
    // The stated bound Ts/2 · max|x⁽⁵⁾| over the step: x⁽⁵⁾ = 120 c5 + 720 c6 t is linear, so
    // its largest magnitude is at an end of the step.
    let fifth = |c: &[f64], t: f64| 120.0 * c[5] + 720.0 * c[6] * t;
    let mut largest_ratio: f64 = 0.0;
    for (k, (eq10, rate)) in v.iter().enumerate().skip(1) {
        let (t0, t1) = ((k - 1) as f64 * TS, k as f64 * TS);
        for (c, coefficients) in [&X[..], &Y[..], &Z[..]].into_iter().enumerate() {
            let bound = 0.5
                * TS
                * fifth(coefficients, t0)
                    .abs()
                    .max(fifth(coefficients, t1).abs());
            let gap = (rate[c] - eq10[c]).abs();
            // Rounding: differences of x⃛ (|x⃛| < 100) over Ts, and of the sums v* + v_sm.
            assert!(gap <= bound + 1e-9, "step {k}, axis {c}: {gap} > {bound}");
            // Sharper, and not implied by the bound: x⁗ is quadratic, so its mean over the
            // step is x⁗(t1) − Ts/2 · x⁽⁵⁾(t1) + Ts²/6 · x⁽⁶⁾.
            let exact =
                -0.5 * TS * fifth(coefficients, t1) + TS * TS / 6.0 * 720.0 * coefficients[6];
            assert!(
                ((rate[c] - eq10[c]) - exact).abs() <= 1e-8,
                "step {k}, axis {c}: {} against {exact}",
                rate[c] - eq10[c]
            );
            largest_ratio = largest_ratio.max(gap / bound);
        }
        // ψ: ψ̈ linear, so the rate is ψ̈ at the step's midpoint: exactly −Ts/2 · 6 c3.
        let yaw_gap = rate[3] - eq10[3];
        assert!(
            (yaw_gap + 0.5 * TS * 6.0 * PSI[3]).abs() <= 1e-9,
            "step {k}: ψ gap {yaw_gap}"
        );
    }
    // The O(Ts) term is really there (the test would not pass for a source equal to Eq. 10).
    assert!(largest_ratio > 0.9, "largest gap / bound = {largest_ratio}");
}

/// RotorPy's `MinSnap` after its end: x, ẋ, ẍ, x⃛ of a hover, x⁗ a constant; ψ̇ = 0, ψ̈ ≠ 0.
const FALSE_SNAP: [f64; 3] = [-2.1, 33.0, 10.0];
const FALSE_YAW_ACCELERATION: f64 = 0.5;

fn inconsistent_reference(_t: f64) -> [f64; 18] {
    let mut r = [0.0; 18];
    [r[jet::X], r[jet::Y], r[jet::Z], r[jet::PSI]] = [1.0, -2.0, 1.5, 0.3];
    [r[jet::X_D4], r[jet::Y_D4], r[jet::Z_D4]] = FALSE_SNAP;
    r[jet::PSI_D2] = FALSE_YAW_ACCELERATION;
    r
}

#[test]
fn a_reference_with_zero_jerk_and_constant_snap_gets_zero_feedforward() {
    let v = both(inconsistent_reference, 200);
    assert_eq!(v[0].0, v[0].1);
    let v_star = [
        FALSE_SNAP[0],
        FALSE_SNAP[1],
        FALSE_SNAP[2],
        FALSE_YAW_ACCELERATION,
    ];
    for (k, (eq10, rate)) in v.iter().enumerate().skip(1) {
        for c in 0..4 {
            // v_rate = v_sm = v_reference − v*_reference (rounding of one sum of size 33).
            let expected = eq10[c] - v_star[c];
            assert!(
                (rate[c] - expected).abs() <= 1e-12,
                "step {k}, channel {c}: {} against {expected}",
                rate[c]
            );
        }
    }
}

#[test]
fn a_failed_step_does_not_replace_the_previous_reference() {
    let params = ControllerConfig::paper(Linearization::Feedforward)
        .nominal
        .to_array();
    let mut with_failure = controller(FeedforwardSource::ReferenceRate);
    let mut without = controller(FeedforwardSource::ReferenceRate);
    let r0 = polynomial_reference(0.0);
    let chi = maps::flat_to_state(&r0, &params).chi;
    with_failure.reset(0.0, &chi, &r0).unwrap();
    without.reset(0.0, &chi, &r0).unwrap();
    with_failure.step(0.0, &chi, &r0).unwrap();
    without.step(0.0, &chi, &r0).unwrap();
    // A reference whose jerk changed by 1e3 (a rate of 1e6 m/s⁴) but with a NaN yaw: refused.
    let mut bad = polynomial_reference(TS);
    bad[jet::X_D3] += 1e3;
    bad[jet::PSI] = f64::NAN;
    assert!(with_failure.step(TS, &chi, &bad).is_err());
    let r1 = polynomial_reference(TS);
    let a = with_failure.step(TS, &chi, &r1).unwrap();
    let b = without.step(TS, &chi, &r1).unwrap();
    assert_eq!(a, b);
    // After a reset the rate restarts from the reference's own snap (Eq. 10).
    let mut fresh = controller(FeedforwardSource::Reference);
    fresh.reset(TS, &chi, &r1).unwrap();
    with_failure.reset(TS, &chi, &r1).unwrap();
    assert_eq!(
        with_failure.step(TS, &chi, &r1).unwrap().diagnostics.v,
        fresh.step(TS, &chi, &r1).unwrap().diagnostics.v
    );
}
