//! The sampled-data loop: the controller runs every Ts on the (possibly noisy) measured state and
//! the reference jet at that instant; its command is held (zero-order hold) while the plant is
//! integrated over the sample with RK4. Divergence — a non-finite state, a tilt leaving the flat
//! maps' domain, an error past its bound, or a controller error — ends the run as diverged with
//! the time and the cause, keeping the data recorded so far.
//!
//! The controller computes in the scenario's [`ScalarName`]: with `f32` its inputs are
//! rounded to `f32` at its boundary and its command widened back to `f64`; the plant, the
//! reference and the metrics are `f64` in either case.

use crate::bounds::BoundError;
use crate::disturbance::NoiseSource;
use crate::metrics::{DegenerateWindow, Metrics, MetricsAccumulator};
use crate::plant::Plant;
use crate::scenario::{DivergenceLimits, InitialState, Scenario};
use crate::sensors::{specific_force, Sensors};
use quad_controller::allocation::Allocator;
use quad_controller::schema::ScalarName;
use quad_controller::{Command, ConfigError, Controller, LagCompensator, Real};
use quadflat::maps::layout;
use std::fmt;
use std::ops::Deref;

/// One recorded (decimated) instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// Plant state χ = [x y z φ θ ψ ẋ ẏ ż p q r].
    pub chi: [f64; 12],
    /// Reference [x* y* z* ψ*].
    pub reference: [f64; 4],
    /// Tracking error e = σ − σ* (x, y, z, ψ).
    pub error: [f64; 4],
    /// Applied command (u1, u21, u22, u23) held from `t` (before the disturbance).
    pub input: [f64; 4],
    /// Rotor thrusts F1..F4 when the allocation is on.
    pub rotor_thrusts: Option<[f64; 4]>,
    /// Whether the allocation clipped the command.
    pub saturated: bool,
}

/// Why a run diverged.
#[derive(Clone, Debug, PartialEq)]
pub enum DivergenceCause {
    /// The plant state became NaN or infinite.
    NonFiniteState,
    /// |φ| or |θ| reached the bound (the flat maps' domain is |φ|, |θ| < π/2).
    TiltOutOfDomain {
        /// Roll \[rad\].
        phi: f64,
        /// Pitch \[rad\].
        theta: f64,
    },
    /// A tracking error exceeded its bound.
    ErrorBound {
        /// "x", "y", "z" or "psi".
        axis: &'static str,
        /// The error.
        error: f64,
    },
    /// The controller refused the sample (its error message).
    Controller(String),
}

impl fmt::Display for DivergenceCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DivergenceCause::NonFiniteState => write!(f, "non-finite plant state"),
            DivergenceCause::TiltOutOfDomain { phi, theta } => write!(
                f,
                "tilt out of the flat maps' domain (phi = {:.1} deg, theta = {:.1} deg)",
                phi.to_degrees(),
                theta.to_degrees()
            ),
            DivergenceCause::ErrorBound { axis, error } => {
                write!(f, "tracking error on {axis} past its bound ({error:.3})")
            }
            DivergenceCause::Controller(msg) => write!(f, "controller error: {msg}"),
        }
    }
}

/// When and why a run diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Time of detection \[s\].
    pub time: f64,
    /// Cause.
    pub cause: DivergenceCause,
}

/// Everything a run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Indexes over the metrics window; `None` when the run diverged (indexes over a window cut
    /// short by the divergence would not be comparable with a full run's, so none are given).
    pub metrics: Option<Metrics>,
    /// `Some` if the run diverged.
    pub divergence: Option<Divergence>,
    /// Decimated time series.
    pub samples: Vec<Sample>,
    /// Fraction of controller samples at which the allocation clipped the command.
    pub saturated_fraction: f64,
    /// Controller samples computed.
    pub steps: u64,
}

/// Error that prevents a run from starting or from giving indexes (a scenario changed after
/// validation into one outside the bounds).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The controller rejected its configuration.
    #[error(transparent)]
    Controller(#[from] ConfigError),
    /// A run bound is broken.
    #[error(transparent)]
    Bound(#[from] BoundError),
    /// The metrics window holds fewer than two samples.
    #[error(transparent)]
    Window(#[from] DegenerateWindow),
}

/// Controller samples between two progress reports of [`simulate_observed`].
pub const PROGRESS_INTERVAL: u64 = 1 << 16;

/// The flat output σ = [x y z ψ] of a reference jet.
fn flat_output(jet: &[f64; 18]) -> [f64; 4] {
    use layout::jet::{PSI, X, Y, Z};
    [jet[X], jet[Y], jet[Z], jet[PSI]]
}

fn tracking_error(chi: &[f64; 12], jet: &[f64; 18]) -> [f64; 4] {
    use layout::chi::{PSI, X, Y, Z};
    let wanted = flat_output(jet);
    [
        chi[X] - wanted[0],
        chi[Y] - wanted[1],
        chi[Z] - wanted[2],
        chi[PSI] - wanted[3],
    ]
}

/// The plant state at `t` for the scenario's initial-state choice.
pub fn initial_state(scenario: &Scenario) -> [f64; 12] {
    match scenario.initial_state() {
        InitialState::Explicit(chi) => *chi,
        InitialState::OnReference => {
            let jet = scenario.reference().jet(0.0);
            quadflat::maps::flat_to_state(&jet, &scenario.plant().to_array()).chi
        }
    }
}

fn check_state(chi: &[f64; 12], scenario: &Scenario) -> Option<DivergenceCause> {
    if chi.iter().any(|v| !v.is_finite()) {
        return Some(DivergenceCause::NonFiniteState);
    }
    let (phi, theta) = (chi[layout::chi::PHI], chi[layout::chi::THETA]);
    let bound = scenario.divergence().max_tilt;
    if phi.abs() >= bound || theta.abs() >= bound {
        return Some(DivergenceCause::TiltOutOfDomain { phi, theta });
    }
    None
}

fn check_error(error: &[f64; 4], limits: &DivergenceLimits) -> Option<DivergenceCause> {
    const AXES: [&str; 4] = ["x", "y", "z", "psi"];
    let bounds = [
        limits.max_position_error,
        limits.max_position_error,
        limits.max_position_error,
        limits.max_yaw_error,
    ];
    (0..4).find_map(|i| {
        (error[i].abs() > bounds[i]).then(|| DivergenceCause::ErrorBound {
            axis: AXES[i],
            error: error[i],
        })
    })
}

/// Simulates one scenario from t = 0 to its end time.
pub fn simulate(scenario: &Scenario) -> Result<RunOutcome, RunError> {
    simulate_observed(scenario, &|_| {})
}

/// [`simulate`], calling `progress(n)` after every [`PROGRESS_INTERVAL`] controller samples with
/// n = [`PROGRESS_INTERVAL`] (the samples done since the last call; the total is
/// [`crate::bounds::RunSize::steps`]).
pub fn simulate_observed(
    scenario: &Scenario,
    progress: &dyn Fn(u64),
) -> Result<RunOutcome, RunError> {
    match (scenario.controller_scalar(), scenario.controller_inputs()) {
        (ScalarName::F64, ScalarName::F64) => simulate_in::<Double>(scenario, progress),
        (ScalarName::F64, ScalarName::F32) => {
            simulate_in::<DoubleOnSingleInputs>(scenario, progress)
        }
        // An f32 controller has f32 inputs (the scenario refuses controller_inputs = "f64" then).
        (ScalarName::F32, _) => simulate_in::<Single>(scenario, progress),
    }
}

/// What the controller's inputs become at its boundary, and the scalar it computes in.
trait Boundary {
    type Scalar: Real;
    /// `x` at the controller's boundary.
    fn boundary<const N: usize>(x: &[f64; N]) -> impl Deref<Target = [Self::Scalar; N]> + '_;
}

/// The `f64` controller on the `f64` values: `x` itself (borrowed, not copied: the default loop
/// does what it did before the scalar was a choice).
struct Double;

impl Boundary for Double {
    type Scalar = f64;
    #[inline(always)]
    fn boundary<const N: usize>(x: &[f64; N]) -> impl Deref<Target = [f64; N]> + '_ {
        x
    }
}

/// The `f32` controller: `x` rounded to `f32`.
struct Single;

impl Boundary for Single {
    type Scalar = f32;
    #[inline(always)]
    fn boundary<const N: usize>(x: &[f64; N]) -> impl Deref<Target = [f32; N]> + '_ {
        Owned(x.map(f32::from_f64))
    }
}

/// The `f64` controller on the values rounded to `f32` (`controller_inputs = "f32"`): the `f32`
/// controller's inputs with the `f64` arithmetic.
struct DoubleOnSingleInputs;

impl Boundary for DoubleOnSingleInputs {
    type Scalar = f64;
    #[inline(always)]
    fn boundary<const N: usize>(x: &[f64; N]) -> impl Deref<Target = [f64; N]> + '_ {
        Owned(x.map(|v| f64::from(f32::from_f64(v))))
    }
}

/// A converted copy at the boundary.
struct Owned<T>(T);

impl<T> Deref for Owned<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// [`simulate_observed`] with `Controller<B::Scalar>` and the inputs of `B`.
fn simulate_in<B: Boundary>(
    scenario: &Scenario,
    progress: &dyn Fn(u64),
) -> Result<RunOutcome, RunError> {
    let size = scenario.timing().size()?;
    let mut controller = Controller::<B::Scalar>::try_from(*scenario.controller())?;
    let ts = scenario.controller().sample_time;
    let plant = Plant {
        params: *scenario.plant(),
        disturbance: scenario.disturbance().map(|d| {
            d.evaluator(ts / f64::from(scenario.substeps()))
                .with_reading(*scenario.disturbance_reading())
        }),
        terms: *scenario.plant_terms(),
    };
    let mut noise = scenario.noise().map(NoiseSource::new);
    let mut sensors = scenario.sensors().map(|s| Sensors::new(s, ts));
    let (steps, decimation) = (size.steps, size.decimation);
    // Grows as it is filled (at most `size.rows`): nothing is reserved from the end time.
    let mut samples = Vec::new();
    let mut metrics = MetricsAccumulator::new(scenario.metrics_start());
    let mut chi = initial_state(scenario);
    // The applied input of a plant with motor lag: the reference's at t = 0 (as the state).
    let lagged = scenario.plant_terms().motor_time_constant > 0.0;
    let mut applied = {
        let u = quadflat::maps::flat_to_input(
            &scenario.reference().jet(0.0),
            &scenario.plant().to_array(),
        );
        [u.u1, u.u2[0], u.u2[1], u.u2[2]]
    };
    // The design's motor-lag compensation of the lagged inputs (`[controller] motor_lag`):
    // the command that makes the applied input follow the controller's with τ_c, re-clipped by
    // the allocation (if any) so that the prediction follows what is applied.
    let mut compensator = scenario
        .controller()
        .motor_lag
        .map(|lag| LagCompensator::new(&lag, ts, applied));
    let allocation = scenario
        .controller()
        .allocation
        .as_ref()
        .map(Allocator::<f64>::new);
    let mut saturated_steps = 0u64;
    let mut divergence = None;
    // The controller's measurement of χ at controller sample k ([noise] or [sensors]: never both).
    let mut measure = |k: u64, chi: &[f64; 12], sensors: &mut Option<Sensors>| match (
        noise.as_mut(),
        sensors.as_mut(),
    ) {
        (Some(n), _) => n.measure(chi),
        (None, Some(s)) => s.measure(k, chi),
        (None, None) => *chi,
    };

    let jet0 = scenario.reference().jet(0.0);
    let reset = controller.reset(
        B::Scalar::from_f64(0.0),
        &B::boundary(&measure(0, &chi, &mut sensors)),
        &B::boundary(&jet0),
    );
    if let Err(e) = reset {
        divergence = Some(Divergence {
            time: 0.0,
            cause: DivergenceCause::Controller(e.to_string()),
        });
    }
    let mut command = Command::default();
    let mut k = 0u64;
    // Samples k with k % decimation == 0 are recorded; this counts down to the next one.
    let mut until_recorded = 0u64;
    while divergence.is_none() && k < steps {
        let t = k as f64 * ts;
        let jet = scenario.reference().jet(t);
        let error = tracking_error(&chi, &jet);
        if let Some(cause) = check_error(&error, scenario.divergence()) {
            divergence = Some(Divergence { time: t, cause });
            break;
        }
        metrics.add_error(t, error);
        // Written in place into the loop's one command (no copy of the result per sample).
        let sensed = measure(k, &chi, &mut sensors);
        let (time, measured, wanted) = (
            B::Scalar::from_f64(t),
            B::boundary(&sensed),
            B::boundary(&jet),
        );
        if let Err(e) = controller.step_into(time, &measured, &wanted, &mut command) {
            divergence = Some(Divergence {
                time: t,
                cause: DivergenceCause::Controller(e.to_string()),
            });
            break;
        }
        let mut input =
            [command.u1, command.u2[0], command.u2[1], command.u2[2]].map(B::Scalar::to_f64);
        let mut saturated = command.saturated;
        if let Some(c) = compensator.as_mut() {
            let sent = c.command_with(&input, None, |wanted| match &allocation {
                None => *wanted,
                Some(a) => {
                    let clipped = a.allocate(wanted[0], &[wanted[1], wanted[2], wanted[3]]);
                    [clipped.u1, clipped.u2[0], clipped.u2[1], clipped.u2[2]]
                }
            });
            input = sent.command;
            saturated |= sent.any_saturated();
        }
        saturated_steps += u64::from(saturated);
        if until_recorded == 0 {
            until_recorded = decimation;
            samples.push(Sample {
                t,
                chi,
                reference: flat_output(&jet),
                error,
                input,
                rotor_thrusts: command.rotor_thrusts.map(|f| f.map(B::Scalar::to_f64)),
                saturated,
            });
        }
        until_recorded -= 1;
        match (scenario.isi_of_applied_input(), &plant.disturbance) {
            // The plant's input u + du, du sampled with the command (`metrics.isi_input`).
            (true, Some(d)) => {
                let (du1, du2) = d.evaluate(t, &chi);
                let applied = [
                    input[0] + du1,
                    input[1] + du2[0],
                    input[2] + du2[1],
                    input[3] + du2[2],
                ];
                metrics.add_held_input(t, ts, applied);
            }
            _ => metrics.add_held_input(t, ts, input),
        }
        // The accelerometer's sample of this sample's state and applied input, for the next step.
        if let Some(s) = sensors.as_mut().filter(|s| s.has_accelerometer()) {
            let u = if lagged { applied } else { input };
            let a = plant.acceleration(t, &chi, u[0], &[u[1], u[2], u[3]]);
            let f = specific_force(&chi, &a, plant.params.gravity);
            if let Some(f) = s.accelerometer(&f) {
                if let Err(e) = controller.accelerometer(&B::boundary(&f)) {
                    divergence = Some(Divergence {
                        time: t,
                        cause: DivergenceCause::Controller(e.to_string()),
                    });
                    break;
                }
            }
        }
        if lagged {
            plant.advance_lagged(t, &mut chi, &mut applied, &input, ts, scenario.substeps());
        } else {
            plant.advance(
                t,
                &mut chi,
                input[0],
                &[input[1], input[2], input[3]],
                ts,
                scenario.substeps(),
            );
        }
        k += 1;
        if k % PROGRESS_INTERVAL == 0 {
            progress(PROGRESS_INTERVAL);
        }
        if let Some(cause) = check_state(&chi, scenario) {
            divergence = Some(Divergence {
                time: k as f64 * ts,
                cause,
            });
        }
    }
    let metrics = if divergence.is_none() {
        // Close the trapezoid at the end time.
        let t = steps as f64 * ts;
        let error = tracking_error(&chi, &scenario.reference().jet(t));
        metrics.add_error(t, error);
        Some(metrics.finish()?)
    } else {
        None
    };
    Ok(RunOutcome {
        metrics,
        divergence,
        samples,
        saturated_fraction: if k > 0 {
            saturated_steps as f64 / k as f64
        } else {
            0.0
        },
        steps: k,
    })
}
