//! Property test of `Controller::reset` and `Controller::step` on random inputs, finite and not:
//! never a panic, never a non-finite command or diagnostic, always a typed [`ControlError`]
//! instead, and an error leaves the controller as it was. For `Controller<f64>` and
//! `Controller<f32>` (whose inputs are the draws rounded to `f32`, as a flight computer would
//! get them: ±1e300 become ±∞ there, so its finite extremes include `f32`'s own).
//!
//! Inputs are episodes: a random configuration (both linearizations, the three derivative
//! sources — the estimator with and without an accelerometer, whose samples, finite or not, are
//! given between the steps, in both scalars —, both position laws, both feedforward sources, with and without allocation), a reset at a random perturbation of a point
//! of the paper's helix, then steps at random perturbations of the following samples. Each
//! input is drawn in one of four modes: close to the reference (mostly accepted, so the laws,
//! the differentiators and the extension run), moderately off (domain errors, saturations),
//! extreme finite values (±1e300, subnormals, ±0, angles at ±90°), or with non-finite entries
//! (NaN, ±∞, in t as well).
//!
//! `cargo test` runs [`DEFAULT_CASES`] steps; the longer run of README.md sets
//! `QUAD_STEP_PROPERTY_CASES` (e.g. `=10000000`). A failure names the case's seed, so it is
//! reproduced by `QUAD_STEP_PROPERTY_SEED=<seed>` alone.
use quad_controller::{
    AllocationConfig, Command, ControlError, Controller, ControllerConfig, DerivativeSource,
    DifferentiatorConfig, EstimatorConfig, FeedforwardSource, Linearization, PositionLaw, Real,
    RotorDrag, SensorNoise,
};
use quadflat::maps::{self, layout::chi};
use quadflat::testing::XorShift;
use quadflat::trajectory::Helix;

/// Steps checked by a plain `cargo test`.
const DEFAULT_CASES: u64 = 100_000;
/// Steps per episode (one configuration and reset).
const EPISODE: u64 = 50;

fn cases() -> u64 {
    match std::env::var("QUAD_STEP_PROPERTY_CASES") {
        Ok(text) => text
            .parse()
            .unwrap_or_else(|_| panic!("QUAD_STEP_PROPERTY_CASES must be a count, not {text:?}")),
        Err(_) => DEFAULT_CASES,
    }
}

/// How far one input is from the reference.
#[derive(Clone, Copy, Debug)]
enum Mode {
    Near,
    Off,
    Extreme,
    NonFinite,
}

struct Draw(XorShift);

impl Draw {
    fn unit(&mut self) -> f64 {
        0.5 * (self.0.symmetric() + 1.0)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.0.next_u64() % n
    }

    fn mode(&mut self) -> Mode {
        match self.below(10) {
            0..=4 => Mode::Near,
            5..=6 => Mode::Off,
            7..=8 => Mode::Extreme,
            _ => Mode::NonFinite,
        }
    }

    fn special(&mut self) -> f64 {
        const SPECIAL: [f64; 14] = [
            1e300,
            -1e300,
            f64::MAX,
            -f64::MIN_POSITIVE,
            5e-324,
            0.0,
            -0.0,
            core::f64::consts::FRAC_PI_2,
            -core::f64::consts::FRAC_PI_2,
            1e15,
            -3e8,
            1e-300,
            // f32's largest finite value and one of its subnormals.
            3.4e38,
            -1e-40,
        ];
        SPECIAL[self.below(SPECIAL.len() as u64) as usize]
    }

    fn non_finite(&mut self) -> f64 {
        [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][self.below(3) as usize]
    }

    /// `value` perturbed according to `mode` (each entry independently).
    fn perturb(&mut self, value: f64, mode: Mode) -> f64 {
        match mode {
            Mode::Near => value + 1e-3 * self.0.symmetric(),
            Mode::Off => value + 10f64.powf(4.0 * self.unit() - 1.0) * self.0.symmetric(),
            Mode::Extreme if self.below(4) == 0 => self.special(),
            Mode::NonFinite if self.below(6) == 0 => self.non_finite(),
            Mode::Extreme | Mode::NonFinite => value + 1e-3 * self.0.symmetric(),
        }
    }

    fn vector<const N: usize>(&mut self, base: &[f64; N]) -> [f64; N] {
        let mode = self.mode();
        base.map(|value| self.perturb(value, mode))
    }

    fn time(&mut self, t: f64) -> f64 {
        match self.below(50) {
            0 => self.non_finite(),
            1 => self.special(),
            _ => t,
        }
    }

    fn config(&mut self) -> ControllerConfig {
        let linearization = [Linearization::Feedback, Linearization::Feedforward];
        let mut config = ControllerConfig::paper(linearization[self.below(2) as usize]);
        config.sample_time = [1e-4, 1e-3, 1e-2][self.below(3) as usize];
        match self.below(3) {
            0 => {
                config.derivative_source =
                    DerivativeSource::Differentiator(DifferentiatorConfig::PAPER)
            }
            1 => {
                // The estimator: RotorPy's sensors, held or not, with or without accelerometer,
                // a slow to fast disturbance model, with or without the motors' lag.
                let mut sensors = SensorNoise::ROTORPY;
                if self.below(2) == 0 {
                    sensors.measurement_rate = Some(0.1 / config.sample_time);
                }
                if self.below(2) == 0 {
                    sensors.accelerometer = None;
                }
                config.derivative_source = DerivativeSource::Estimator(EstimatorConfig {
                    sensors,
                    disturbance_density: [0.1, 10.0, 1e3][self.below(3) as usize],
                    motor_time_constant: [0.0, 0.05][self.below(2) as usize],
                    initial_disturbance: [0.0, 9.81][self.below(2) as usize],
                });
            }
            _ => {}
        }
        if self.below(2) == 0 {
            config.hosm.position_law = PositionLaw::QuasiContinuous;
        }
        if self.below(3) == 0 {
            config.allocation = Some(AllocationConfig {
                arm_length: 8.84e-2,
                yaw_moment_coefficient: 0.016,
                min_rotor_thrust: 0.0,
                max_rotor_thrust: 4.0,
            });
        }
        if self.below(2) == 0 {
            config.feedforward = FeedforwardSource::ReferenceRate;
        }
        if self.below(2) == 0 {
            // The drag maps' path (model with linear rotor drag), RotorPy-sized coefficients.
            config.nominal_drag = Some(RotorDrag {
                horizontal: 0.45,
                vertical: 0.1,
            });
        }
        config
    }
}

/// Every number of a command and of the controller's estimate, for the finiteness check.
fn numbers<R: Real>(command: &Command<R>, controller: &Controller<R>) -> Vec<f64> {
    let d = &command.diagnostics;
    let mut all = vec![command.u1, d.xi, d.xi_dot, d.xi_ddot];
    all.extend(command.u2);
    all.extend(command.rotor_thrusts.into_iter().flatten());
    all.extend(d.z);
    all.extend(d.sliding.iter().flatten());
    all.extend(d.v);
    let mut all: Vec<f64> = all.into_iter().map(R::to_f64).collect();
    if let Some(e) = controller.estimate() {
        all.extend(e.axes().iter().flatten().map(|x| x.to_f64()));
        all.extend(e.covariance().iter().flatten().map(|x| x.to_f64()));
    }
    all
}

/// The controller's whole state, as text (`Debug` prints every float exactly).
fn snapshot<R: Real>(controller: &Controller<R>) -> String {
    format!("{controller:?}")
}

/// `x` rounded to the controller's scalar.
fn to<R: Real, const N: usize>(x: &[f64; N]) -> [R; N] {
    x.map(R::from_f64)
}

/// How the checked steps ended: accepted, and by error kind.
#[derive(Debug, Default)]
struct Tally {
    ok: u64,
    non_finite: u64,
    thrust: u64,
    tilt: u64,
}

impl Tally {
    fn steps(&self) -> u64 {
        self.ok + self.non_finite + self.thrust + self.tilt
    }
}

/// One episode from `seed` of `Controller<R>`, its step outcomes added to `tally`.
fn episode<R: Real>(seed: u64, tally: &mut Tally) {
    let mut draw = Draw(XorShift::new(seed));
    let config = draw.config();
    let ts = config.sample_time;
    let params = config.nominal.to_array();
    let mut controller = Controller::<R>::try_from(config).expect("a valid configuration");
    let start = Helix::PAPER.start_time + 20.0 * draw.unit();
    let reference = Helix::PAPER.jet(start);
    let mut state = maps::flat_to_state(&reference, &params).chi;
    state[chi::X] += 0.01;
    let reset_state = draw.vector(&state);
    let reset_reference = draw.vector(&reference);
    let t0 = draw.time(start);
    let before = snapshot(&controller);
    let reset = controller.reset(R::from_f64(t0), &to(&reset_state), &to(&reset_reference));
    if let Err(error) = reset {
        check_error::<R>(seed, "reset", &error);
        assert_eq!(
            snapshot(&controller),
            before,
            "seed {seed}: a failed reset changed the state"
        );
        // Reset at the unperturbed point, which is in the domain.
        controller
            .reset(R::from_f64(start), &to(&state), &to(&reference))
            .unwrap_or_else(|e| panic!("seed {seed}: reset on the helix: {e}"));
    }
    for n in 1..=EPISODE {
        let t = start + n as f64 * ts;
        let reference = Helix::PAPER.jet(t);
        let (measured, wanted, time) = (draw.vector(&state), draw.vector(&reference), draw.time(t));
        // An accelerometer sample now and then (finite or not, near 1 g or extreme).
        if draw.below(3) == 0 {
            let f = draw.vector(&[0.3, -0.2, 9.81]);
            let before = snapshot(&controller);
            if let Err(error) = controller.accelerometer(&to(&f)) {
                assert!(
                    matches!(
                        error,
                        ControlError::NoAccelerometer
                            | ControlError::NonFinite {
                                what: "accelerometer"
                            }
                    ),
                    "seed {seed}, step {n}: accelerometer: {error:?}"
                );
                assert_eq!(
                    snapshot(&controller),
                    before,
                    "seed {seed}, step {n}: a refused accelerometer sample changed the state"
                );
            }
        }
        let before = controller.clone();
        match controller.step(R::from_f64(time), &to(&measured), &to(&wanted)) {
            Ok(command) => {
                let values = numbers(&command, &controller);
                assert!(
                    values.iter().all(|v| v.is_finite()),
                    "seed {seed}, step {n}: non-finite command {command:?} for t {time}, \
                     χ {measured:?}, jet {wanted:?}"
                );
                // Keep the loop going near the reference: follow it, as a plant would.
                state = maps::flat_to_state(&reference, &params).chi;
                tally.ok += 1;
            }
            Err(error) => {
                check_error::<R>(seed, "step", &error);
                match error {
                    ControlError::NonFinite { .. } => tally.non_finite += 1,
                    ControlError::ThrustNotPositive { .. } => tally.thrust += 1,
                    _ => tally.tilt += 1,
                }
                assert_eq!(
                    snapshot(&controller),
                    snapshot(&before),
                    "seed {seed}, step {n}: the failed step ({error}) changed the state"
                );
            }
        }
    }
}

/// A step or reset error is one of the documented kinds, with a message and finite numbers
/// where the kind carries them (a NaN thrust or angle would be an error report that lies).
/// The limits are compared in `R` (an `f32` controller's minimum thrust is the configured one
/// rounded to `f32`; its tilt verdict and reported angle are a few `f32` roundings apart).
fn check_error<R: Real>(seed: u64, call: &str, error: &ControlError) {
    let angle_slack = if core::mem::size_of::<R>() == 4 {
        1e-6
    } else {
        1e-12
    };
    assert!(!error.to_string().is_empty());
    match *error {
        ControlError::NotReset => panic!("seed {seed}: {call} says NotReset after a reset"),
        ControlError::NoAccelerometer => panic!("seed {seed}: {call} says NoAccelerometer"),
        ControlError::NonFinite { what } => assert!(
            [
                "t",
                "state",
                "reference",
                "command",
                "initial estimate",
                "flat state",
                "sliding variable",
                "reference thrust",
                "estimate"
            ]
            .contains(&what),
            "seed {seed}: {call}: {what}"
        ),
        ControlError::ThrustNotPositive { thrust, min, .. } => {
            assert!(
                !thrust.is_nan() && thrust <= R::from_f64(min).to_f64(),
                "seed {seed}: {call}: {error:?}"
            );
        }
        ControlError::TiltOutOfDomain { angle, limit, .. } => {
            // The verdict compares tangents, the report is an arctangent: a rounding apart.
            assert!(
                angle.is_finite() && angle.abs() >= limit * (1.0 - angle_slack),
                "seed {seed}: {call}: {error:?}"
            );
        }
        // A difference of finite values may overflow to ±∞ (beyond any bound), never NaN.
        ControlError::MeasurementOutOfRange { value, limit, .. } => {
            assert!(
                !value.is_nan() && value.abs() > R::from_f64(limit).to_f64(),
                "seed {seed}: {call}: {error:?}"
            );
        }
        // Only `check_reference` refuses a reference beyond the design's bounds.
        ControlError::ReferenceBeyondBounds(_) => {
            panic!("seed {seed}: {call} refused a reference by the design's bounds: {error}")
        }
    }
}

#[test]
fn step_never_panics_nor_commands_a_non_finite_value() {
    property::<f64>();
}

#[test]
fn f32_step_never_panics_nor_commands_a_non_finite_value() {
    property::<f32>();
}

fn property<R: Real>() {
    let mut tally = Tally::default();
    if let Ok(seed) = std::env::var("QUAD_STEP_PROPERTY_SEED") {
        episode::<R>(
            seed.parse().expect("QUAD_STEP_PROPERTY_SEED must be a u64"),
            &mut tally,
        );
        println!("{tally:?}");
        return;
    }
    let target = cases();
    let mut seed = 0;
    while tally.steps() < target {
        episode::<R>(seed, &mut tally);
        seed += 1;
    }
    println!("{} steps in {seed} episodes: {tally:?}", tally.steps());
    // The draw reaches every outcome often: accepted steps (the laws, differentiators and
    // extension run) and each kind of error.
    let share = |n: u64| n as f64 / tally.steps() as f64;
    for (what, n) in [
        ("accepted", tally.ok),
        ("non-finite", tally.non_finite),
        ("thrust", tally.thrust),
        ("tilt", tally.tilt),
    ] {
        assert!(share(n) > 0.01, "only {n} {what} steps: {tally:?}");
    }
}
