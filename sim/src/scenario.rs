//! Scenario files (TOML): the schema, its defaults (the paper's case study) and its validation.
//!
//! The schema is documented with examples in `scenarios/README.md`. Every table rejects unknown
//! keys; every value is checked, and an error names the key, the value and what was expected.
//! Every section is optional: an empty file is the paper's feedback-linearized nominal run.
//! A file is at most [`MAX_FILE_BYTES`]; names are [`ScenarioName`]s; the run bounds are
//! [`crate::bounds`]'s. `--set KEY=VALUE` overrides ([`Override`]) are applied to the parsed
//! document and validated with it; an error they cause names the `--set`.

use crate::bounds::{BoundError, Timing};
use crate::disturbance::{
    DisturbanceFrame, DisturbanceReading, MeasurementNoise, SinusoidalDisturbance,
};
use crate::files::{self, Links};
use crate::name::{NameError, ScenarioName};
use crate::plant::PlantTerms;
use crate::reference::{Helix, Hover, Reference, SmoothHelix, SmoothStep, StepHelix};
use crate::sensors::{Inertial, SensorModel};
use quad_controller::schema::{
    self, checked_params, finite_array, invalid, non_negative, non_negative_array, number,
    positive, resolve_actuators, ActuatorTable, ControllerTable, ScalarName, SchemaError,
};
use quad_controller::{
    check_sampled_reference, Controller, ControllerConfig, DerivativeSource, Params, RefusedSample,
    Vehicle,
};
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest scenario (or campaign) file, in bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The paper's N and P columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Condition {
    /// The plant equals the controller's model; no disturbance, no noise.
    Nominal,
    /// Anything else.
    Perturbed,
}

impl Condition {
    /// Its name in results and titles: `"nominal"`, `"perturbed"` (equal to the serde name).
    pub const fn name(self) -> &'static str {
        match self {
            Condition::Nominal => "nominal",
            Condition::Perturbed => "perturbed",
        }
    }
}

/// A fully resolved scenario, ready to simulate. Its fields are read through accessors and
/// changed only through the validating `with_*` methods, so a scenario that exists is valid
/// (values in range, run bounds held, a valid name).
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name (file stem by default): the stem of the output files.
    name: ScenarioName,
    /// Free text.
    description: String,
    /// End time of the run [s] (the paper does not state it; default 40).
    end_time: f64,
    /// RK4 sub-steps per controller sample (default 1).
    substeps: u32,
    /// Rate of the recorded time series [Hz] (CSV and figures; default 200).
    output_rate: f64,
    /// The controller, including its nominal model and the actuator limits.
    controller: ControllerConfig,
    /// The scalar the controller computes in (`[controller] scalar`; default f64).
    controller_scalar: ScalarName,
    /// The precision of the controller's inputs (`[simulation] controller_inputs`; default the
    /// scalar).
    controller_inputs: ScalarName,
    /// The plant's parameters (the "real" vehicle).
    plant: Params,
    /// The plant's terms outside model (1) (`[plant] rotor_drag`, `motor_time_constant`;
    /// [`PlantTerms::NONE`] unless given).
    plant_terms: PlantTerms,
    /// The reference trajectory.
    reference: Reference,
    /// The initial plant state.
    initial_state: InitialState,
    /// Additive input disturbance, if any.
    disturbance: Option<SinusoidalDisturbance>,
    /// How the disturbance vectors map to the inputs (frame, torque or angular acceleration).
    disturbance_reading: DisturbanceReading,
    /// Measurement noise, if any.
    noise: Option<MeasurementNoise>,
    /// The sensors (`[sensors]`), if any (not with `noise`).
    sensors: Option<SensorModel>,
    /// Start of the metrics window [s] (paper: 10).
    metrics_start: f64,
    /// The ISI integrates the plant's input u + du instead of the command u (`metrics.isi_input
    /// = "applied"`; default "command").
    isi_of_applied_input: bool,
    /// Divergence bounds.
    divergence: DivergenceLimits,
}

impl Scenario {
    /// Short name (file stem by default): the stem of the output files.
    pub fn name(&self) -> &ScenarioName {
        &self.name
    }

    /// Free text.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// End time of the run \[s\] (the paper does not state it; default 40).
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// RK4 sub-steps per controller sample (default 1).
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Rate of the recorded time series \[Hz\] (CSV and figures; default 200).
    pub fn output_rate(&self) -> f64 {
        self.output_rate
    }

    /// The controller, including its nominal model and the actuator limits.
    pub fn controller(&self) -> &ControllerConfig {
        &self.controller
    }

    /// The scalar the controller computes in (`[controller] scalar`).
    pub fn controller_scalar(&self) -> ScalarName {
        self.controller_scalar
    }

    /// The precision of the controller's inputs (`[simulation] controller_inputs`): its scalar,
    /// or `f32` for the `f64` controller fed the `f32` controller's rounded inputs.
    pub fn controller_inputs(&self) -> ScalarName {
        self.controller_inputs
    }

    /// The plant's parameters (the "real" vehicle).
    pub fn plant(&self) -> &Params {
        &self.plant
    }

    /// The plant's terms outside model (1) ([`PlantTerms::NONE`] unless `[plant]` gives them).
    pub fn plant_terms(&self) -> &PlantTerms {
        &self.plant_terms
    }

    /// The reference trajectory.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The initial plant state.
    pub fn initial_state(&self) -> &InitialState {
        &self.initial_state
    }

    /// Additive input disturbance, if any.
    pub fn disturbance(&self) -> Option<&SinusoidalDisturbance> {
        self.disturbance.as_ref()
    }

    /// How the disturbance vectors map to the inputs.
    pub fn disturbance_reading(&self) -> &DisturbanceReading {
        &self.disturbance_reading
    }

    /// Whether the ISI integrates the plant's input u + du (`metrics.isi_input = "applied"`).
    pub fn isi_of_applied_input(&self) -> bool {
        self.isi_of_applied_input
    }

    /// Measurement noise, if any.
    pub fn noise(&self) -> Option<&MeasurementNoise> {
        self.noise.as_ref()
    }

    /// The sensors of `[sensors]`, if any.
    pub fn sensors(&self) -> Option<&SensorModel> {
        self.sensors.as_ref()
    }

    /// Start of the metrics window \[s\] (paper: 10).
    pub fn metrics_start(&self) -> f64 {
        self.metrics_start
    }

    /// Divergence bounds.
    pub fn divergence(&self) -> &DivergenceLimits {
        &self.divergence
    }

    /// The same scenario under another name.
    pub fn with_name(mut self, name: ScenarioName) -> Scenario {
        self.name = name;
        self
    }

    /// The same scenario with another plant (positive, finite mass, gravity and inertias).
    pub fn with_plant(mut self, plant: Params) -> Result<Scenario, ScenarioError> {
        self.plant = checked_params("plant", plant)?;
        Ok(self)
    }

    /// The same scenario with another disturbance (non-negative amplitudes and frequency,
    /// finite phases).
    pub fn with_disturbance(
        mut self,
        disturbance: Option<SinusoidalDisturbance>,
    ) -> Result<Scenario, ScenarioError> {
        self.disturbance = disturbance.map(checked_disturbance).transpose()?;
        Ok(self)
    }

    /// The same scenario recorded at another rate (positive, at most the controller rate, within
    /// the row bound).
    pub fn with_output_rate(mut self, rate: f64) -> Result<Scenario, ScenarioError> {
        self.output_rate = positive("simulation.output_rate", rate)?;
        self.check_timing()?;
        Ok(self)
    }

    /// The reference at the samples the controller flies, t = k Ts for k < the run's samples, checked whole
    /// before flying ([`check_sampled_reference`], by the `f64` controller).
    fn check_reference(&self) -> Result<(), ScenarioError> {
        let steps = self.timing().size()?.steps;
        let controller = Controller::new(self.controller).map_err(SchemaError::Controller)?;
        let ts = self.controller.sample_time;
        let samples = (0..steps).map(|k| self.reference.jet(k as f64 * ts));
        check_sampled_reference(&controller, samples).map_err(ScenarioError::Reference)
    }

    /// The run bounds and the recorded rate against the controller rate.
    fn check_timing(&self) -> Result<(), ScenarioError> {
        self.timing().size()?;
        if self.output_rate * self.controller.sample_time > 1.0 + 1e-12 {
            return Err(invalid(
                "simulation.output_rate",
                number(self.output_rate),
                "at most the controller rate 1/controller.sample_time",
            )
            .into());
        }
        Ok(())
    }

    /// [`Condition::Nominal`] when the plant equals the controller's model (parameters, rotor
    /// drag, no motor lag) and there is no disturbance or noise, [`Condition::Perturbed`]
    /// otherwise.
    pub fn condition(&self) -> Condition {
        let disturbed = self
            .disturbance
            .is_some_and(|d| d.force_amplitude != 0.0 || d.moment_amplitude != 0.0);
        // The controller's model is exact when its drag (none: zero) is the plant's and the
        // plant has no lag.
        let model_drag = self
            .controller
            .nominal_drag
            .map_or([0.0; 3], |d| d.diagonal());
        if self.plant != self.controller.nominal
            || self.plant_terms.rotor_drag != model_drag
            || self.plant_terms.motor_time_constant != 0.0
            || disturbed
            || self.noise.is_some()
            || self.sensors.is_some()
        {
            Condition::Perturbed
        } else {
            Condition::Nominal
        }
    }

    /// The timing the run bounds apply to ([`Timing::size`]).
    pub fn timing(&self) -> Timing {
        Timing {
            end_time: self.end_time,
            sample_time: self.controller.sample_time,
            substeps: self.substeps,
            output_rate: self.output_rate,
            metrics_start: self.metrics_start,
        }
    }

    /// Whether the actuator limits (allocation and clipping) are on.
    pub fn saturation(&self) -> bool {
        self.controller.allocation.is_some()
    }
}

/// Where the plant starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InitialState {
    /// The flat state of the reference at t = 0 (Eq. (3)–(4) applied to the reference jet).
    OnReference,
    /// An explicit χ = [x y z φ θ ψ ẋ ẏ ż p q r].
    Explicit([f64; 12]),
}

/// Bounds past which a run is declared diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceLimits {
    /// Maximum |position error| on any axis \[m\].
    pub max_position_error: f64,
    /// Maximum |yaw error| \[rad\].
    pub max_yaw_error: f64,
    /// Maximum |φ| and |θ| \[rad\]; the flat maps' domain is |φ|, |θ| < π/2.
    pub max_tilt: f64,
}

/// Why a scenario could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Not valid TOML, an unknown key or a value of the wrong type (the message names the key
    /// and the line; lines are cut at [`ECHO_LEN`] characters).
    #[error("{0}")]
    Parse(String),
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// The file is larger than [`MAX_FILE_BYTES`].
    #[error("{path} is larger than {limit} bytes, the limit of a scenario or campaign file")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit, in bytes.
        limit: u64,
    },
    /// A run bound (samples, rows, sample time, sub-steps, metrics window) is broken.
    #[error("{0} (run bounds: scenarios/README.md)")]
    Bound(#[from] BoundError),
    /// The name (or, without one, the file stem) is not a valid [`ScenarioName`].
    #[error("invalid {origin} {value:?}: {source}")]
    Name {
        /// `` `name` `` or "file stem (set `name`)".
        origin: String,
        /// The text (cut at [`ECHO_LEN`] characters).
        value: String,
        /// Why.
        source: NameError,
    },
    /// The `[controller]` or `[vehicle]` table does not resolve (the controller crate's schema:
    /// a value, the vehicle, the design rule or the controller's validation).
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// A `--set KEY=VALUE` that is not one dotted key and one TOML value.
    #[error("invalid --set {assignment}: {why}")]
    OverrideSyntax {
        /// The assignment (cut at [`ECHO_LEN`] characters).
        assignment: String,
        /// Why.
        why: String,
    },
    /// The error appeared when this `--set` was applied.
    #[error("--set {assignment}: {source}")]
    Override {
        /// Its position among the overrides (0-based).
        index: usize,
        /// The assignment (cut at [`ECHO_LEN`] characters).
        assignment: String,
        /// The error.
        source: Box<ScenarioError>,
    },
    /// The reference is beyond what the controller can fly, found before flying: a sample at
    /// the controller's rate outside the flat maps' domain or the design's bounds
    /// ([`quad_controller::check_sampled_reference`]). `[controller] preflight = false` flies it
    /// anyway.
    #[error("{0} (checked before flying; `[controller] preflight = false` flies it anyway)")]
    Reference(RefusedSample),
    /// Two scenarios of one command share a name (their outputs would overwrite each other).
    #[error("two scenarios of this command are named `{0}`: their outputs would overwrite each other (set distinct names)")]
    DuplicateName(String),
}

/// Longest text of the input echoed in an error, in characters.
pub const ECHO_LEN: usize = 120;

/// `text` cut at [`ECHO_LEN`] characters (with "…" when cut).
pub fn echo(text: &str) -> String {
    if text.chars().count() <= ECHO_LEN {
        text.to_string()
    } else {
        let mut cut: String = text.chars().take(ECHO_LEN).collect();
        cut.push('…');
        cut
    }
}

/// A document that does not deserialize: the key path where serde stopped (`controller.gains`,
/// `reference.helix.radius`, `set[1]`; empty at the top level) and TOML's error (with a line
/// and column when it has them).
#[derive(Debug)]
pub(crate) struct DocumentError {
    /// The dotted key path.
    pub path: String,
    /// TOML's error.
    pub error: toml::de::Error,
}

impl std::fmt::Display for DocumentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.path.is_empty(), self.error.span()) {
            (true, _) => write!(f, "{}", self.error),
            // With the line and column of the text.
            (false, Some(_)) => write!(f, "key `{}`: {}", self.path, self.error),
            // From a table (overrides applied): the message alone (TOML's own text would
            // repeat the key as "in `...`").
            (false, None) => write!(f, "key `{}`: {}", self.path, self.error.message()),
        }
    }
}

/// The path of a `serde_path_to_error` error as a dotted key (`.` alone: none).
fn keyed(e: serde_path_to_error::Error<toml::de::Error>) -> DocumentError {
    let path = e.path().to_string();
    DocumentError {
        path: if path == "." { String::new() } else { path },
        error: e.into_inner(),
    }
}

/// Deserializes a TOML table into `T`, tracking the key path of an error.
pub(crate) fn from_table<T: serde::de::DeserializeOwned>(
    table: toml::Table,
) -> Result<T, DocumentError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(keyed)
}

/// Deserializes a whole TOML document into `T`, refusing what the direct parse lets through,
/// with the key path of an error ([`DocumentError`]).
///
/// `toml::from_str` fills a fixed-length array (`gains = [..]`, `[f64; 4]`) from the first
/// elements and drops the rest; the same document through a [`toml::Table`] checks the length
/// ("invalid length 5, expected fewer elements in array"). The direct parse runs first, for its
/// errors' line and column; a document it accepts is checked again the second way.
pub(crate) fn from_document<T: serde::de::DeserializeOwned>(
    text: &str,
) -> Result<T, DocumentError> {
    let value = serde_path_to_error::deserialize(toml::Deserializer::new(text)).map_err(keyed)?;
    let table = toml::from_str::<toml::Table>(text).map_err(|error| DocumentError {
        path: String::new(),
        error,
    })?;
    from_table::<T>(table)?;
    Ok(value)
}

/// `text` with every line cut at [`ECHO_LEN`] characters (a parse error quotes the input's line).
pub(crate) fn cut_lines(text: &str) -> String {
    text.lines().map(echo).collect::<Vec<_>>().join("\n")
}

fn parse_error(e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Parse(cut_lines(&e.to_string()))
}

// ---------------------------------------------------------------------------------------------
// The file schema (serde). Field docs are the schema's documentation; defaults are the paper's.
// ---------------------------------------------------------------------------------------------

/// Top level of a scenario file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name (default: the file stem).
    pub name: Option<String>,
    /// Description.
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    simulation: SimulationSection,
    #[serde(default)]
    controller: ControllerTable,
    vehicle: Option<Vehicle>,
    nominal: Option<ParamsSection>,
    #[serde(default)]
    plant: PlantSection,
    reference: Option<ReferenceSection>,
    initial_state: Option<InitialStateSection>,
    disturbance: Option<DisturbanceSection>,
    noise: Option<NoiseSection>,
    sensors: Option<SensorsSection>,
    actuators: Option<ActuatorTable>,
    #[serde(default)]
    metrics: MetricsSection,
    #[serde(default)]
    divergence: DivergenceSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct SimulationSection {
    end_time: f64,
    substeps: u32,
    output_rate: f64,
    /// `"f32"`: the controller's inputs rounded to `f32` (with `controller.scalar = "f64"`: the
    /// `f32` controller's inputs, the `f64` arithmetic). Default: the controller's scalar.
    controller_inputs: Option<ScalarName>,
}

impl Default for SimulationSection {
    fn default() -> Self {
        SimulationSection {
            end_time: 40.0,
            substeps: 1,
            output_rate: 200.0,
            controller_inputs: None,
        }
    }
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct ParamsSection {
    mass: f64,
    #[serde(default = "default_gravity")]
    gravity: f64,
    inertia: [f64; 3],
}

fn default_gravity() -> f64 {
    Params::PAPER.gravity
}

/// Which model carries the "modeling error of 10 % on mass and inertia" (a reading: the paper
/// does not say).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum ErrorOn {
    /// The plant = factor × nominal; the controller keeps `[nominal]` (our default).
    Plant,
    /// The controller's model = factor × nominal; the plant keeps `[nominal]` (Table I is the
    /// simulated vehicle's).
    Controller,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PlantSection {
    mass_factor: f64,
    inertia_factor: f64,
    error_on: ErrorOn,
    /// Linear rotor drag diag(dx, dy, dz) [1/s] ([`PlantTerms::rotor_drag`]).
    rotor_drag: [f64; 3],
    /// First-order motor lag τ [s] ([`PlantTerms::motor_time_constant`]).
    motor_time_constant: f64,
}

impl Default for PlantSection {
    fn default() -> Self {
        PlantSection {
            mass_factor: 1.0,
            inertia_factor: 1.0,
            error_on: ErrorOn::Plant,
            rotor_drag: [0.0; 3],
            motor_time_constant: 0.0,
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct HelixSection {
    start_time: Option<f64>,
    center: Option<[f64; 2]>,
    radius: Option<f64>,
    angular_rate: Option<f64>,
    climb_rate: Option<f64>,
    altitude: Option<f64>,
    yaw: Option<f64>,
    yaw_rate: Option<f64>,
}

/// `reference.kind`.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum ReferenceKind {
    StepHelix,
    Hover,
    SmoothHelix,
    SmoothStep,
}

impl ReferenceKind {
    fn name(self) -> &'static str {
        match self {
            ReferenceKind::StepHelix => "step_helix",
            ReferenceKind::Hover => "hover",
            ReferenceKind::SmoothHelix => "smooth_helix",
            ReferenceKind::SmoothStep => "smooth_step",
        }
    }
}

/// `[reference]`: the keys of every kind in one table (so an error names its key), each kind
/// refusing the keys it does not read ([`given_keys_of`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReferenceSection {
    kind: ReferenceKind,
    /// step_helix, smooth_helix, smooth_step (default the origin).
    start: Option<[f64; 3]>,
    /// step_helix.
    step_time: Option<f64>,
    /// step_helix, smooth_step (required).
    target: Option<[f64; 3]>,
    /// Every kind (hover: default 0).
    yaw: Option<f64>,
    /// step_helix, smooth_helix.
    helix: Option<HelixSection>,
    /// hover (required).
    position: Option<[f64; 3]>,
    /// smooth_helix.
    blend_start: Option<f64>,
    /// smooth_step (default 0).
    start_time: Option<f64>,
    /// smooth_step (required).
    duration: Option<f64>,
}

/// `initial_state.kind`.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum InitialKind {
    OnReference,
    Explicit,
}

/// `[initial_state]` (absent: on the reference).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialStateSection {
    kind: InitialKind,
    /// explicit (required).
    state: Option<[f64; 12]>,
}

/// Refuses a key given in a table whose `kind` does not read it: `given` lists every optional
/// key of the table with whether it is set, `reads` the keys this kind reads.
fn given_keys_of(
    table: &str,
    kind: &str,
    given: &[(&str, bool)],
    reads: &[&str],
) -> Result<(), SchemaError> {
    match given.iter().find(|(key, set)| *set && !reads.contains(key)) {
        Some((key, _)) => Err(invalid(
            &format!("{table}.{key}"),
            "a value",
            &format!(
                "no value with {table}.kind = \"{kind}\" (it reads {})",
                if reads.is_empty() {
                    "no other key".to_string()
                } else {
                    reads.join(", ")
                }
            ),
        )),
        None => Ok(()),
    }
}

/// A key a kind requires.
fn required<T>(table: &str, kind: &str, key: &str, value: Option<T>) -> Result<T, SchemaError> {
    value.ok_or_else(|| {
        invalid(
            &format!("{table}.{key}"),
            "(missing)",
            &format!("a value (required with {table}.kind = \"{kind}\")"),
        )
    })
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum FrameName {
    World,
    Body,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum MomentKind {
    /// Du2 in N m (as printed).
    Torque,
    /// Du2 in rad/s²: du2 = I Rᵀ Du2 [...] with the plant's inertia.
    AngularAcceleration,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct DisturbanceSection {
    force_amplitude: f64,
    moment_amplitude: f64,
    frequency_hz: f64,
    force_phases: [f64; 3],
    moment_phases: [f64; 3],
    frame: FrameName,
    moment_kind: MomentKind,
}

impl Default for DisturbanceSection {
    fn default() -> Self {
        let p = SinusoidalDisturbance::PAPER;
        DisturbanceSection {
            force_amplitude: p.force_amplitude,
            moment_amplitude: p.moment_amplitude,
            frequency_hz: p.frequency_hz,
            force_phases: p.force_phases,
            moment_phases: p.moment_phases,
            frame: FrameName::World,
            moment_kind: MomentKind::Torque,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NoiseSection {
    #[serde(default)]
    position: f64,
    #[serde(default)]
    attitude: f64,
    #[serde(default)]
    velocity: f64,
    #[serde(default)]
    body_rate: f64,
    seed: u64,
}

/// `[sensors]`: the simulated sensors (`crate::sensors`); unset densities are RotorPy's
/// `Environment` defaults (`SensorModel::rotorpy`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorsSection {
    seed: u64,
    /// The motion capture's rate [Hz]; default 1/controller.sample_time.
    rate: Option<f64>,
    position_noise_density: Option<f64>,
    velocity_noise_density: Option<f64>,
    attitude_noise_density: Option<f64>,
    rate_noise_density: Option<f64>,
    accelerometer: Option<InertialSection>,
    gyro: Option<InertialSection>,
}

/// `[sensors.accelerometer]`, `[sensors.gyro]`.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct InertialSection {
    noise_density: f64,
    #[serde(default)]
    bias: [f64; 3],
}

/// The sensors of a `[sensors]` table for a controller of sample time `sample_time` that takes
/// accelerometer samples only if `takes_accelerometer` (its estimator has one).
fn resolve_sensors(
    section: SensorsSection,
    sample_time: f64,
    takes_accelerometer: bool,
) -> Result<SensorModel, ScenarioError> {
    let d = SensorModel::rotorpy(section.seed);
    let density = |key: &str, value: Option<f64>, default: f64| {
        non_negative(&format!("sensors.{key}"), value.unwrap_or(default))
    };
    let inertial = |key: &str, i: Option<InertialSection>| -> Result<_, SchemaError> {
        i.map(|i| {
            Ok(Inertial {
                noise_density: non_negative(
                    &format!("sensors.{key}.noise_density"),
                    i.noise_density,
                )?,
                bias: finite_array(&format!("sensors.{key}.bias"), i.bias)?,
            })
        })
        .transpose()
    };
    let model = SensorModel {
        seed: section.seed,
        rate: section
            .rate
            .map(|r| positive("sensors.rate", r))
            .transpose()?,
        position: density(
            "position_noise_density",
            section.position_noise_density,
            d.position,
        )?,
        velocity: density(
            "velocity_noise_density",
            section.velocity_noise_density,
            d.velocity,
        )?,
        attitude: density(
            "attitude_noise_density",
            section.attitude_noise_density,
            d.attitude,
        )?,
        body_rate: density(
            "rate_noise_density",
            section.rate_noise_density,
            d.body_rate,
        )?,
        accelerometer: inertial("accelerometer", section.accelerometer)?,
        gyro: inertial("gyro", section.gyro)?,
    };
    if model.period(sample_time).is_none() {
        return Err(invalid(
            "sensors.rate",
            number(model.rate.unwrap_or(f64::NAN)),
            "1/(n controller.sample_time) for an integer n in 1..=1e6",
        )
        .into());
    }
    if model.accelerometer.is_some() && !takes_accelerometer {
        return Err(invalid(
            "sensors.accelerometer",
            "a table",
            "a controller whose estimator takes it (derivative_source = \"estimator\" with \
             controller.estimator.accelerometer_noise_density)",
        )
        .into());
    }
    Ok(model)
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "snake_case")]
enum IsiInput {
    /// The controller's command u.
    Command,
    /// The plant's input u + du.
    Applied,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct MetricsSection {
    skip: f64,
    isi_input: IsiInput,
}

impl Default for MetricsSection {
    fn default() -> Self {
        MetricsSection {
            skip: 10.0,
            isi_input: IsiInput::Command,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct DivergenceSection {
    max_position_error: f64,
    max_yaw_error: f64,
    max_tilt_deg: f64,
}

impl Default for DivergenceSection {
    fn default() -> Self {
        DivergenceSection {
            max_position_error: 20.0,
            max_yaw_error: 10.0,
            max_tilt_deg: 90.0,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Resolution and validation.
// ---------------------------------------------------------------------------------------------

/// Parses and validates a scenario from TOML text; `default_name` names it when the file does not.
pub fn parse(text: &str, default_name: &str) -> Result<Scenario, ScenarioError> {
    parse_with_overrides(text, default_name, &[])
}

/// Keys whose value is a string: only these take a bare word (`--set name=hover2`).
const STRING_KEYS: [&str; 12] = [
    "name",
    "description",
    "controller.design",
    "controller.model",
    "controller.feedforward",
    "controller.differentiator_input",
    "controller.linearization",
    "controller.position_law",
    "controller.derivative_source",
    "reference.kind",
    "initial_state.kind",
    "actuators.preset",
];

/// One `--set KEY=VALUE`: a dotted key and one TOML value.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    text: String,
    key: Vec<String>,
    value: toml::Value,
}

impl Override {
    /// Parses `KEY=VALUE`. VALUE is one TOML value (strings quoted); a bare word (letters,
    /// digits, `_`, `-`) is taken as a string only for a string-valued key. Newlines are refused.
    pub fn parse(assignment: &str) -> Result<Override, ScenarioError> {
        let bad = |why: &str| ScenarioError::OverrideSyntax {
            assignment: echo(assignment),
            why: why.to_string(),
        };
        if assignment.contains(['\n', '\r']) {
            return Err(bad("a line break is not allowed in KEY=VALUE"));
        }
        let (key, raw) = assignment
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE, e.g. controller.time_scales=[2,2,2,2]"))?;
        let key: Vec<String> = key
            .trim()
            .split('.')
            .map(|p| p.trim().to_string())
            .collect();
        let plain = |t: &str| {
            !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        if !key.iter().all(|p| plain(p)) {
            return Err(bad(
                "KEY is dotted words of letters, digits, `_` and `-`, e.g. plant.mass_factor",
            ));
        }
        let raw = raw.trim();
        let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
            Ok(t) if t.len() == 1 => t.get("v").cloned(),
            _ => None,
        };
        let value = match value {
            Some(v) => v,
            None if STRING_KEYS.contains(&key.join(".").as_str()) && plain(raw) => {
                toml::Value::String(raw.to_string())
            }
            None => {
                return Err(bad(&format!(
                    "VALUE `{}` is not one TOML value (quote strings, e.g. name='\"hover\"'; \
                     arrays as [1.0, 2.0])",
                    echo(raw)
                )))
            }
        };
        Ok(Override {
            text: assignment.to_string(),
            key,
            value,
        })
    }

    /// The assignment as given.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Sets the key in `doc`, creating tables as needed.
    fn apply(&self, doc: &mut toml::Table) -> Result<(), ScenarioError> {
        let (last, tables) = self
            .key
            .split_last()
            .ok_or_else(|| invalid("--set", "", "KEY=VALUE"))?;
        let mut table = doc;
        for (depth, part) in tables.iter().enumerate() {
            let entry = table
                .entry(part.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = entry.as_table_mut().ok_or_else(|| {
                invalid(
                    &self.key[..=depth].join("."),
                    "a value",
                    "a table (it has keys below it)",
                )
            })?;
        }
        table.insert(last.clone(), self.value.clone());
        Ok(())
    }
}

/// Resolves the file with the first `overrides` applied.
fn resolve_with(
    doc: &toml::Table,
    overrides: &[Override],
    default_name: &str,
) -> Result<Scenario, ScenarioError> {
    let mut doc = doc.clone();
    for o in overrides {
        o.apply(&mut doc)?;
    }
    let file: ScenarioFile = from_table(doc).map_err(parse_error)?;
    resolve(file, default_name)
}

/// [`parse`] with command-line overrides `KEY=VALUE` applied on top of the file (same schema and
/// validation as the file itself). An error that appears with an override names it: the blamed
/// override is the one after the longest prefix of overrides with which the scenario is valid.
pub fn parse_with_overrides(
    text: &str,
    default_name: &str,
    overrides: &[String],
) -> Result<Scenario, ScenarioError> {
    let overrides = overrides
        .iter()
        .map(|o| Override::parse(o))
        .collect::<Result<Vec<_>, _>>()?;
    if overrides.is_empty() {
        // Straight from the text: parse errors keep their line and column.
        let file: ScenarioFile = from_document(text).map_err(parse_error)?;
        return resolve(file, default_name);
    }
    let doc: toml::Table = toml::from_str(text).map_err(parse_error)?;
    let error = match resolve_with(&doc, &overrides, default_name) {
        Ok(s) => return Ok(s),
        Err(e) => e,
    };
    // Only on failure: find which override made the scenario invalid.
    let valid_prefix = (0..overrides.len())
        .rev()
        .find(|&n| resolve_with(&doc, &overrides[..n], default_name).is_ok());
    Err(match valid_prefix {
        Some(n) => ScenarioError::Override {
            index: n,
            assignment: echo(overrides[n].text()),
            source: Box::new(
                resolve_with(&doc, &overrides[..=n], default_name)
                    .err()
                    .unwrap_or(error),
            ),
        },
        // Invalid without any override: the file's own error (with its line).
        None => match from_document::<ScenarioFile>(text) {
            Err(e) => parse_error(e),
            Ok(file) => resolve(file, default_name).err().unwrap_or(error),
        },
    })
}

/// Reads a regular text file of at most [`MAX_FILE_BYTES`]: a FIFO, a device or a directory is
/// refused before it is opened ([`crate::files`]), a file growing past the bound while read is
/// cut off and refused.
pub fn read_text_file(path: &Path) -> Result<String, ScenarioError> {
    let read_err = |e: std::io::Error| ScenarioError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let file = files::open_to_read(path, Links::Follow).map_err(read_err)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_err)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ScenarioError::TooLarge {
            path: path.to_path_buf(),
            limit: MAX_FILE_BYTES,
        });
    }
    String::from_utf8(bytes).map_err(|e| ScenarioError::Read {
        path: path.to_path_buf(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}

/// Reads, parses and validates a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    load_with_overrides(path, &[])
}

/// [`load`] with `KEY=VALUE` overrides (see [`parse_with_overrides`]). Without a `name` key the
/// file stem names the scenario (and must be a valid [`ScenarioName`]).
pub fn load_with_overrides(path: &Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let text = read_text_file(path)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse_with_overrides(&text, &stem, overrides).map_err(|e| match e {
        ScenarioError::Parse(msg) => ScenarioError::Parse(format!("{}: {msg}", path.display())),
        other => other,
    })
}

/// Refuses two scenarios with one name (compared without regard to case, as file systems may).
pub fn check_unique_names(scenarios: &[Scenario]) -> Result<(), ScenarioError> {
    for (i, a) in scenarios.iter().enumerate() {
        if let Some(b) = scenarios[..i]
            .iter()
            .find(|b| b.name.as_str().eq_ignore_ascii_case(a.name.as_str()))
        {
            return Err(ScenarioError::DuplicateName(b.name.to_string()));
        }
    }
    Ok(())
}

fn finite1(key: &str, v: f64) -> Result<f64, SchemaError> {
    finite_array(key, [v]).map(|[x]| x)
}

fn resolve_helix(
    section: Option<HelixSection>,
    altitude: f64,
    yaw: f64,
) -> Result<Helix, ScenarioError> {
    let s = section.unwrap_or_default();
    let p = Helix::PAPER;
    let angular_rate = finite1(
        "reference.helix.angular_rate",
        s.angular_rate.unwrap_or(p.angular_rate),
    )?;
    Ok(Helix {
        start_time: non_negative(
            "reference.helix.start_time",
            s.start_time.unwrap_or(p.start_time),
        )?,
        center: finite_array("reference.helix.center", s.center.unwrap_or(p.center))?,
        radius: non_negative("reference.helix.radius", s.radius.unwrap_or(p.radius))?,
        angular_rate,
        climb_rate: finite1(
            "reference.helix.climb_rate",
            s.climb_rate.unwrap_or(p.climb_rate),
        )?,
        altitude: finite1("reference.helix.altitude", s.altitude.unwrap_or(altitude))?,
        yaw: finite1("reference.helix.yaw", s.yaw.unwrap_or(yaw))?,
        yaw_rate: finite1(
            "reference.helix.yaw_rate",
            s.yaw_rate.unwrap_or(angular_rate),
        )?,
    })
}

fn resolve_reference(section: Option<ReferenceSection>) -> Result<Reference, ScenarioError> {
    let Some(section) = section else {
        return Ok(Reference::PAPER);
    };
    let paper = StepHelix::PAPER;
    let ReferenceSection {
        kind,
        start,
        step_time,
        target,
        yaw,
        helix,
        position,
        blend_start,
        start_time,
        duration,
    } = section;
    let reads: &[&str] = match kind {
        ReferenceKind::StepHelix => &["start", "step_time", "target", "yaw", "helix"],
        ReferenceKind::Hover => &["position", "yaw"],
        ReferenceKind::SmoothHelix => &["start", "yaw", "blend_start", "helix"],
        ReferenceKind::SmoothStep => &["start", "target", "start_time", "duration", "yaw"],
    };
    given_keys_of(
        "reference",
        kind.name(),
        &[
            ("start", start.is_some()),
            ("step_time", step_time.is_some()),
            ("target", target.is_some()),
            ("yaw", yaw.is_some()),
            ("helix", helix.is_some()),
            ("position", position.is_some()),
            ("blend_start", blend_start.is_some()),
            ("start_time", start_time.is_some()),
            ("duration", duration.is_some()),
        ],
        reads,
    )?;
    Ok(match kind {
        ReferenceKind::StepHelix => {
            let target = finite_array("reference.target", target.unwrap_or(paper.target))?;
            let yaw = finite1("reference.yaw", yaw.unwrap_or(paper.yaw))?;
            let step_time =
                non_negative("reference.step_time", step_time.unwrap_or(paper.step_time))?;
            let helix = resolve_helix(helix, target[2], yaw)?;
            if helix.start_time < step_time {
                return Err(invalid(
                    "reference.helix.start_time",
                    number(helix.start_time),
                    "a time >= reference.step_time",
                )
                .into());
            }
            Reference::StepHelix(StepHelix {
                start: finite_array("reference.start", start.unwrap_or(paper.start))?,
                step_time,
                target,
                yaw,
                helix,
            })
        }
        ReferenceKind::Hover => Reference::Hover(Hover {
            position: finite_array(
                "reference.position",
                required("reference", kind.name(), "position", position)?,
            )?,
            yaw: finite1("reference.yaw", yaw.unwrap_or(0.0))?,
        }),
        ReferenceKind::SmoothHelix => {
            let yaw = finite1("reference.yaw", yaw.unwrap_or(paper.yaw))?;
            let start = finite_array("reference.start", start.unwrap_or(paper.start))?;
            let blend_start = non_negative(
                "reference.blend_start",
                blend_start.unwrap_or(paper.step_time),
            )?;
            let helix = resolve_helix(helix, paper.target[2], yaw)?;
            if helix.start_time <= blend_start {
                return Err(invalid(
                    "reference.helix.start_time",
                    number(helix.start_time),
                    "a time > reference.blend_start (the blend needs a positive duration)",
                )
                .into());
            }
            Reference::SmoothHelix(SmoothHelix::new(start, yaw, blend_start, helix))
        }
        ReferenceKind::SmoothStep => Reference::SmoothStep(SmoothStep::new(
            finite_array("reference.start", start.unwrap_or([0.0; 3]))?,
            finite_array(
                "reference.target",
                required("reference", kind.name(), "target", target)?,
            )?,
            non_negative("reference.start_time", start_time.unwrap_or(0.0))?,
            positive(
                "reference.duration",
                required("reference", kind.name(), "duration", duration)?,
            )?,
            finite1("reference.yaw", yaw.unwrap_or(0.0))?,
        )),
    })
}

fn checked_disturbance(d: SinusoidalDisturbance) -> Result<SinusoidalDisturbance, ScenarioError> {
    non_negative("disturbance.force_amplitude", d.force_amplitude)?;
    non_negative("disturbance.moment_amplitude", d.moment_amplitude)?;
    non_negative("disturbance.frequency_hz", d.frequency_hz)?;
    finite_array("disturbance.force_phases", d.force_phases)?;
    finite_array("disturbance.moment_phases", d.moment_phases)?;
    Ok(d)
}

fn resolve_name(name: Option<String>, default_name: &str) -> Result<ScenarioName, ScenarioError> {
    let (origin, text) = match name {
        Some(n) => ("`name`", n),
        None => ("file stem (set `name`)", default_name.to_string()),
    };
    ScenarioName::new(&text).map_err(|source| ScenarioError::Name {
        origin: origin.to_string(),
        value: echo(&text),
        source,
    })
}

fn resolve(file: ScenarioFile, default_name: &str) -> Result<Scenario, ScenarioError> {
    let name = resolve_name(file.name, default_name)?;
    let sim = file.simulation;
    let end_time = positive("simulation.end_time", sim.end_time)?;
    let output_rate = positive("simulation.output_rate", sim.output_rate)?;
    // The vehicle's m, g, I (with the design rule) or `[nominal]`'s: one of the two.
    let given =
        match (file.nominal, &file.vehicle) {
            (Some(_), Some(_)) => return Err(invalid(
                "nominal",
                "a table",
                "no [nominal] table with a [vehicle] (its mass, gravity and inertia are the model)",
            )
            .into()),
            (Some(p), None) => checked_params(
                "nominal",
                Params {
                    mass: p.mass,
                    gravity: p.gravity,
                    inertia: p.inertia,
                },
            )?,
            (None, Some(v)) => {
                v.validate().map_err(SchemaError::from)?;
                v.params()
            }
            (None, None) => Params::PAPER,
        };
    let mass_factor = positive("plant.mass_factor", file.plant.mass_factor)?;
    let inertia_factor = positive("plant.inertia_factor", file.plant.inertia_factor)?;
    let plant_terms = PlantTerms {
        rotor_drag: non_negative_array("plant.rotor_drag", file.plant.rotor_drag)?,
        motor_time_constant: non_negative(
            "plant.motor_time_constant",
            file.plant.motor_time_constant,
        )?,
    };
    let erroneous = Params {
        mass: given.mass * mass_factor,
        gravity: given.gravity,
        inertia: given.inertia.map(|i| i * inertia_factor),
    };
    let (nominal, plant) = match file.plant.error_on {
        ErrorOn::Plant => (given, erroneous),
        ErrorOn::Controller => (erroneous, given),
    };
    let allocation = file.actuators.map(resolve_actuators).transpose()?;
    let controller_scalar = file.controller.scalar.unwrap_or_default();
    let controller_inputs = sim.controller_inputs.unwrap_or(controller_scalar);
    if (controller_scalar, controller_inputs) == (ScalarName::F32, ScalarName::F64) {
        return Err(invalid(
            "simulation.controller_inputs",
            "\"f64\"",
            "\"f32\" with controller.scalar = \"f32\" (its inputs are f32)",
        )
        .into());
    }
    let preflight = file.controller.preflight.unwrap_or(true);
    let controller = schema::resolve(file.controller, file.vehicle.as_ref(), nominal, allocation)?;
    let reference = resolve_reference(file.reference)?;
    let initial_state = match file.initial_state {
        None => InitialState::OnReference,
        Some(InitialStateSection { kind, state }) => {
            let name = match kind {
                InitialKind::OnReference => "on_reference",
                InitialKind::Explicit => "explicit",
            };
            let reads: &[&str] = match kind {
                InitialKind::OnReference => &[],
                InitialKind::Explicit => &["state"],
            };
            given_keys_of("initial_state", name, &[("state", state.is_some())], reads)?;
            match kind {
                InitialKind::OnReference => InitialState::OnReference,
                InitialKind::Explicit => InitialState::Explicit(finite_array(
                    "initial_state.state",
                    required("initial_state", name, "state", state)?,
                )?),
            }
        }
    };
    let disturbance_reading =
        file.disturbance
            .as_ref()
            .map_or(DisturbanceReading::AS_PRINTED, |d| DisturbanceReading {
                frame: match d.frame {
                    FrameName::World => DisturbanceFrame::World,
                    FrameName::Body => DisturbanceFrame::Body,
                },
                moment_scale: match d.moment_kind {
                    MomentKind::Torque => [1.0; 3],
                    MomentKind::AngularAcceleration => plant.inertia,
                },
            });
    let disturbance = file
        .disturbance
        .map(|d| {
            checked_disturbance(SinusoidalDisturbance {
                force_amplitude: d.force_amplitude,
                moment_amplitude: d.moment_amplitude,
                frequency_hz: d.frequency_hz,
                force_phases: d.force_phases,
                moment_phases: d.moment_phases,
            })
        })
        .transpose()?;
    let noise = file
        .noise
        .map(|n| -> Result<_, ScenarioError> {
            let pos = non_negative("noise.position", n.position)?;
            let att = non_negative("noise.attitude", n.attitude)?;
            let vel = non_negative("noise.velocity", n.velocity)?;
            let rate = non_negative("noise.body_rate", n.body_rate)?;
            Ok(MeasurementNoise {
                std_dev: [
                    pos, pos, pos, att, att, att, vel, vel, vel, rate, rate, rate,
                ],
                seed: n.seed,
            })
        })
        .transpose()?;
    if noise.is_some() && file.sensors.is_some() {
        return Err(invalid(
            "sensors",
            "a table",
            "no [sensors] table with [noise] (one measurement model)",
        )
        .into());
    }
    let takes_accelerometer = matches!(
        controller.derivative_source,
        DerivativeSource::Estimator(e) if e.sensors.accelerometer.is_some()
    );
    let sensors = file
        .sensors
        .map(|s| resolve_sensors(s, controller.sample_time, takes_accelerometer))
        .transpose()?;
    let metrics_start = non_negative("metrics.skip", file.metrics.skip)?;
    if metrics_start >= end_time {
        return Err(invalid(
            "metrics.skip",
            number(metrics_start),
            "a time < simulation.end_time",
        )
        .into());
    }
    let d = file.divergence;
    let max_tilt_deg = positive("divergence.max_tilt_deg", d.max_tilt_deg)?;
    if max_tilt_deg > 90.0 {
        return Err(invalid(
            "divergence.max_tilt_deg",
            number(max_tilt_deg),
            "at most 90 (the flat maps' domain is |φ|, |θ| < 90°)",
        )
        .into());
    }
    let scenario = Scenario {
        name,
        description: file.description,
        end_time,
        substeps: sim.substeps,
        output_rate,
        controller,
        controller_scalar,
        controller_inputs,
        plant,
        plant_terms,
        reference,
        initial_state,
        disturbance,
        disturbance_reading,
        noise,
        sensors,
        metrics_start,
        isi_of_applied_input: file.metrics.isi_input == IsiInput::Applied,
        divergence: DivergenceLimits {
            max_position_error: positive("divergence.max_position_error", d.max_position_error)?,
            max_yaw_error: positive("divergence.max_yaw_error", d.max_yaw_error)?,
            max_tilt: max_tilt_deg.to_radians(),
        },
    };
    scenario.check_timing()?;
    if preflight {
        scenario.check_reference()?;
    }
    Ok(scenario)
}

/// The paper's six scenarios, in the order of Tables II–III then Fig. 6, from the files in
/// `scenarios/` (compiled in, so `quadsim paper` and `quadsim run scenarios/….toml` use the same
/// definitions).
pub const PAPER_SCENARIOS: [(&str, &str); 6] = [
    (
        "fb_nominal",
        include_str!("../../scenarios/fb_nominal.toml"),
    ),
    (
        "ff_nominal",
        include_str!("../../scenarios/ff_nominal.toml"),
    ),
    (
        "fb_perturbed",
        include_str!("../../scenarios/fb_perturbed.toml"),
    ),
    (
        "ff_perturbed",
        include_str!("../../scenarios/ff_perturbed.toml"),
    ),
    (
        "fb_saturated",
        include_str!("../../scenarios/fb_saturated.toml"),
    ),
    (
        "ff_saturated",
        include_str!("../../scenarios/ff_saturated.toml"),
    ),
];

/// The paper's scenarios, parsed, with `KEY=VALUE` overrides applied to each; their names must
/// stay distinct.
pub fn paper_scenarios(overrides: &[String]) -> Result<Vec<Scenario>, ScenarioError> {
    let scenarios = PAPER_SCENARIOS
        .iter()
        .map(|(name, text)| parse_with_overrides(text, name, overrides))
        .collect::<Result<Vec<_>, _>>()?;
    check_unique_names(&scenarios)?;
    Ok(scenarios)
}
