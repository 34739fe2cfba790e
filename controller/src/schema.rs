//! The configuration schema (feature `schema`): the `[controller]` table of a scenario file, of a
//! Python dict (`quadflat.Controller(config)`, `HosmController(quad_params, **options)`) — one
//! set of keys, defaults, ranges and error texts — and its resolution to a validated
//! [`ControllerConfig`]. The `[vehicle]` table is [`Vehicle`] itself.
//!
//! A table is *explicit* (each key or the paper's value, [`ControllerConfig::paper`]) or, with
//! `design = "authority"`, the design rule's ([`crate::design()`]) from a [`Vehicle`]: its unset
//! keys take [`DesignRule::DEFAULT`], and the keys the rule sets (`gains`, `time_scales`,
//! `differentiator_lipschitz`, `rotor_drag`, `motor_lag`, `thrust_range`, `reference_bounds`)
//! are refused. [`ControllerTable::explicit`] writes any
//! configuration these keys can express back as an explicit table (what `quadflat.design` shows).
//!
//! Formats are the caller's: quadsim and Python deserialize a table with serde (TOML), so an
//! unknown key or a mistyped value is serde's error, naming the key; [`resolve`] checks the
//! values and names the offending key as `controller.<key>`.
extern crate alloc;

use alloc::format;
use alloc::string::{String, ToString};
use core::fmt;
use serde::{Deserialize, Serialize};

use crate::config::{
    AllocationConfig, ConfigError, ControllerConfig, DerivativeSource, DifferentiatorConfig,
    FeedforwardSource, Linearization, Params, PositionLaw, RotorDrag,
};
use crate::design::{design, DesignError, DesignRule};
use crate::estimator::{disturbance_density, AccelerometerConfig, EstimatorConfig, SensorNoise};
use crate::feasibility::ReferenceBounds;
use crate::lag::MotorLag;
use crate::vehicle::{Vehicle, VehicleError};

/// `derivative_source`: the kind only; the differentiator's settings are keys of their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeSourceName {
    /// [`DerivativeSource::Model`].
    Model,
    /// [`DerivativeSource::Differentiator`].
    Differentiator,
    /// [`DerivativeSource::Estimator`], with the keys of `[controller.estimator]`
    /// ([`EstimatorTable`]).
    Estimator,
}

/// `differentiator_input`: what the differentiators are told of x⁗, ψ̈.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DifferentiatorInput {
    /// Nothing: Levant's differentiator, `|x⁗| ≤ L`.
    None,
    /// The law's v as the known x⁗, ψ̈ ([`DifferentiatorConfig::model_input`]): L bounds
    /// `|x⁗ − v|`.
    Model,
}

impl DifferentiatorInput {
    /// Its name in files (equal to the serde name).
    pub const fn name(self) -> &'static str {
        match self {
            DifferentiatorInput::None => "none",
            DifferentiatorInput::Model => "model",
        }
    }
}

/// `design`: where the gains, time scales and Lipschitz constants come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignName {
    /// [`crate::design()`] from the vehicle description.
    Authority,
}

/// `model` of the design rule: the controller's model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    /// Model (1), the paper's maps.
    RigidBody,
    /// Model (1) with the vehicle's rotor drag at hover ([`Vehicle::rotor_drag`]), the `drag_*`
    /// maps.
    RotorDrag,
}

/// `scalar`: the floating-point type the controller computes in. Not part of
/// [`ControllerConfig`] — one configuration builds `Controller<f64>` or `Controller<f32>` — so
/// [`resolve`] does not read it: the caller does, and builds that controller (quadsim), or
/// refuses what it cannot build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScalarName {
    /// `Controller<f64>` (the default).
    #[default]
    F64,
    /// `Controller<f32>`, for a single-precision FPU: its inputs rounded to `f32` by the caller.
    F32,
}

impl ScalarName {
    /// Its name in files (equal to the serde name).
    pub const fn name(self) -> &'static str {
        match self {
            ScalarName::F64 => "f64",
            ScalarName::F32 => "f32",
        }
    }

    /// Whether it is the default, `f64`.
    pub fn is_f64(&self) -> bool {
        *self == ScalarName::F64
    }
}

/// The `[controller]` table. Every key is optional (module doc for the defaults); unknown keys
/// are refused. The order of the fields is the order [`ControllerTable::explicit`] writes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerTable {
    /// Fig. 2 or Fig. 3 (paper and rule: `"feedback"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linearization: Option<Linearization>,
    /// Ts \[s\] (paper: 1e-4, rule: 1e-3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_time: Option<f64>,
    /// Law of x, y, z (paper: `"nested"`, rule: `"quasi_continuous"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_law: Option<PositionLaw>,
    /// γ1..γ4, explicit tables only (paper: 800, 800, 800, 400).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gains: Option<[f64; 4]>,
    /// λ per channel, explicit tables only (paper: 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_scales: Option<[f64; 4]>,
    /// Sliding-variable derivatives (paper: `"model"`, rule: `"differentiator"`; `"estimator"`
    /// with `[controller.estimator]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derivative_source: Option<DerivativeSourceName>,
    /// L per channel, explicit tables with differentiators only
    /// ([`DifferentiatorConfig::PAPER`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub differentiator_lipschitz: Option<[f64; 4]>,
    /// With differentiators only (default `"none"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub differentiator_input: Option<DifferentiatorInput>,
    /// `[controller.estimator]`, with `derivative_source = "estimator"` only (every key
    /// optional: [`EstimatorTable`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimator: Option<EstimatorTable>,
    /// With model-based derivatives only: the disturbance observer's bandwidth \[rad/s\]
    /// ([`ControllerConfig::disturbance_bandwidth`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disturbance_bandwidth: Option<f64>,
    /// v* of Eq. (10) (paper: `"reference"`, rule: `"reference_rate"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedforward: Option<FeedforwardSource>,
    /// The controller's model's linear rotor drag `[d_xy, d_z]` \[1/s\], explicit tables only
    /// ([`ControllerConfig::nominal_drag`]; absent: model (1)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor_drag: Option<[f64; 2]>,
    /// `[τ, τ_c]` \[s\]: the actuators' lag and the time constant its compensation gives them
    /// ([`ControllerConfig::motor_lag`], [`crate::lag`]), explicit tables only (the rule sets it;
    /// absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_lag: Option<[f64; 2]>,
    /// `[min, max]` \[N\]: the collective thrust the extension ξ stays within
    /// ([`ControllerConfig::thrust_range`]), explicit tables only (absent: unbounded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust_range: Option<[f64; 2]>,
    /// The reference's bounds checked every sample ([`ControllerConfig::reference_bounds`]),
    /// explicit tables only (absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_bounds: Option<ReferenceBoundsTable>,
    /// `"authority"`: the design rule from the vehicle description.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignName>,
    /// Rule only: the controller's model (default `"rigid_body"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelName>,
    /// Rule only: [`DesignRule::authority_fraction`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub authority_fraction: Option<f64>,
    /// Rule only: [`DesignRule::yaw_authority_fraction`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_authority_fraction: Option<f64>,
    /// Rule only: [`DesignRule::lag_accuracy`] \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lag_accuracy: Option<f64>,
    /// Rule only: [`DesignRule::yaw_lag_accuracy`] \[rad\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_lag_accuracy: Option<f64>,
    /// Rule only: [`DesignRule::normalized_gain`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normalized_gain: Option<f64>,
    /// Rule only: [`DesignRule::snap_bound`] \[m/s⁴\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snap_bound: Option<f64>,
    /// Rule only, with `differentiator_input = "model"`: [`DesignRule::unmodelled_snap`]
    /// \[m/s⁴\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unmodelled_snap: Option<f64>,
    /// Rule only: [`DesignRule::lag_compensation`] (default false).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lag_compensation: Option<bool>,
    /// The controller's scalar (default `"f64"`; [`ScalarName`]: read by the caller, not by
    /// [`resolve`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scalar: Option<ScalarName>,
    /// Whether the reference is checked whole before flying
    /// ([`crate::feasibility::check_sampled_reference`]; default true): `false` flies a
    /// reference the check refuses, to see what it would do. Read by the caller that has the
    /// whole reference (quadsim), not by [`resolve`]; a caller without one refuses it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preflight: Option<bool>,
}

/// `[controller.reference_bounds]`: [`ReferenceBounds`] key for key.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceBoundsTable {
    /// [`ReferenceBounds::snap`] \[m/s⁴\].
    pub snap: f64,
    /// [`ReferenceBounds::rotor_thrust`] \[N\] (absent: no thrust and torque bounds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_thrust: Option<[f64; 2]>,
    /// [`ReferenceBounds::torque_arm`] \[m\] (default 1).
    #[serde(default = "unit_arm")]
    pub torque_arm: [f64; 3],
    /// [`ReferenceBounds::torque_reserve`] \[N m\] (default 0).
    #[serde(default)]
    pub torque_reserve: [f64; 3],
    /// [`ReferenceBounds::lag_delay`] \[s\] (default 0: no lag bound).
    #[serde(default)]
    pub lag_delay: f64,
}

fn unit_arm() -> [f64; 3] {
    [1.0; 3]
}

impl From<ReferenceBounds> for ReferenceBoundsTable {
    fn from(b: ReferenceBounds) -> Self {
        ReferenceBoundsTable {
            snap: b.snap,
            rotor_thrust: b.rotor_thrust,
            torque_arm: b.torque_arm,
            torque_reserve: b.torque_reserve,
            lag_delay: b.lag_delay,
        }
    }
}

impl From<ReferenceBoundsTable> for ReferenceBounds {
    fn from(b: ReferenceBoundsTable) -> Self {
        ReferenceBounds {
            snap: b.snap,
            rotor_thrust: b.rotor_thrust,
            torque_arm: b.torque_arm,
            torque_reserve: b.torque_reserve,
            lag_delay: b.lag_delay,
        }
    }
}

/// `[controller.estimator]`: what the estimator ([`crate::estimator`]) assumes of the sensors,
/// and its disturbance model. Every key is optional; the defaults are RotorPy's `Environment`
/// motion capture sampled every controller sample ([`SensorNoise::ROTORPY`]), no accelerometer,
/// q derived from `disturbance_snap` (E10), no motor lag in an explicit table and the vehicle's
/// (the larger of its spin-up and spin-down constants) with `design = "authority"`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorTable {
    /// [`SensorNoise::position_noise_density`] \[m/√Hz\] (default 5e-4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_noise_density: Option<f64>,
    /// [`SensorNoise::velocity_noise_density`] \[m/s/√Hz\] (default 1e-3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_noise_density: Option<f64>,
    /// [`SensorNoise::attitude_noise_density`] \[rad/√Hz\] (default 5e-4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attitude_noise_density: Option<f64>,
    /// [`SensorNoise::measurement_rate`] \[Hz\] (default: every controller sample).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measurement_rate: Option<f64>,
    /// [`AccelerometerConfig::noise_density`] \[m/s²/√Hz\]; absent: no accelerometer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accelerometer_noise_density: Option<f64>,
    /// [`AccelerometerConfig::rate`] \[Hz\], with an accelerometer only (default: every sample).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accelerometer_rate: Option<f64>,
    /// U \[m/s⁴\], the bound of the disturbance's |d̈| from which q is derived (E10,
    /// [`disturbance_density`]); default [`DesignRule::DEFAULT`]'s `unmodelled_snap`, 20. Not with
    /// `disturbance_density`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disturbance_snap: Option<f64>,
    /// q \[(m/s⁴)²/Hz\] itself ([`EstimatorConfig::disturbance_density`]), instead of
    /// `disturbance_snap`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disturbance_density: Option<f64>,
    /// [`EstimatorConfig::motor_time_constant`] \[s\] (default: 0, or the vehicle's with the rule).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_time_constant: Option<f64>,
    /// [`EstimatorConfig::initial_disturbance`] \[m/s²\] (default: the model's gravity g).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_disturbance: Option<f64>,
}

impl EstimatorTable {
    /// The estimator of this table for sample time `sample_time`, gravity `gravity` (of the
    /// controller's model) and the motors' lag `motor_time_constant` where the key is unset.
    pub fn resolve(
        &self,
        sample_time: f64,
        gravity: f64,
        motor_time_constant: f64,
    ) -> Result<EstimatorConfig, SchemaError> {
        let key = |name: &str| format!("controller.estimator.{name}");
        let r = SensorNoise::ROTORPY;
        let rate = |name: &str, v: Option<f64>| v.map(|v| positive(&key(name), v)).transpose();
        let accelerometer = match (self.accelerometer_noise_density, self.accelerometer_rate) {
            (None, Some(v)) => {
                return Err(invalid(
                    &key("accelerometer_rate"),
                    number(v),
                    "no value without controller.estimator.accelerometer_noise_density",
                ))
            }
            (None, None) => None,
            (Some(n), rate_hz) => Some(AccelerometerConfig {
                noise_density: positive(&key("accelerometer_noise_density"), n)?,
                rate: rate("accelerometer_rate", rate_hz)?,
            }),
        };
        let sensors = SensorNoise {
            position_noise_density: positive(
                &key("position_noise_density"),
                self.position_noise_density
                    .unwrap_or(r.position_noise_density),
            )?,
            velocity_noise_density: Some(positive(
                &key("velocity_noise_density"),
                self.velocity_noise_density
                    .or(r.velocity_noise_density)
                    .unwrap_or(f64::NAN),
            )?),
            attitude_noise_density: positive(
                &key("attitude_noise_density"),
                self.attitude_noise_density
                    .unwrap_or(r.attitude_noise_density),
            )?,
            measurement_rate: rate("measurement_rate", self.measurement_rate)?,
            accelerometer,
        };
        let motor_time_constant = non_negative(
            &key("motor_time_constant"),
            self.motor_time_constant.unwrap_or(motor_time_constant),
        )?;
        let initial_disturbance = non_negative(
            &key("initial_disturbance"),
            self.initial_disturbance.unwrap_or(gravity),
        )?;
        let probe = EstimatorConfig {
            sensors,
            disturbance_density: 1.0,
            motor_time_constant,
            initial_disturbance,
        };
        // The sensors' rates against the sample time, before (E10) runs on them.
        probe.validate(sample_time)?;
        let disturbance_density = match (self.disturbance_density, self.disturbance_snap) {
            (Some(_), Some(u)) => {
                return Err(invalid(
                    &key("disturbance_snap"),
                    number(u),
                    "no value with controller.estimator.disturbance_density",
                ))
            }
            (Some(q), None) => positive(&key("disturbance_density"), q)?,
            (None, snap) => {
                let u = positive(
                    &key("disturbance_snap"),
                    snap.unwrap_or(DesignRule::DEFAULT.unmodelled_snap),
                )?;
                disturbance_density(&sensors, u, sample_time, gravity).ok_or_else(|| {
                    invalid(
                        &key("disturbance_snap"),
                        number(u),
                        "a bound for which (E10) has a finite optimum",
                    )
                })?
            }
        };
        Ok(EstimatorConfig {
            disturbance_density,
            ..probe
        })
    }

    /// The table that resolves to `e` (every key written; `None` if the keys cannot express it:
    /// no velocity measurement).
    pub fn explicit(e: &EstimatorConfig) -> Option<EstimatorTable> {
        let s = &e.sensors;
        Some(EstimatorTable {
            position_noise_density: Some(s.position_noise_density),
            velocity_noise_density: Some(s.velocity_noise_density?),
            attitude_noise_density: Some(s.attitude_noise_density),
            measurement_rate: s.measurement_rate,
            accelerometer_noise_density: s.accelerometer.map(|a| a.noise_density),
            accelerometer_rate: s.accelerometer.and_then(|a| a.rate),
            disturbance_snap: None,
            disturbance_density: Some(e.disturbance_density),
            motor_time_constant: Some(e.motor_time_constant),
            initial_disturbance: Some(e.initial_disturbance),
        })
    }
}

/// A `[controller]` or `[vehicle]` table that does not resolve.
#[derive(Clone, Debug, PartialEq)]
pub enum SchemaError {
    /// A value outside its admissible set, or a key the table's other keys exclude.
    Invalid {
        /// Dotted key, e.g. `controller.sample_time`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The controller rejected the configuration.
    Controller(ConfigError),
    /// The design rule rejected its inputs.
    Design(DesignError),
    /// The vehicle description is invalid.
    Vehicle(VehicleError),
}

impl fmt::Display for SchemaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SchemaError::Invalid {
                key,
                value,
                expected,
            } => write!(f, "invalid `{key}` = {value}: expected {expected}"),
            SchemaError::Controller(e) => write!(f, "{e}"),
            SchemaError::Design(e) => write!(
                f,
                "invalid [vehicle] for controller.design = \"authority\": {e}"
            ),
            SchemaError::Vehicle(e) => write!(f, "invalid [vehicle]: {e}"),
        }
    }
}

impl core::error::Error for SchemaError {}

impl From<ConfigError> for SchemaError {
    fn from(e: ConfigError) -> Self {
        SchemaError::Controller(e)
    }
}

impl From<DesignError> for SchemaError {
    fn from(e: DesignError) -> Self {
        SchemaError::Design(e)
    }
}

impl From<VehicleError> for SchemaError {
    fn from(e: VehicleError) -> Self {
        SchemaError::Vehicle(e)
    }
}

/// A number as errors print it: the shortest text that reads back to it, in exponent form when
/// it would be long (1e300, not 301 digits).
pub fn number(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e16 || v.abs() < 1e-5) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// [`SchemaError::Invalid`].
pub fn invalid(key: &str, value: impl fmt::Display, expected: &str) -> SchemaError {
    SchemaError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

/// `v` if finite and > 0.
pub fn positive(key: &str, v: f64) -> Result<f64, SchemaError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, number(v), "a finite number > 0"))
    }
}

/// `v` if finite and ≥ 0.
pub fn non_negative(key: &str, v: f64) -> Result<f64, SchemaError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, number(v), "a finite number >= 0"))
    }
}

/// `v` if every component is finite and > 0 (the error names the component, `key[i]`).
pub fn positive_array<const N: usize>(key: &str, v: [f64; N]) -> Result<[f64; N], SchemaError> {
    for (i, x) in v.iter().enumerate() {
        positive(&format!("{key}[{i}]"), *x)?;
    }
    Ok(v)
}

/// `v` if every component is finite and ≥ 0.
pub fn non_negative_array<const N: usize>(key: &str, v: [f64; N]) -> Result<[f64; N], SchemaError> {
    if v.iter().all(|x| x.is_finite() && *x >= 0.0) {
        Ok(v)
    } else {
        Err(invalid(key, format!("{v:?}"), "finite numbers >= 0"))
    }
}

/// Model parameters with positive, finite values (`key`: e.g. "nominal" or "plant"; the error
/// names `key.mass`, `key.gravity`, `key.inertia[i]`).
pub fn checked_params(key: &str, p: Params) -> Result<Params, SchemaError> {
    for (i, v) in p.inertia.iter().enumerate() {
        positive(&format!("{key}.inertia[{i}]"), *v)?;
    }
    positive(&format!("{key}.mass"), p.mass)?;
    positive(&format!("{key}.gravity"), p.gravity)?;
    Ok(p)
}

/// `v` if every component is finite.
pub fn finite_array<const N: usize>(key: &str, v: [f64; N]) -> Result<[f64; N], SchemaError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(invalid(key, format!("{v:?}"), "finite numbers"))
    }
}

impl ControllerTable {
    /// The explicit table of `config` (no `design`: every key the rule would set written out),
    /// or `None` when these keys cannot express it (non-default guards, allocation, HOSM
    /// coefficients or differentiator orders): `resolve` of the result gives `config` back.
    pub fn explicit(config: &ControllerConfig) -> Option<ControllerTable> {
        let (derivative_source, differentiator_lipschitz, differentiator_input) =
            match config.derivative_source {
                DerivativeSource::Model => (DerivativeSourceName::Model, None, None),
                DerivativeSource::Differentiator(d) => (
                    DerivativeSourceName::Differentiator,
                    Some(d.lipschitz),
                    d.model_input.then_some(DifferentiatorInput::Model),
                ),
                DerivativeSource::Estimator(_) => (DerivativeSourceName::Estimator, None, None),
            };
        let estimator = match &config.derivative_source {
            DerivativeSource::Estimator(e) => Some(EstimatorTable::explicit(e)?),
            _ => None,
        };
        let table = ControllerTable {
            linearization: Some(config.linearization),
            sample_time: Some(config.sample_time),
            position_law: Some(config.hosm.position_law),
            gains: Some(config.hosm.gains),
            time_scales: Some(config.hosm.time_scales),
            derivative_source: Some(derivative_source),
            differentiator_lipschitz,
            differentiator_input,
            estimator,
            disturbance_bandwidth: config.disturbance_bandwidth,
            feedforward: Some(config.feedforward),
            rotor_drag: config.nominal_drag.map(|d| [d.horizontal, d.vertical]),
            motor_lag: config
                .motor_lag
                .map(|l| [l.time_constant, l.compensated_time_constant]),
            thrust_range: config.thrust_range,
            reference_bounds: config.reference_bounds.map(ReferenceBoundsTable::from),
            ..ControllerTable::default()
        };
        let back = resolve(table.clone(), None, config.nominal, config.allocation).ok()?;
        (back == *config).then_some(table)
    }

    /// `design = "authority"` with every key of the rule at its default ([`DesignRule::DEFAULT`];
    /// a key whose default is unset, `disturbance_bandwidth`, absent): what an empty table with
    /// `design = "authority"` means, key by key. (`unmodelled_snap` is given, though the
    /// default, `differentiator_input = "none"`, refuses it in a table: the defaults document
    /// the keys, they are not one table to resolve.)
    pub fn rule_defaults() -> ControllerTable {
        let d = DesignRule::DEFAULT;
        ControllerTable {
            linearization: Some(d.linearization),
            sample_time: Some(d.sample_time),
            position_law: Some(d.position_law),
            derivative_source: Some(if d.differentiator {
                DerivativeSourceName::Differentiator
            } else {
                DerivativeSourceName::Model
            }),
            differentiator_input: Some(if d.model_aided {
                DifferentiatorInput::Model
            } else {
                DifferentiatorInput::None
            }),
            disturbance_bandwidth: d.disturbance_bandwidth,
            feedforward: Some(d.feedforward),
            design: Some(DesignName::Authority),
            model: Some(ModelName::RigidBody),
            authority_fraction: Some(d.authority_fraction),
            yaw_authority_fraction: Some(d.yaw_authority_fraction),
            lag_accuracy: Some(d.lag_accuracy),
            yaw_lag_accuracy: Some(d.yaw_lag_accuracy),
            normalized_gain: Some(d.normalized_gain),
            snap_bound: Some(d.snap_bound),
            unmodelled_snap: Some(d.unmodelled_snap),
            lag_compensation: Some(d.lag_compensation),
            ..ControllerTable::default()
        }
    }

    /// The keys of the design rule given in this table (each refused without `design`).
    fn rule_keys(&self) -> [(&'static str, bool); 9] {
        [
            ("controller.model", self.model.is_some()),
            (
                "controller.authority_fraction",
                self.authority_fraction.is_some(),
            ),
            (
                "controller.yaw_authority_fraction",
                self.yaw_authority_fraction.is_some(),
            ),
            ("controller.lag_accuracy", self.lag_accuracy.is_some()),
            (
                "controller.yaw_lag_accuracy",
                self.yaw_lag_accuracy.is_some(),
            ),
            ("controller.normalized_gain", self.normalized_gain.is_some()),
            ("controller.snap_bound", self.snap_bound.is_some()),
            ("controller.unmodelled_snap", self.unmodelled_snap.is_some()),
            (
                "controller.lag_compensation",
                self.lag_compensation.is_some(),
            ),
        ]
    }

    /// The design rule this table asks for ([`DesignRule::DEFAULT`] where a key is unset).
    pub fn rule(&self) -> Result<DesignRule, SchemaError> {
        for (key, given) in [
            ("controller.gains", self.gains.is_some()),
            ("controller.time_scales", self.time_scales.is_some()),
            (
                "controller.differentiator_lipschitz",
                self.differentiator_lipschitz.is_some(),
            ),
            ("controller.rotor_drag", self.rotor_drag.is_some()),
            ("controller.motor_lag", self.motor_lag.is_some()),
            ("controller.thrust_range", self.thrust_range.is_some()),
            (
                "controller.reference_bounds",
                self.reference_bounds.is_some(),
            ),
        ] {
            if given {
                return Err(invalid(
                    key,
                    "a value",
                    "no value with controller.design = \"authority\" (the rule sets it)",
                ));
            }
        }
        let d = DesignRule::DEFAULT;
        let rule = DesignRule {
            sample_time: positive(
                "controller.sample_time",
                self.sample_time.unwrap_or(d.sample_time),
            )?,
            linearization: self.linearization.unwrap_or(d.linearization),
            position_law: self.position_law.unwrap_or(d.position_law),
            differentiator: self.derivative_source.map_or(d.differentiator, |s| {
                s == DerivativeSourceName::Differentiator
            }),
            feedforward: self.feedforward.unwrap_or(d.feedforward),
            model_aided: self
                .differentiator_input
                .map_or(d.model_aided, |i| i == DifferentiatorInput::Model),
            disturbance_bandwidth: self
                .disturbance_bandwidth
                .map(|w| positive("controller.disturbance_bandwidth", w))
                .transpose()?
                .or(d.disturbance_bandwidth),
            authority_fraction: self.authority_fraction.unwrap_or(d.authority_fraction),
            yaw_authority_fraction: self
                .yaw_authority_fraction
                .unwrap_or(d.yaw_authority_fraction),
            lag_accuracy: self.lag_accuracy.unwrap_or(d.lag_accuracy),
            yaw_lag_accuracy: self.yaw_lag_accuracy.unwrap_or(d.yaw_lag_accuracy),
            normalized_gain: self.normalized_gain.unwrap_or(d.normalized_gain),
            snap_bound: self.snap_bound.unwrap_or(d.snap_bound),
            unmodelled_snap: self.unmodelled_snap.unwrap_or(d.unmodelled_snap),
            lag_compensation: self.lag_compensation.unwrap_or(d.lag_compensation),
        };
        if self.differentiator_input.is_some() && !rule.differentiator {
            return Err(differentiator_input_without_differentiator(
                self.differentiator_input,
            ));
        }
        if self.unmodelled_snap.is_some() && !rule.model_aided {
            return Err(invalid(
                "controller.unmodelled_snap",
                number(rule.unmodelled_snap),
                "no value unless differentiator_input = \"model\"",
            ));
        }
        Ok(rule)
    }

    /// The explicit table's configuration on the controller's model `nominal` (each key or the
    /// paper's value; drag, allocation and validation are [`resolve`]'s).
    fn explicit_config(&self, nominal: Params) -> Result<ControllerConfig, SchemaError> {
        if let Some((key, _)) = self.rule_keys().into_iter().find(|(_, given)| *given) {
            return Err(invalid(
                key,
                "a value",
                "no value unless controller.design = \"authority\"",
            ));
        }
        let mut config =
            ControllerConfig::paper(self.linearization.unwrap_or(Linearization::Feedback));
        config.sample_time = positive(
            "controller.sample_time",
            self.sample_time.unwrap_or(config.sample_time),
        )?;
        config.nominal = nominal;
        config.disturbance_bandwidth = self
            .disturbance_bandwidth
            .map(|w| positive("controller.disturbance_bandwidth", w))
            .transpose()?;
        if let Some(law) = self.position_law {
            config.hosm.position_law = law;
        }
        if let Some(feedforward) = self.feedforward {
            config.feedforward = feedforward;
        }
        if let Some(gains) = self.gains {
            config.hosm.gains = positive_array("controller.gains", gains)?;
        }
        if let Some(scales) = self.time_scales {
            config.hosm.time_scales = positive_array("controller.time_scales", scales)?;
        }
        let source = self
            .derivative_source
            .unwrap_or(DerivativeSourceName::Model);
        config.derivative_source = match (source, self.differentiator_lipschitz) {
            (DerivativeSourceName::Model | DerivativeSourceName::Estimator, _)
                if self.differentiator_input.is_some() =>
            {
                return Err(differentiator_input_without_differentiator(
                    self.differentiator_input,
                ))
            }
            (DerivativeSourceName::Model, None) => DerivativeSource::Model,
            (DerivativeSourceName::Estimator, None) => {
                DerivativeSource::Estimator(self.estimator.clone().unwrap_or_default().resolve(
                    config.sample_time,
                    nominal.gravity,
                    0.0,
                )?)
            }
            (DerivativeSourceName::Model | DerivativeSourceName::Estimator, Some(l)) => {
                return Err(invalid(
                    "controller.differentiator_lipschitz",
                    format!("{l:?}"),
                    "no value unless derivative_source = \"differentiator\"",
                ))
            }
            (DerivativeSourceName::Differentiator, lipschitz) => {
                let mut d = DifferentiatorConfig::PAPER;
                d.model_input = self.differentiator_input == Some(DifferentiatorInput::Model);
                if let Some(l) = lipschitz {
                    d.lipschitz = positive_array("controller.differentiator_lipschitz", l)?;
                }
                DerivativeSource::Differentiator(d)
            }
        };
        config.nominal_drag = self
            .rotor_drag
            .map(|d| non_negative_array("controller.rotor_drag", d))
            .transpose()?
            .map(|[horizontal, vertical]| RotorDrag {
                horizontal,
                vertical,
            });
        // Checked by the controller's validation (the error names the field).
        config.motor_lag = self
            .motor_lag
            .map(|[time_constant, compensated_time_constant]| MotorLag {
                time_constant,
                compensated_time_constant,
            });
        config.thrust_range = self.thrust_range;
        config.reference_bounds = self.reference_bounds.map(ReferenceBounds::from);
        Ok(config)
    }
}

/// Parrot AR.Drone 2.0 actuator preset.
///
/// The paper gives no rotor limits, and no identified rotor-thrust figure of the AR.Drone 2.0 in
/// a paper or thesis is known to us; the source is the Paparazzi UAV project's JSBSim model of the
/// vehicle, `conf/simulator/jsbsim/aircraft/simple_ardrone2.xml` (F. Ruess, 2013): each motor gives
/// at most 0.35 lbf = 1.557 N, the vehicle weighs 0.4 kg, and each rotor's reaction moment is
/// modelled as "ten times weaker than the force" in SI units, i.e. M = 0.1 m × F.
/// Derivation (documented choice): the paper's model is heavier (m = 0.5 kg, Table I), so the
/// per-rotor limit is scaled by 0.5/0.4 to keep the source's thrust-to-weight ratio (1.59):
/// 1.557 × 1.25 = 1.946 N. Minimum thrust 0 (rotors do not reverse). The arm length is the paper's
/// L = 8.84e-2 m (Table I), so the largest roll/pitch torque is L × 1.946 ≈ 0.17 N m.
pub const AR_DRONE_2: AllocationConfig = AllocationConfig {
    arm_length: 8.84e-2,
    yaw_moment_coefficient: 0.1,
    min_rotor_thrust: 0.0,
    max_rotor_thrust: 1.557 * 0.5 / 0.4,
};

/// `preset` of the `[actuators]` table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorPreset {
    /// [`AR_DRONE_2`], each key overridable.
    #[serde(rename = "ar_drone_2")]
    ArDrone2,
    /// Every key given.
    Custom,
}

/// The `[actuators]` table: the rotor allocation of [`AllocationConfig`] with its limits, from a
/// preset with keys overriding it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorTable {
    /// The preset the other keys override.
    pub preset: ActuatorPreset,
    /// [`AllocationConfig::arm_length`] \[m\].
    pub arm_length: Option<f64>,
    /// [`AllocationConfig::yaw_moment_coefficient`] \[m\].
    pub yaw_moment_coefficient: Option<f64>,
    /// [`AllocationConfig::min_rotor_thrust`] \[N\].
    pub min_rotor_thrust: Option<f64>,
    /// [`AllocationConfig::max_rotor_thrust`] \[N\].
    pub max_rotor_thrust: Option<f64>,
}

/// The allocation of an `[actuators]` table (every value checked, the error naming its key).
pub fn resolve_actuators(a: ActuatorTable) -> Result<AllocationConfig, SchemaError> {
    let base = match a.preset {
        ActuatorPreset::ArDrone2 => AR_DRONE_2,
        ActuatorPreset::Custom => {
            let need = |v: Option<f64>, key: &str| {
                v.ok_or_else(|| {
                    invalid(
                        key,
                        "(missing)",
                        "a value (required with preset = \"custom\")",
                    )
                })
            };
            AllocationConfig {
                arm_length: need(a.arm_length, "actuators.arm_length")?,
                yaw_moment_coefficient: need(
                    a.yaw_moment_coefficient,
                    "actuators.yaw_moment_coefficient",
                )?,
                min_rotor_thrust: need(a.min_rotor_thrust, "actuators.min_rotor_thrust")?,
                max_rotor_thrust: need(a.max_rotor_thrust, "actuators.max_rotor_thrust")?,
            }
        }
    };
    let alloc = AllocationConfig {
        arm_length: positive(
            "actuators.arm_length",
            a.arm_length.unwrap_or(base.arm_length),
        )?,
        yaw_moment_coefficient: positive(
            "actuators.yaw_moment_coefficient",
            a.yaw_moment_coefficient
                .unwrap_or(base.yaw_moment_coefficient),
        )?,
        min_rotor_thrust: non_negative(
            "actuators.min_rotor_thrust",
            a.min_rotor_thrust.unwrap_or(base.min_rotor_thrust),
        )?,
        max_rotor_thrust: positive(
            "actuators.max_rotor_thrust",
            a.max_rotor_thrust.unwrap_or(base.max_rotor_thrust),
        )?,
    };
    if alloc.max_rotor_thrust <= alloc.min_rotor_thrust {
        return Err(invalid(
            "actuators.max_rotor_thrust",
            number(alloc.max_rotor_thrust),
            "a value > actuators.min_rotor_thrust",
        ));
    }
    Ok(alloc)
}

/// `differentiator_input` given with model-based derivatives (nothing to tell it to).
fn differentiator_input_without_differentiator(input: Option<DifferentiatorInput>) -> SchemaError {
    invalid(
        "controller.differentiator_input",
        format!("\"{}\"", input.unwrap_or(DifferentiatorInput::None).name()),
        "no value unless derivative_source = \"differentiator\"",
    )
}

/// The controller of a `[controller]` table: explicit on the model `nominal`, or with `design =
/// "authority"` the rule's from `vehicle` (whose m, g, I are then the model: `nominal` is not
/// read), with the actuator limits `allocation`. Validated ([`ControllerConfig::validate`]).
///
/// # Errors
/// The first offending key: [`SchemaError::Invalid`] for a table value, a vehicle without the
/// rule or the rule without a vehicle; [`SchemaError::Vehicle`], [`SchemaError::Design`],
/// [`SchemaError::Controller`] for what the vehicle, the rule and the controller refuse.
pub fn resolve(
    table: ControllerTable,
    vehicle: Option<&Vehicle>,
    nominal: Params,
    allocation: Option<AllocationConfig>,
) -> Result<ControllerConfig, SchemaError> {
    let estimator = table.derivative_source == Some(DerivativeSourceName::Estimator);
    if table.estimator.is_some() && !estimator {
        return Err(invalid(
            "controller.estimator",
            "a table",
            "no table unless derivative_source = \"estimator\"",
        ));
    }
    let mut config = match (table.design, vehicle) {
        (None, None) => table.explicit_config(nominal)?,
        (None, Some(_)) => {
            return Err(invalid(
                "vehicle",
                "a table",
                "no [vehicle] table unless controller.design = \"authority\"",
            ))
        }
        (Some(DesignName::Authority), None) => {
            return Err(invalid(
                "controller.design",
                "\"authority\"",
                "a [vehicle] table (the vehicle description)",
            ))
        }
        (Some(DesignName::Authority), Some(v)) => {
            let rule = table.rule()?;
            v.validate()?;
            let authority = v.authority();
            let mut config = design(&authority, &rule)?;
            if table.model == Some(ModelName::RotorDrag) {
                config.nominal_drag = Some(v.rotor_drag());
            }
            if estimator {
                // The rule's model-based configuration with the estimator in front of it.
                let e = table.estimator.clone().unwrap_or_default().resolve(
                    config.sample_time,
                    config.nominal.gravity,
                    authority.motor_time_constant,
                )?;
                config.derivative_source = DerivativeSource::Estimator(e);
            }
            config
        }
    };
    config.allocation = allocation;
    config.validate()?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_short() {
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1.0), "-1");
        assert_eq!(number(1e-12), "1e-12");
        assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(number(1e6), "1000000");
    }

    /// `derivative_source = "estimator"`: the defaults of [`EstimatorTable`] (RotorPy's motion
    /// capture, no accelerometer, q of (E10) at U = 20, no lag), the rule's motor lag from the
    /// vehicle, the explicit table written back, and each refusal naming its key.
    #[test]
    fn the_estimator_keys() {
        let table = |text: &str| -> ControllerTable { serde_json::from_str(text).unwrap() };
        let c = resolve(
            table(r#"{"derivative_source": "estimator"}"#),
            None,
            Params::PAPER,
            None,
        )
        .unwrap();
        let DerivativeSource::Estimator(e) = c.derivative_source else {
            panic!("{:?}", c.derivative_source);
        };
        let mut rotorpy = SensorNoise::ROTORPY;
        rotorpy.accelerometer = None;
        assert_eq!(e.sensors, rotorpy);
        assert_eq!(e.motor_time_constant, 0.0);
        assert_eq!(e.initial_disturbance, Params::PAPER.gravity);
        let q = disturbance_density(&rotorpy, 20.0, c.sample_time, Params::PAPER.gravity);
        assert_eq!(Some(e.disturbance_density), q);
        let back = ControllerTable::explicit(&c).unwrap();
        assert_eq!(resolve(back, None, Params::PAPER, None).unwrap(), c);

        let v = crate::vehicle::Vehicle::ROTORPY_CRAZYFLIE;
        let rule = resolve(
            table(
                r#"{"design": "authority", "derivative_source": "estimator",
                      "estimator": {"accelerometer_noise_density": 0.002}}"#,
            ),
            Some(&v),
            Params::PAPER,
            None,
        )
        .unwrap();
        let DerivativeSource::Estimator(e) = rule.derivative_source else {
            panic!("{:?}", rule.derivative_source);
        };
        assert_eq!(e.motor_time_constant, v.authority().motor_time_constant);
        assert_eq!(e.sensors.accelerometer.unwrap().noise_density, 0.002);

        let error = |text: &str| match resolve(table(text), None, Params::PAPER, None).unwrap_err()
        {
            SchemaError::Invalid { key, .. } => key,
            other => panic!("{text}: {other}"),
        };
        assert_eq!(error(r#"{"estimator": {}}"#), "controller.estimator");
        assert_eq!(
            error(
                r#"{"derivative_source": "estimator",
                     "estimator": {"disturbance_snap": 5, "disturbance_density": 3}}"#
            ),
            "controller.estimator.disturbance_snap"
        );
        assert_eq!(
            error(
                r#"{"derivative_source": "estimator", "estimator": {"accelerometer_rate": 500}}"#
            ),
            "controller.estimator.accelerometer_rate"
        );
        assert_eq!(
            error(
                r#"{"derivative_source": "estimator",
                     "estimator": {"position_noise_density": -1}}"#
            ),
            "controller.estimator.position_noise_density"
        );
        assert_eq!(
            error(
                r#"{"derivative_source": "estimator", "differentiator_lipschitz": [1, 1, 1, 1]}"#
            ),
            "controller.differentiator_lipschitz"
        );
        // A rate that is no whole number of samples: the controller's error.
        let rate = resolve(
            table(r#"{"derivative_source": "estimator", "estimator": {"measurement_rate": 3000}}"#),
            None,
            Params::PAPER,
            None,
        );
        assert!(
            matches!(
                rate,
                Err(SchemaError::Controller(ConfigError::InvalidValue {
                    field: "estimator.measurement_rate",
                    ..
                }))
            ),
            "{rate:?}"
        );
        // With the observer: refused (both estimate the disturbance).
        assert!(resolve(
            table(r#"{"derivative_source": "estimator", "disturbance_bandwidth": 10}"#),
            None,
            Params::PAPER,
            None
        )
        .is_err());
    }

    /// The names in error texts are the names serde reads.
    #[test]
    fn names_are_the_serde_names() {
        #[derive(Deserialize)]
        struct One {
            v: DifferentiatorInput,
        }
        for i in [DifferentiatorInput::None, DifferentiatorInput::Model] {
            let text = std::format!("{{\"v\": \"{}\"}}", i.name());
            let one: One = serde_json::from_str(&text).unwrap();
            assert_eq!(one.v, i);
        }
    }
}
