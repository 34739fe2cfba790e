//! Domain guards: outside the flat maps' domain, or with non-finite inputs, the controller returns
//! a typed error and leaves its state unchanged; it never emits a NaN command.
use quad_controller::{ControlError, Controller, ControllerConfig, Linearization, Subject, Tilt};
use quadflat::maps::{self, layout::chi, layout::jet};
use quadflat::model::Params;

mod support;

/// Hover at (0, 0, 1), ψ = 0.3: a reference jet well inside the domain.
fn hover() -> [f64; 18] {
    let mut reference = [0.0; jet::LEN];
    reference[jet::Z] = 1.0;
    reference[jet::PSI] = 0.3;
    reference
}

/// [`support::paper_configs`]' controllers, reset at the hover.
fn controllers() -> Vec<Controller> {
    support::paper_configs()
        .into_iter()
        .map(|c| {
            let mut ctl = Controller::new(c).expect("valid");
            let chi = maps::flat_to_state(&hover(), &Params::PAPER.to_array()).chi;
            ctl.reset(0.0, &chi, &hover())
                .expect("hover is in the domain");
            ctl
        })
        .collect()
}

fn hover_state() -> [f64; 12] {
    maps::flat_to_state(&hover(), &Params::PAPER.to_array()).chi
}

#[test]
fn step_before_reset_is_an_error() {
    let mut ctl = Controller::new(ControllerConfig::paper(Linearization::Feedback)).unwrap();
    assert_eq!(
        ctl.step(0.0, &hover_state(), &hover()),
        Err(ControlError::NotReset)
    );
}

#[test]
fn hover_gives_the_hover_command() {
    // Independent expectation: on a hover reference at the hover state, u1 = m g and u2 = 0.
    for mut ctl in controllers() {
        let cmd = ctl.step(0.0, &hover_state(), &hover()).expect("in domain");
        approx::assert_abs_diff_eq!(cmd.u1, 0.5 * 9.81, epsilon = 1e-12);
        assert!(cmd.u2.iter().all(|u| u.abs() < 1e-9), "{cmd:?}");
    }
}

#[test]
fn free_fall_reference_is_rejected() {
    // ẍ = ÿ = 0, z̈ = −g: zero thrust, outside the maps' domain (φ, θ undefined).
    let mut jet = hover();
    jet[jet::Z_D2] = -9.81;
    for mut ctl in controllers() {
        let before = ctl.clone();
        let err = ctl.step(0.0, &hover_state(), &jet).unwrap_err();
        assert!(
            matches!(err, ControlError::ThrustNotPositive { subject: Subject::Reference, thrust, .. } if thrust.abs() < 1e-12),
            "{err}"
        );
        // State untouched: the next valid sample gives the same command as a fresh controller's.
        let mut fresh = before;
        assert_eq!(
            ctl.step(0.0, &hover_state(), &hover()),
            fresh.step(0.0, &hover_state(), &hover())
        );
    }
    let mut ctl = Controller::new(ControllerConfig::paper(Linearization::Feedback)).unwrap();
    assert!(matches!(
        ctl.reset(0.0, &hover_state(), &jet),
        Err(ControlError::ThrustNotPositive { .. })
    ));
}

#[test]
fn tilted_reference_is_rejected() {
    // Horizontal acceleration 20 g along the heading's y axis with z̈ = 0: roll ≈ 87° > 85°.
    let mut jet = hover();
    let (s, c) = jet[jet::PSI].sin_cos();
    let a = 20.0 * 9.81;
    jet[jet::X_D2] = -s * a; // h1 = sψ ẍ − cψ ÿ = −a ⇒ φ = atan2(−a, g) ≈ −87.1°
    jet[jet::Y_D2] = c * a;
    for mut ctl in controllers() {
        let err = ctl.step(0.0, &hover_state(), &jet).unwrap_err();
        match err {
            ControlError::TiltOutOfDomain {
                subject: Subject::Reference,
                tilt: Tilt::Roll,
                angle,
                ..
            } => {
                approx::assert_abs_diff_eq!(angle.to_degrees(), -87.137, epsilon = 1e-2)
            }
            _ => panic!("{err}"),
        }
    }
    // Same magnitude along the heading's x axis: pitch ≈ 87°.
    let mut jet = hover();
    jet[jet::X_D2] = c * a;
    jet[jet::Y_D2] = s * a;
    for mut ctl in controllers() {
        let err = ctl.step(0.0, &hover_state(), &jet).unwrap_err();
        assert!(
            matches!(
                err,
                ControlError::TiltOutOfDomain {
                    subject: Subject::Reference,
                    tilt: Tilt::Pitch,
                    ..
                }
            ),
            "{err}"
        );
    }
}

#[test]
fn tilted_state_is_rejected() {
    for (index, tilt) in [(chi::PHI, Tilt::Roll), (chi::THETA, Tilt::Pitch)] {
        let mut chi = hover_state();
        chi[index] = 89f64.to_radians();
        for mut ctl in controllers() {
            let err = ctl.step(0.0, &chi, &hover()).unwrap_err();
            assert!(
                matches!(err, ControlError::TiltOutOfDomain { subject: Subject::State, tilt: t, .. } if t == tilt),
                "{err}"
            );
            assert_eq!(
                err.to_string(),
                format!("State {tilt:?} angle 89.000° is outside ±85.000°")
            );
        }
    }
}

#[test]
fn non_finite_inputs_are_rejected() {
    for mut ctl in controllers() {
        let mut chi = hover_state();
        chi[chi::Y_D1] = f64::NAN;
        assert_eq!(
            ctl.step(0.0, &chi, &hover()),
            Err(ControlError::NonFinite { what: "state" })
        );
        let mut jet = hover();
        jet[jet::PSI_D2] = f64::INFINITY;
        assert_eq!(
            ctl.step(0.0, &hover_state(), &jet),
            Err(ControlError::NonFinite { what: "reference" })
        );
        assert_eq!(
            ctl.step(f64::NAN, &hover_state(), &hover()),
            Err(ControlError::NonFinite { what: "t" })
        );
        assert!(ctl.step(0.0, &hover_state(), &hover()).is_ok());
    }
}

/// A measured state absurdly far from the reference (issue 19: 1e300 m got the hover command, the
/// saturated law's answer) is an error naming the quantity and its bound; just inside the bound
/// the controller commands, and the failed sample leaves it as it was (the next good one gives
/// what it would have given).
#[test]
fn absurd_measurements_are_errors_and_the_bounds_are_inclusive() {
    use quad_controller::{GuardConfig, Measured};
    let g = GuardConfig::DEFAULT;
    for (index, reference_value, limit, quantity) in [
        (chi::X, 0.0, g.max_position_error, Measured::PositionError),
        (chi::Z, 1.0, g.max_position_error, Measured::PositionError),
        (
            chi::Y_D1,
            0.0,
            g.max_velocity_error,
            Measured::VelocityError,
        ),
        (chi::R, 0.0, g.max_body_rate, Measured::BodyRate),
    ] {
        for sign in [1.0, -1.0] {
            for mut ctl in controllers() {
                let mut reference_run = ctl.clone();
                for far in [1e300, 2.0 * limit, limit * (1.0 + 1e-12)] {
                    let mut chi = hover_state();
                    chi[index] = reference_value + sign * far;
                    let err = ctl.step(0.0, &chi, &hover()).unwrap_err();
                    let ControlError::MeasurementOutOfRange {
                        quantity: q,
                        value,
                        limit: l,
                    } = err
                    else {
                        panic!("{index}: {err:?}");
                    };
                    assert_eq!((q, l), (quantity, limit));
                    assert_eq!(value.signum(), sign);
                    assert!(err.to_string().contains("guards.max_"), "{err}");
                }
                // Unchanged by the refused samples.
                assert_eq!(
                    ctl.step(0.0, &hover_state(), &hover()),
                    reference_run.step(0.0, &hover_state(), &hover())
                );
                let mut chi = hover_state();
                chi[index] = reference_value + sign * limit;
                assert!(
                    ctl.step(0.0, &chi, &hover()).is_ok(),
                    "{index} at the bound"
                );
            }
        }
    }
    // The bounds are checked where they are configured.
    let mut c = ControllerConfig::paper(Linearization::Feedback);
    c.guards.max_body_rate = 0.0;
    assert!(Controller::new(c)
        .unwrap_err()
        .to_string()
        .contains("guards.max_body_rate"));
}
