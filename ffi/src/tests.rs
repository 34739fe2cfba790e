//! The C ABI against the Rust API it wraps: the configuration mirrors round-trip field for
//! field, the design call equals the schema's `design = "authority"`, the controller in C
//! storage steps bit for bit as `Controller<f32>`, and every bad input is a typed status.
use core::ffi::c_char;
use std::ffi::CStr;
use std::string::{String, ToString};

use quad_controller::estimator::{AccelerometerConfig, EstimatorConfig, SensorNoise};
use quad_controller::schema::{resolve, ControllerTable, DesignName, ModelName};
use quad_controller::vehicle::Vehicle;
use quad_controller::{
    AllocationConfig, Command, Controller, ControllerConfig, DerivativeSource, DesignRule,
    DifferentiatorConfig, FeedforwardSource, Linearization, MotorLag, Params, PositionLaw,
    ReferenceBounds, RotorDrag,
};
use quadflat::maps;

use crate::config::{quadflat_config_design, quadflat_config_paper, quadflat_design_rule_default};
use crate::controller::{
    quadflat_controller_accelerometer, quadflat_controller_error, quadflat_controller_init,
    quadflat_controller_reset, quadflat_controller_step,
};
use crate::status::quadflat_status_message;
use crate::*;

/// A configuration with every optional part present and every field distinct from its default.
fn everything() -> ControllerConfig {
    let mut c = ControllerConfig::paper(Linearization::Feedforward);
    c.sample_time = 2e-3;
    c.nominal = Params {
        mass: 0.031,
        gravity: 9.79,
        inertia: [1.1e-5, 1.2e-5, 2.3e-5],
    };
    c.nominal_drag = Some(RotorDrag {
        horizontal: 0.3,
        vertical: 0.2,
    });
    c.hosm.position_law = PositionLaw::QuasiContinuous;
    c.hosm.gains = [1.0, 2.0, 3.0, 4.0];
    c.hosm.time_scales = [5.0, 6.0, 7.0, 8.0];
    c.hosm.nested_coefficients = [0.6, 1.1, 3.1];
    c.hosm.quasi_continuous_coefficients = [0.7, 1.2, 3.2];
    c.hosm.yaw_coefficient = 1.3;
    c.derivative_source = DerivativeSource::Differentiator(DifferentiatorConfig {
        lipschitz: [10.0, 11.0, 12.0, 13.0],
        position_order: 4,
        yaw_order: 2,
        model_input: false,
    });
    c.feedforward = FeedforwardSource::ReferenceRate;
    c.allocation = Some(AllocationConfig {
        arm_length: 0.046,
        yaw_moment_coefficient: 0.007,
        min_rotor_thrust: 0.01,
        max_rotor_thrust: 0.12,
    });
    c.guards.min_thrust = 0.02;
    c.guards.max_tilt = 1.2;
    c.motor_lag = Some(MotorLag {
        time_constant: 0.07,
        compensated_time_constant: 0.02,
    });
    c.thrust_range = Some([0.05, 0.55]);
    c.reference_bounds = Some(ReferenceBounds {
        snap: 140.0,
        rotor_thrust: Some([0.01, 0.12]),
        torque_arm: [0.03, 0.031, 0.008],
        torque_reserve: [1e-4, 2e-4, 3e-5],
        lag_delay: 0.043,
    });
    c
}

/// [`everything`] with the estimator: RotorPy's stated noise densities with an accelerometer
/// (`rate` for it), or without the velocity and with a motion capture at 100 Hz.
fn with_estimator(accelerometer_rate: Option<Option<f64>>) -> ControllerConfig {
    let mut c = everything();
    let mut sensors = SensorNoise::ROTORPY;
    match accelerometer_rate {
        Some(rate) => {
            sensors.accelerometer = Some(AccelerometerConfig {
                noise_density: 1.4e-3,
                rate,
            })
        }
        None => {
            sensors.accelerometer = None;
            sensors.velocity_noise_density = None;
            sensors.measurement_rate = Some(100.0);
        }
    }
    c.derivative_source = DerivativeSource::Estimator(EstimatorConfig {
        sensors,
        disturbance_density: 5.6,
        motor_time_constant: 0.07,
        initial_disturbance: 9.81,
    });
    c
}

#[test]
fn configurations_round_trip_through_c() {
    let mut observed = ControllerConfig::paper(Linearization::Feedback);
    observed.disturbance_bandwidth = Some(30.0);
    for config in [
        ControllerConfig::paper(Linearization::Feedback),
        ControllerConfig::paper(Linearization::Feedforward),
        observed,
        everything(),
        with_estimator(Some(None)),
        with_estimator(Some(Some(250.0))),
        with_estimator(None),
    ] {
        assert_eq!(config.validate(), Ok(()));
        let back = QuadflatConfig::from_config(&config).to_config();
        assert_eq!(back, Ok(config));
    }
}

#[test]
fn vehicles_and_rules_round_trip_through_c() {
    let mut v = crazyflie();
    assert_eq!(QuadflatVehicle::from_vehicle(&v).to_vehicle(), v);
    v.gravity = None;
    v.motor_time_constant_down = Some(0.03);
    v.rotor_drag = None;
    assert_eq!(QuadflatVehicle::from_vehicle(&v).to_vehicle(), v);
    let mut rule = DesignRule::DEFAULT;
    assert_eq!(QuadflatDesignRule::from_rule(&rule).to_rule(), Ok(rule));
    rule.disturbance_bandwidth = Some(20.0);
    rule.position_law = PositionLaw::Nested;
    rule.linearization = Linearization::Feedforward;
    rule.feedforward = FeedforwardSource::Reference;
    rule.lag_compensation = !DesignRule::DEFAULT.lag_compensation;
    assert_eq!(QuadflatDesignRule::from_rule(&rule).to_rule(), Ok(rule));
}

/// RotorPy's Crazyflie, with every optional key set.
fn crazyflie() -> Vehicle {
    Vehicle {
        gravity: Some(9.81),
        ..Vehicle::ROTORPY_CRAZYFLIE
    }
}

fn message(buffer: &[c_char]) -> String {
    // SAFETY: write_message always NUL-terminates a non-empty buffer.
    unsafe { CStr::from_ptr(buffer.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn design_equals_the_schemas_authority_table() {
    let vehicle = crazyflie();
    for lag_compensation in [false, true] {
        for (model, name) in [
            (QuadflatModel::RigidBody, ModelName::RigidBody),
            (QuadflatModel::RotorDrag, ModelName::RotorDrag),
        ] {
            let table = ControllerTable {
                design: Some(DesignName::Authority),
                model: Some(name),
                lag_compensation: Some(lag_compensation),
                ..ControllerTable::default()
            };
            let expected = resolve(table, Some(&vehicle), Params::PAPER, None).unwrap();
            // Issue 20's keys reach C: the thrust range and the reference bounds always, the
            // motor lag with its compensation.
            assert!(expected.thrust_range.is_some() && expected.reference_bounds.is_some());
            assert_eq!(expected.motor_lag.is_some(), lag_compensation);
            let mut rule = QuadflatDesignRule::from_rule(&DesignRule::DEFAULT);
            // SAFETY: a valid out-pointer.
            assert_eq!(
                unsafe { quadflat_design_rule_default(&mut rule) },
                QuadflatStatus::Ok
            );
            rule.lag_compensation = lag_compensation;
            let mut out =
                QuadflatConfig::from_config(&ControllerConfig::paper(Linearization::Feedback));
            // SAFETY: valid pointers; no message buffer.
            let status = unsafe {
                quadflat_config_design(
                    &QuadflatVehicle::from_vehicle(&vehicle),
                    &rule,
                    model as u32,
                    &mut out,
                    core::ptr::null_mut(),
                    0,
                )
            };
            assert_eq!(status, QuadflatStatus::Ok);
            assert_eq!(out.to_config(), Ok(expected));
        }
    }
}

#[test]
fn design_errors_name_the_field() {
    let mut v = QuadflatVehicle::from_vehicle(&crazyflie());
    v.rotor_speed_range = [3000.0, 2500.0];
    let rule = QuadflatDesignRule::from_rule(&DesignRule::DEFAULT);
    let mut out = QuadflatConfig::from_config(&ControllerConfig::paper(Linearization::Feedback));
    let before = out;
    let mut text = [0 as c_char; 256];
    // SAFETY: valid pointers and buffer.
    let status =
        unsafe { quadflat_config_design(&v, &rule, 0, &mut out, text.as_mut_ptr(), text.len()) };
    assert_eq!(status, QuadflatStatus::InvalidVehicle);
    assert!(
        message(&text).contains("rotor_speed_range"),
        "{}",
        message(&text)
    );
    assert_eq!(out, before, "a failed call writes nothing");
    // SAFETY: as above.
    let status = unsafe {
        quadflat_config_design(
            &QuadflatVehicle::from_vehicle(&crazyflie()),
            &rule,
            7,
            &mut out,
            text.as_mut_ptr(),
            text.len(),
        )
    };
    assert_eq!(status, QuadflatStatus::InvalidEnum);
    assert_eq!(message(&text), "model = 7: not one of its enumerators");
    let mut bad_rule = rule;
    bad_rule.authority_fraction = f64::NAN;
    // SAFETY: as above.
    let status = unsafe {
        quadflat_config_design(
            &QuadflatVehicle::from_vehicle(&crazyflie()),
            &bad_rule,
            0,
            &mut out,
            text.as_mut_ptr(),
            text.len(),
        )
    };
    assert_eq!(status, QuadflatStatus::InvalidDesign);
    assert!(
        message(&text).contains("authority_fraction"),
        "{}",
        message(&text)
    );
}

#[test]
fn messages_truncate_like_snprintf() {
    let mut text = [b'x' as c_char; 8];
    let mut c = QuadflatConfig::from_config(&ControllerConfig::paper(Linearization::Feedback));
    c.sample_time = -1.0;
    let mut storage = QuadflatController {
        words: [0; QUADFLAT_CONTROLLER_WORDS],
    };
    // SAFETY: valid pointers, an 8-byte buffer.
    let status =
        unsafe { quadflat_controller_init(&mut storage, &c, text.as_mut_ptr(), text.len()) };
    assert_eq!(status, QuadflatStatus::InvalidConfig);
    assert_eq!(message(&text), "invalid");
    let full = ConfigErrorText::of(&c);
    assert!(
        full.starts_with("invalid controller configuration: sample_time = -1"),
        "{full}"
    );
    // A zero-size or null buffer is not written.
    // SAFETY: as above.
    let status = unsafe { quadflat_controller_init(&mut storage, &c, text.as_mut_ptr(), 0) };
    assert_eq!(status, QuadflatStatus::InvalidConfig);
    assert_eq!(message(&text), "invalid");
}

/// The full text of a configuration's error, through a large buffer.
struct ConfigErrorText;

impl ConfigErrorText {
    fn of(c: &QuadflatConfig) -> String {
        let mut storage = QuadflatController {
            words: [0; QUADFLAT_CONTROLLER_WORDS],
        };
        let mut text = [0 as c_char; 512];
        // SAFETY: valid pointers and buffer.
        unsafe { quadflat_controller_init(&mut storage, c, text.as_mut_ptr(), text.len()) };
        message(&text)
    }
}

#[test]
fn invalid_enumerators_are_refused_by_name() {
    let base = QuadflatConfig::from_config(&ControllerConfig::paper(Linearization::Feedback));
    type Edit = fn(&mut QuadflatConfig);
    let cases: [(Edit, &str); 4] = [
        (|c| c.linearization = 2, "linearization = 2"),
        (|c| c.hosm.position_law = 9, "hosm.position_law = 9"),
        (
            |c| c.derivative_source = u32::MAX,
            "derivative_source = 4294967295",
        ),
        (|c| c.feedforward = 3, "feedforward = 3"),
    ];
    for (edit, text) in cases {
        let mut c = base;
        edit(&mut c);
        assert!(
            ConfigErrorText::of(&c).starts_with(text),
            "{}",
            ConfigErrorText::of(&c)
        );
    }
    // SAFETY: a valid out-pointer.
    let mut c = base;
    assert_eq!(
        unsafe { quadflat_config_paper(5, &mut c) },
        QuadflatStatus::InvalidEnum
    );
    assert_eq!(c, base);
}

fn helix_inputs(t: f32) -> ([f32; 12], [f32; 18]) {
    let config = ControllerConfig::paper(Linearization::Feedback);
    let jet = quadflat::trajectory::Helix::PAPER.jet(f64::from(t));
    let chi = maps::flat_to_state(&jet, &config.nominal.to_array()).chi;
    (chi.map(|x| x as f32), jet.map(|x| x as f32))
}

/// A specific force near hover for sample `k` (an accelerometer's reading, varying).
fn specific_force(k: usize) -> [f32; 3] {
    [0.01 * (k % 5) as f32, -0.02, 9.81 + 0.003 * (k % 3) as f32]
}

/// `rust_config` flown on the helix (a perturbed x) for 200 samples by the controller in C
/// storage and by `Controller<f32>`, with an accelerometer sample before each step if
/// `accelerometer`: every command bit for bit the same.
fn steps_as_the_rust_one(rust_config: ControllerConfig, accelerometer: bool) {
    let mut rust = Controller::<f32>::try_from(rust_config).unwrap();
    let mut storage = QuadflatController {
        words: [0; QUADFLAT_CONTROLLER_WORDS],
    };
    let c = QuadflatConfig::from_config(&rust_config);
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            quadflat_controller_init(&mut storage, &c, core::ptr::null_mut(), 0),
            QuadflatStatus::Ok
        );
        let (chi, jet) = helix_inputs(6.0);
        assert_eq!(
            quadflat_controller_reset(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr()),
            QuadflatStatus::Ok
        );
        rust.reset(6.0, &chi, &jet).unwrap();
        for k in 0..200 {
            let t = 6.0 + k as f32 * 2e-3;
            let (mut chi, jet) = helix_inputs(t);
            chi[0] += 1e-3 * (k % 7) as f32;
            if accelerometer {
                let f = specific_force(k);
                assert_eq!(
                    quadflat_controller_accelerometer(&mut storage, f.as_ptr()),
                    QuadflatStatus::Ok
                );
                rust.accelerometer(&f).unwrap();
            }
            let mut command = QuadflatCommand::default();
            let status =
                quadflat_controller_step(&mut storage, t, chi.as_ptr(), jet.as_ptr(), &mut command);
            let mut expected = Command::<f32>::default();
            rust.step_into(t, &chi, &jet, &mut expected).unwrap();
            assert_eq!(status, QuadflatStatus::Ok);
            assert_eq!(command.thrust.to_bits(), expected.u1.to_bits());
            assert_eq!(
                command.torque.map(f32::to_bits),
                expected.u2.map(f32::to_bits)
            );
            assert_eq!(command.rotor_thrusts, expected.rotor_thrusts.unwrap());
            assert!(command.has_rotor_thrusts);
            assert_eq!(command.saturated, expected.saturated);
        }
    }
}

/// [`with_estimator`] or [`everything`] on the paper's model and gains, feedback linearization.
fn flyable(mut config: ControllerConfig) -> ControllerConfig {
    let paper = ControllerConfig::paper(Linearization::Feedback);
    config.linearization = Linearization::Feedback;
    config.nominal = paper.nominal;
    config.nominal_drag = None;
    config.hosm = paper.hosm;
    config
}

#[test]
fn the_c_controller_steps_as_the_rust_one() {
    steps_as_the_rust_one(flyable(everything()), false);
}

#[test]
fn the_c_estimator_steps_as_the_rust_one_with_and_without_its_accelerometer() {
    steps_as_the_rust_one(flyable(with_estimator(Some(None))), true);
    steps_as_the_rust_one(flyable(with_estimator(None)), false);
}

#[test]
fn accelerometer_samples_are_checked() {
    let (chi, jet) = helix_inputs(6.0);
    let f = specific_force(0);
    let mut text = [0 as c_char; 256];
    for (config, expected) in [
        (flyable(everything()), QuadflatStatus::NoAccelerometer),
        (
            flyable(with_estimator(None)),
            QuadflatStatus::NoAccelerometer,
        ),
        (flyable(with_estimator(Some(None))), QuadflatStatus::Ok),
    ] {
        let mut storage = QuadflatController {
            words: [0; QUADFLAT_CONTROLLER_WORDS],
        };
        let c = QuadflatConfig::from_config(&config);
        // SAFETY: valid or null pointers.
        unsafe {
            assert_eq!(
                quadflat_controller_accelerometer(&mut storage, f.as_ptr()),
                QuadflatStatus::NotInitialized
            );
            quadflat_controller_init(&mut storage, &c, core::ptr::null_mut(), 0);
            assert_eq!(
                quadflat_controller_accelerometer(&mut storage, f.as_ptr()),
                QuadflatStatus::NotReset
            );
            quadflat_controller_reset(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr());
            assert_eq!(
                quadflat_controller_accelerometer(&mut storage, core::ptr::null()),
                QuadflatStatus::NullPointer
            );
            assert_eq!(
                quadflat_controller_accelerometer(&mut storage, f.as_ptr()),
                expected
            );
            if expected == QuadflatStatus::Ok {
                let nan = [0.0, f32::NAN, 9.81];
                assert_eq!(
                    quadflat_controller_accelerometer(&mut storage, nan.as_ptr()),
                    QuadflatStatus::NonFinite
                );
                quadflat_controller_error(&mut storage, text.as_mut_ptr(), 256);
                assert_eq!(message(&text), "non-finite accelerometer");
            } else {
                quadflat_controller_error(&mut storage, text.as_mut_ptr(), 256);
                assert!(
                    message(&text).contains("accelerometer"),
                    "{}",
                    message(&text)
                );
            }
        }
    }
}

#[test]
fn bad_calls_are_typed_statuses() {
    let c = QuadflatConfig::from_config(&ControllerConfig::paper(Linearization::Feedback));
    let (chi, jet) = helix_inputs(6.0);
    let null = core::ptr::null_mut::<QuadflatController>();
    let mut storage = QuadflatController {
        words: [0; QUADFLAT_CONTROLLER_WORDS],
    };
    let mut command = QuadflatCommand::default();
    let mut text = [0 as c_char; 256];
    // SAFETY: every pointer is null or valid; the misaligned one points inside `storage`.
    unsafe {
        // Zeroed storage holds no controller.
        assert_eq!(
            quadflat_controller_step(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr(), &mut command),
            QuadflatStatus::NotInitialized
        );
        assert_eq!(
            quadflat_controller_error(&mut storage, text.as_mut_ptr(), 256),
            0
        );
        assert_eq!(
            quadflat_controller_init(null, &c, core::ptr::null_mut(), 0),
            QuadflatStatus::NullPointer
        );
        assert_eq!(
            quadflat_controller_init(&mut storage, core::ptr::null(), core::ptr::null_mut(), 0),
            QuadflatStatus::NullPointer
        );
        let misaligned = storage
            .words
            .as_mut_ptr()
            .cast::<u8>()
            .add(4)
            .cast::<QuadflatController>();
        assert_eq!(
            quadflat_controller_init(misaligned, &c, core::ptr::null_mut(), 0),
            QuadflatStatus::Misaligned
        );
        assert_eq!(
            quadflat_controller_init(&mut storage, &c, core::ptr::null_mut(), 0),
            QuadflatStatus::Ok
        );
        assert_eq!(
            quadflat_controller_step(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr(), &mut command),
            QuadflatStatus::NotReset
        );
        assert_eq!(
            quadflat_controller_step(
                &mut storage,
                6.0,
                core::ptr::null(),
                jet.as_ptr(),
                &mut command
            ),
            QuadflatStatus::NullPointer
        );
        assert_eq!(
            quadflat_controller_step(
                &mut storage,
                6.0,
                chi.as_ptr(),
                jet.as_ptr(),
                core::ptr::null_mut()
            ),
            QuadflatStatus::NullPointer
        );
        assert_eq!(
            quadflat_controller_reset(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr()),
            QuadflatStatus::Ok
        );
        let mut nan = chi;
        nan[quadflat::maps::layout::chi::Q] = f32::NAN;
        let before = command;
        assert_eq!(
            quadflat_controller_step(&mut storage, 6.0, nan.as_ptr(), jet.as_ptr(), &mut command),
            QuadflatStatus::NonFinite
        );
        assert_eq!(command, before, "a failed step writes nothing");
        let n = quadflat_controller_error(&mut storage, text.as_mut_ptr(), 256);
        assert_eq!(message(&text), "non-finite state");
        assert_eq!(n, "non-finite state".len());
        let mut tilted = chi;
        tilted[quadflat::maps::layout::chi::PHI] = 1.6;
        assert_eq!(
            quadflat_controller_step(
                &mut storage,
                6.0,
                tilted.as_ptr(),
                jet.as_ptr(),
                &mut command
            ),
            QuadflatStatus::TiltOutOfDomain
        );
        quadflat_controller_error(&mut storage, text.as_mut_ptr(), 256);
        assert!(
            message(&text).starts_with("State Roll angle 91.673°"),
            "{}",
            message(&text)
        );
        let mut falling = jet;
        falling[quadflat::maps::layout::jet::Z_D2] = -9.81;
        falling[quadflat::maps::layout::jet::X_D2] = 0.0;
        falling[quadflat::maps::layout::jet::Y_D2] = 0.0;
        assert_eq!(
            quadflat_controller_step(
                &mut storage,
                6.0,
                chi.as_ptr(),
                falling.as_ptr(),
                &mut command
            ),
            QuadflatStatus::ThrustNotPositive
        );
        // The controller was left as it was: the next good step succeeds.
        assert_eq!(
            quadflat_controller_step(&mut storage, 6.0, chi.as_ptr(), jet.as_ptr(), &mut command),
            QuadflatStatus::Ok
        );
    }
}

#[test]
fn every_status_has_its_text() {
    let count = crate::status::MESSAGES.len() as i32;
    assert_eq!(
        count,
        QuadflatStatus::NoAccelerometer as i32 + 1,
        "the last status's text"
    );
    let texts: std::vec::Vec<String> = (0..count)
        .map(|s| {
            // SAFETY: a static NUL-terminated string.
            unsafe { CStr::from_ptr(quadflat_status_message(s)) }
                .to_string_lossy()
                .to_string()
        })
        .collect();
    assert_eq!(texts[0], "ok");
    assert_eq!(
        texts[QuadflatStatus::TiltOutOfDomain as usize],
        "roll or pitch outside the domain"
    );
    let mut unique = texts.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), texts.len(), "{texts:?}");
    assert!(texts.iter().all(|t| t != "unknown status"));
    for other in [-1, count, i32::MAX] {
        // SAFETY: as above.
        let t = unsafe { CStr::from_ptr(quadflat_status_message(other)) };
        assert_eq!(t.to_str(), Ok("unknown status"));
    }
}

#[test]
fn the_storage_is_tight() {
    // Room for the controller, and not much more (the constant is this crate's choice: a
    // growing controller fails the build's assertion; a shrinking one fails here).
    let needed = crate::controller::SLOT_SIZE;
    let have = core::mem::size_of::<QuadflatController>();
    assert!(
        needed <= have && have - needed < 256,
        "{needed} bytes needed, {have} reserved"
    );
}
