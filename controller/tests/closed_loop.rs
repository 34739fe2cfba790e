//! Closed loop on the nonlinear model (1) (`quadflat::model::state_derivative`, the hand-written
//! oracle shared with the simulator), nominal parameters, smooth helix reference.
//!
//! The plant is integrated with one classical RK4 step per sample with the command held (ZOH):
//! between samples the right-hand side is smooth, so RK4's local error `O(Ts⁵ χ⁽⁵⁾)` is ≲ 1e-18 m
//! at Ts ≤ 1e-3 for this slow helix, far below every asserted tolerance.
use quad_controller::{
    Controller, ControllerConfig, DerivativeSource, DifferentiatorConfig, Linearization,
    PositionLaw,
};
use quadflat::{maps, model};

const RADIUS: f64 = 5.0;
const OMEGA: f64 = 0.4 * core::f64::consts::PI;
const CLIMB: f64 = 0.2;

/// Helix x = R cos ωt, y = R sin ωt, z = 1 + 0.2 t, ψ = ωt, as the 18-entry jet.
fn helix(t: f64) -> [f64; 18] {
    let (s, c) = (OMEGA * t).sin_cos();
    let (r, w) = (RADIUS, OMEGA);
    [
        r * c,
        -r * w * s,
        -r * w * w * c,
        r * w * w * w * s,
        r * w * w * w * w * c,
        r * s,
        r * w * c,
        -r * w * w * s,
        -r * w * w * w * c,
        r * w * w * w * w * s,
        1.0 + CLIMB * t,
        CLIMB,
        0.0,
        0.0,
        0.0,
        w * t,
        w,
        0.0,
    ]
}

fn rk4(chi: &[f64; 12], u1: f64, u2: &[f64; 3], h: f64, p: &model::Params) -> [f64; 12] {
    let f = |x: &[f64; 12]| model::state_derivative(x, u1, u2, p);
    let add = |x: &[f64; 12], k: &[f64; 12], a: f64| {
        let mut y = *x;
        for i in 0..12 {
            y[i] += a * k[i];
        }
        y
    };
    let k1 = f(chi);
    let k2 = f(&add(chi, &k1, 0.5 * h));
    let k3 = f(&add(chi, &k2, 0.5 * h));
    let k4 = f(&add(chi, &k3, h));
    let mut out = *chi;
    for i in 0..12 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

struct Outcome {
    /// sup over the run of the position error norm [m].
    sup_error: f64,
    /// sup over the last second.
    final_error: f64,
    /// The controller error that ended the run early, if any.
    failure: Option<String>,
}

/// Run `duration` seconds from the reference's state at t = 0 displaced by `offset` (x, y, z).
fn simulate(config: ControllerConfig, offset: [f64; 3], duration: f64) -> Outcome {
    let p = config.nominal;
    let ts = config.sample_time;
    let mut chi = maps::flat_to_state(&helix(0.0), &p.to_array()).chi;
    for i in 0..3 {
        chi[i] += offset[i];
    }
    let mut ctl = Controller::new(config).expect("valid configuration");
    ctl.reset(0.0, &chi, &helix(0.0))
        .expect("reset on the reference");
    let steps = (duration / ts).round() as usize;
    let mut out = Outcome {
        sup_error: 0.0,
        final_error: 0.0,
        failure: None,
    };
    for n in 0..steps {
        let t = n as f64 * ts;
        let r = helix(t);
        let e =
            ((chi[0] - r[0]).powi(2) + (chi[1] - r[5]).powi(2) + (chi[2] - r[10]).powi(2)).sqrt();
        out.sup_error = out.sup_error.max(e);
        if t >= duration - 1.0 {
            out.final_error = out.final_error.max(e);
        }
        let cmd = match ctl.step(t, &chi, &r) {
            Ok(cmd) => cmd,
            Err(err) => {
                out.failure = Some(format!("t = {t}: {err}"));
                return out;
            }
        };
        chi = rk4(&chi, cmd.u1, &cmd.u2, ts, &p);
    }
    out
}

fn config(lin: Linearization, ts: f64) -> ControllerConfig {
    let mut c = ControllerConfig::paper(lin);
    c.sample_time = ts;
    c
}

fn with_source(
    mut c: ControllerConfig,
    source: DerivativeSource,
    law: PositionLaw,
) -> ControllerConfig {
    c.derivative_source = source;
    c.hosm.position_law = law;
    c
}

const SCHEMES: [Linearization; 2] = [Linearization::Feedback, Linearization::Feedforward];
const LAWS: [PositionLaw; 2] = [PositionLaw::Nested, PositionLaw::QuasiContinuous];
const DIFFERENTIATOR: DerivativeSource =
    DerivativeSource::Differentiator(DifferentiatorConfig::PAPER);

#[test]
fn on_the_reference_the_error_stays_below_a_micrometre() {
    // Model-based derivatives (the paper's reading), Ts = 1e-4, 3 s of helix. The residual is
    // the sampled-HOSM floor (~γ Ts⁴ ≈ 1e-13 m) plus the ZOH of u1 = ξ against the continuous
    // extension; measured ≈ 3e-11 m for both schemes, so 1e-6 m has a wide margin yet would catch
    // any wrong sign, index or missing term (those give errors of millimetres or divergence).
    for lin in SCHEMES {
        for law in LAWS {
            let o = simulate(
                with_source(config(lin, 1e-4), DerivativeSource::Model, law),
                [0.0; 3],
                3.0,
            );
            assert!(
                o.failure.is_none() && o.sup_error < 1e-6,
                "{lin:?} {law:?}: {:e} {:?}",
                o.sup_error,
                o.failure
            );
        }
    }
}

#[test]
fn with_differentiated_measurements_the_error_stays_within_ten_micrometres() {
    // Differentiators of order 3 with L = 1000 m/s⁴ (just above |x⁗| ≤ γ + |x⁗*| ≈ 808): the
    // jerk estimate is only O(L Ts) ≈ 0.1 m/s³ accurate, which leaves ≈ 2e-6 m (measured) of
    // position error for both schemes at Ts = 1e-4.
    for lin in SCHEMES {
        let o = simulate(
            with_source(config(lin, 1e-4), DIFFERENTIATOR, PositionLaw::Nested),
            [0.0; 3],
            3.0,
        );
        assert!(
            o.failure.is_none() && o.sup_error < 1e-5,
            "{lin:?}: {:e} {:?}",
            o.sup_error,
            o.failure
        );
    }
}

#[test]
fn an_initial_offset_is_removed() {
    // 0.1 m off in x, y and z (|e0| = 0.173 m), paper coefficients and λ = 1: with γ = 800 they are
    // fast enough here (no time scale needed). Measured error over the last second of 5 s:
    // nested ≈ 1.5e-6 (FB) / 2.3e-6 (FF) — the nested law's tail is slow, as on the integrator
    // chain — and ≈ 3e-12 for the QC law; 2e-5 m means the 0.17 m offset is gone.
    for lin in SCHEMES {
        for law in LAWS {
            let o = simulate(
                with_source(config(lin, 1e-4), DerivativeSource::Model, law),
                [0.1, -0.1, 0.1],
                5.0,
            );
            assert!(
                o.failure.is_none() && o.final_error < 2e-5,
                "{lin:?} {law:?}: {:e} {:?}",
                o.final_error,
                o.failure
            );
        }
    }
    // The differentiator variant too (its L bounds x⁗ only for λ = 1, see the crate README).
    for lin in SCHEMES {
        let o = simulate(
            with_source(
                config(lin, 1e-4),
                DIFFERENTIATOR,
                PositionLaw::QuasiContinuous,
            ),
            [0.1, -0.1, 0.1],
            5.0,
        );
        assert!(
            o.failure.is_none() && o.final_error < 2e-5,
            "{lin:?}: {:e} {:?}",
            o.final_error,
            o.failure
        );
    }
}

#[test]
fn error_grows_with_the_sample_time() {
    // The Ts study of controller/README.md (model derivatives, nested law, 3 s on the reference).
    // Each scheme's sup error must grow strictly with Ts and stay below 1e-5 m at Ts = 1e-3.
    for lin in SCHEMES {
        let mut previous = 0.0;
        for ts in [1e-4, 2e-4, 5e-4, 1e-3] {
            let o = simulate(config(lin, ts), [0.0; 3], 3.0);
            println!("{lin:?} Ts = {ts:e}: sup error {:.2e} m", o.sup_error);
            assert!(
                o.failure.is_none() && o.sup_error > previous && o.sup_error < 1e-5,
                "{lin:?} Ts = {ts}: {:e}",
                o.sup_error
            );
            previous = o.sup_error;
        }
    }
}
