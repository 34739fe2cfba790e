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
use quadflat::maps::{self, layout::chi, layout::jet};
use quadflat::testing::rk4_model;
use quadflat::trajectory::Helix;

/// Helix x = R cos ωt, y = R sin ωt, z = 1 + 0.2 t, ψ = ωt (R = 5 m, ω = 0.4π rad/s), from
/// t = 0.
const HELIX: Helix = Helix {
    start_time: 0.0,
    altitude: 1.0,
    yaw: 0.0,
    ..Helix::PAPER
};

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
    let mut state = maps::flat_to_state(&HELIX.jet(0.0), &p.to_array()).chi;
    for (index, offset) in [chi::X, chi::Y, chi::Z].into_iter().zip(offset) {
        state[index] += offset;
    }
    let mut ctl = Controller::new(config).expect("valid configuration");
    ctl.reset(0.0, &state, &HELIX.jet(0.0))
        .expect("reset on the reference");
    let steps = (duration / ts).round() as usize;
    let mut out = Outcome {
        sup_error: 0.0,
        final_error: 0.0,
        failure: None,
    };
    for n in 0..steps {
        let t = n as f64 * ts;
        let r = HELIX.jet(t);
        let e = [(chi::X, jet::X), (chi::Y, jet::Y), (chi::Z, jet::Z)]
            .map(|(measured, wanted)| (state[measured] - r[wanted]).powi(2))
            .iter()
            .sum::<f64>()
            .sqrt();
        out.sup_error = out.sup_error.max(e);
        if t >= duration - 1.0 {
            out.final_error = out.final_error.max(e);
        }
        let cmd = match ctl.step(t, &state, &r) {
            Ok(cmd) => cmd,
            Err(err) => {
                out.failure = Some(format!("t = {t}: {err}"));
                return out;
            }
        };
        state = rk4_model(&state, cmd.u1, &cmd.u2, ts, &p);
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

/// Which error of an [`Outcome`] a test bounds.
fn sup(o: &Outcome) -> f64 {
    o.sup_error
}

fn last_second(o: &Outcome) -> f64 {
    o.final_error
}

/// Runs `config` from the reference displaced by `offset` for `duration` seconds and asserts
/// that it finished with `error(outcome) < bound`.
fn assert_tracks(
    label: &str,
    config: ControllerConfig,
    (offset, duration): ([f64; 3], f64),
    error: fn(&Outcome) -> f64,
    bound: f64,
) {
    let o = simulate(config, offset, duration);
    assert!(
        o.failure.is_none() && error(&o) < bound,
        "{label}: {:e} {:?}",
        error(&o),
        o.failure
    );
}

#[test]
fn on_the_reference_the_error_stays_below_a_micrometre() {
    // Model-based derivatives (the paper's reading), Ts = 1e-4, 3 s of helix. The residual is
    // the sampled-HOSM floor (~γ Ts⁴ ≈ 1e-13 m) plus the ZOH of u1 = ξ against the continuous
    // extension; measured ≈ 3e-11 m for both schemes, so 1e-6 m has a wide margin yet would catch
    // any wrong sign, index or missing term (those give errors of millimetres or divergence).
    for lin in SCHEMES {
        for law in LAWS {
            assert_tracks(
                &format!("{lin:?} {law:?}"),
                with_source(config(lin, 1e-4), DerivativeSource::Model, law),
                ([0.0; 3], 3.0),
                sup,
                1e-6,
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
        assert_tracks(
            &format!("{lin:?}"),
            with_source(config(lin, 1e-4), DIFFERENTIATOR, PositionLaw::Nested),
            ([0.0; 3], 3.0),
            sup,
            1e-5,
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
            assert_tracks(
                &format!("{lin:?} {law:?}"),
                with_source(config(lin, 1e-4), DerivativeSource::Model, law),
                ([0.1, -0.1, 0.1], 5.0),
                last_second,
                2e-5,
            );
        }
    }
    // The differentiator variant too (its L bounds x⁗ only for λ = 1, see the crate README).
    for lin in SCHEMES {
        assert_tracks(
            &format!("{lin:?}"),
            with_source(
                config(lin, 1e-4),
                DIFFERENTIATOR,
                PositionLaw::QuasiContinuous,
            ),
            ([0.1, -0.1, 0.1], 5.0),
            last_second,
            2e-5,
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
