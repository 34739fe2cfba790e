//! The configuration in C: `#[repr(C)]` mirrors of [`ControllerConfig`], [`Vehicle`] and
//! [`DesignRule`], field for field (an `Option` as a `has_…` flag beside its value, an enum as a
//! `uint32_t` holding one of the `Quadflat…` enumerators, checked when read), and the functions
//! that fill them: the paper's configuration, the design rule's defaults, and the rule's
//! configuration for a vehicle description.
//!
//! A firmware author fills either the explicit configuration (start from
//! [`quadflat_config_paper`] and set the keys of the `[controller]` table: `linearization`,
//! `sample_time`, `hosm.position_law`, `hosm.gains`, `hosm.time_scales`, `derivative_source`,
//! `differentiator.lipschitz`, `differentiator.model_input`, `estimator` (the sensors' noise
//! densities, the disturbance's density, the motor lag), `disturbance_bandwidth`,
//! `feedforward`, `nominal_drag` — the table's `rotor_drag` —, `motor_lag`, `thrust_range`,
//! `reference_bounds` and the controller's model `nominal`), or a [`QuadflatVehicle`] and a
//! [`QuadflatDesignRule`] (with `lag_compensation`) and lets
//! [`quadflat_config_design`] derive it (issue 8's rule, as `design = "authority"`).
use core::ffi::c_char;

use quad_controller::config::GuardConfig;
use quad_controller::estimator::{AccelerometerConfig, EstimatorConfig, SensorNoise};
use quad_controller::vehicle::{SpeedCurve, Vehicle, ROTORS};

/// Rotors of the vehicle description (a quadrotor).
pub const QUADFLAT_ROTORS: usize = 4;
const _: () = assert!(QUADFLAT_ROTORS == ROTORS);
use quad_controller::{
    design, AllocationConfig, ControllerConfig, DerivativeSource, DesignRule, DifferentiatorConfig,
    FeedforwardSource, HosmConfig, Linearization, MotorLag, Params, PositionLaw, ReferenceBounds,
    RotorDrag,
};

use crate::message::{write_message, Error};
use crate::status::QuadflatStatus;

/// `QuadflatConfig::linearization`, `QuadflatDesignRule::linearization`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatLinearization {
    /// Fig. 2: the law on the measured state.
    Feedback = 0,
    /// Fig. 3: the law on the reference.
    Feedforward = 1,
}

/// `QuadflatHosm::position_law`, `QuadflatDesignRule::position_law`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatPositionLaw {
    /// Levant's nested 4-SMC, Eq. (11).
    Nested = 0,
    /// Levant's quasi-continuous 4-SMC.
    QuasiContinuous = 1,
}

/// `QuadflatConfig::derivative_source`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatDerivativeSource {
    /// The inverse map on the measured state (`QuadflatConfig::differentiator` is not read).
    Model = 0,
    /// Levant differentiators on the measured x, y, z, ψ (`QuadflatConfig::differentiator`).
    Differentiator = 1,
    /// The state and disturbance estimator on the measured position and velocity, and an
    /// accelerometer if it has one (`QuadflatConfig::estimator`; issue 16).
    Estimator = 2,
}

/// `QuadflatConfig::feedforward`, `QuadflatDesignRule::feedforward`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatFeedforward {
    /// Eq. (10): v* from the reference's snap and ψ̈*.
    Reference = 0,
    /// v* as the rate of the reference's jerk and ψ̇* over the last sample (a reference without
    /// snap, e.g. the Crazyflie's setpoints).
    ReferenceRate = 1,
}

/// The `model` argument of [`quadflat_config_design`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatModel {
    /// Model (1), the paper's maps.
    RigidBody = 0,
    /// Model (1) with the vehicle's rotor drag at hover (`QuadflatVehicle::rotor_drag`).
    RotorDrag = 1,
}

/// m, g, I of the controller's model (`Params`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatParams {
    /// \[kg\]
    pub mass: f64,
    /// \[m/s²\]
    pub gravity: f64,
    /// Ixx, Iyy, Izz \[kg m²\]
    pub inertia: [f64; 3],
}

/// The HOSM battery, Eq. (10)–(11) (`HosmConfig`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatHosm {
    /// A `QuadflatPositionLaw`.
    pub position_law: u32,
    /// γ1..γ4.
    pub gains: [f64; 4],
    /// λ per channel x, y, z, ψ.
    pub time_scales: [f64; 4],
    /// β1..β3 of the nested law.
    pub nested_coefficients: [f64; 3],
    /// β1..β3 of the quasi-continuous law.
    pub quasi_continuous_coefficients: [f64; 3],
    /// β of the ψ law.
    pub yaw_coefficient: f64,
}

/// Levant's differentiators (`DifferentiatorConfig`), read with
/// `QUADFLAT_DERIVATIVE_SOURCE_DIFFERENTIATOR` only.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatDifferentiator {
    /// L per channel x, y, z, ψ.
    pub lipschitz: [f64; 4],
    /// Order of the x, y, z differentiators (3..=5).
    pub position_order: u32,
    /// Order of the ψ differentiator (1..=5).
    pub yaw_order: u32,
    /// Told the law's v as the known x⁗, ψ̈ (orders 3 and 1).
    pub model_input: bool,
}

/// An accelerometer fed to the estimator (`AccelerometerConfig`), read if
/// `QuadflatEstimator::has_accelerometer`; its samples go in through
/// [`crate::controller::quadflat_controller_accelerometer`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatAccelerometer {
    /// N_f \[m/s²/√Hz\]: its white noise's density.
    pub noise_density: f64,
    /// Its sample rate \[Hz\], read if `has_rate` (unset: every controller sample).
    pub has_rate: bool,
    pub rate: f64,
}

/// The state and disturbance estimator (`EstimatorConfig`: the sensors' stated noise densities
/// and the disturbance's process noise), read with `QUADFLAT_DERIVATIVE_SOURCE_ESTIMATOR` only.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatEstimator {
    /// N_p \[m/√Hz\]: the measured position's noise density.
    pub position_noise_density: f64,
    /// N_v \[m/s/√Hz\], read if `has_velocity_noise_density` (unset: the velocity is not
    /// measured).
    pub has_velocity_noise_density: bool,
    pub velocity_noise_density: f64,
    /// N_θ \[rad/√Hz\]: the measured attitude's noise density.
    pub attitude_noise_density: f64,
    /// f_m \[Hz\]: the position's sample rate, read if `has_measurement_rate` (unset: every
    /// controller sample; else 1/(f_m Ts) must be an integer).
    pub has_measurement_rate: bool,
    pub measurement_rate: f64,
    pub has_accelerometer: bool,
    pub accelerometer: QuadflatAccelerometer,
    /// q \[(m/s⁴)²/Hz\]: the density of the noise driving the disturbance's rate.
    pub disturbance_density: f64,
    /// τ_m \[s\]: the motors' lag of the thrust behind the command (0: none).
    pub motor_time_constant: f64,
    /// σ_d0 \[m/s²\]: the disturbance's standard deviation at the reset (0: the stationary
    /// filter's alone; the schema's default is the model's gravity).
    pub initial_disturbance: f64,
}

/// Rotor allocation and limits (`AllocationConfig`), read if `has_allocation`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatAllocation {
    /// \[m\]
    pub arm_length: f64,
    /// \[m\]
    pub yaw_moment_coefficient: f64,
    /// \[N\]
    pub min_rotor_thrust: f64,
    /// \[N\]
    pub max_rotor_thrust: f64,
}

/// Linear rotor drag of the controller's model, D = diag(d_xy, d_xy, d_z) \[1/s\]
/// (`RotorDrag`), read if `has_nominal_drag`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatRotorDrag {
    pub horizontal: f64,
    pub vertical: f64,
}

/// The actuators' first-order lag and its compensation (`MotorLag`, issue 20), read if
/// `has_motor_lag`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatMotorLag {
    /// τ \[s\]: the actuators' time constant, > 0.
    pub time_constant: f64,
    /// τ_c \[s\] in [0, τ]: the time constant the compensated actuators show.
    pub compensated_time_constant: f64,
}

/// The design's bounds on the reference, checked at every sample (`ReferenceBounds`, issue 20),
/// read if `has_reference_bounds`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatReferenceBounds {
    /// Largest |x*⁗|, |y*⁗|, |z*⁗| \[m/s⁴\].
    pub snap: f64,
    /// Per-rotor thrust range [F_min, F_max] \[N\], read if `has_rotor_thrust` (without it: no
    /// thrust and torque bounds).
    pub has_rotor_thrust: bool,
    pub rotor_thrust: [f64; 2],
    /// Torque per unit of per-rotor thrust margin about body x, y, z \[m\].
    pub torque_arm: [f64; 3],
    /// Torque kept free for the sliding term about body x, y, z \[N m\].
    pub torque_reserve: [f64; 3],
    /// τ + Ts \[s\]: how late the law's highest derivatives reach the vehicle, the lag bound's
    /// delay between samples (0: no lag bound).
    pub lag_delay: f64,
}

/// Everything the controller needs (`ControllerConfig`), validated by
/// [`crate::controller::quadflat_controller_init`]. Fill it with [`quadflat_config_paper`] or
/// [`quadflat_config_design`], then change what differs.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatConfig {
    /// A `QuadflatLinearization`.
    pub linearization: u32,
    /// Ts \[s\]: the controller is called every Ts.
    pub sample_time: f64,
    /// The controller's model.
    pub nominal: QuadflatParams,
    pub has_nominal_drag: bool,
    pub nominal_drag: QuadflatRotorDrag,
    pub hosm: QuadflatHosm,
    /// A `QuadflatDerivativeSource`.
    pub derivative_source: u32,
    pub differentiator: QuadflatDifferentiator,
    pub estimator: QuadflatEstimator,
    /// With model-based derivatives only: a disturbance observer's bandwidth \[rad/s\].
    pub has_disturbance_bandwidth: bool,
    pub disturbance_bandwidth: f64,
    /// A `QuadflatFeedforward`.
    pub feedforward: u32,
    pub has_allocation: bool,
    pub allocation: QuadflatAllocation,
    /// Smallest admissible thrust \[N\] (guards).
    pub min_thrust: f64,
    /// Largest admissible |φ|, |θ| \[rad\] (guards).
    pub max_tilt: f64,
    /// Largest admissible distance of the measured position from the reference's \[m\] (guards).
    pub max_position_error: f64,
    /// Largest admissible distance of the measured velocity from the reference's \[m/s\] (guards).
    pub max_velocity_error: f64,
    /// Largest admissible measured body rate, per axis \[rad/s\] (guards).
    pub max_body_rate: f64,
    /// The actuators' lag, compensated by the controller (issue 20).
    pub has_motor_lag: bool,
    pub motor_lag: QuadflatMotorLag,
    /// The range [ξ_min, ξ_max] \[N\] the thrust extension is held in, read if `has_thrust_range`.
    pub has_thrust_range: bool,
    pub thrust_range: [f64; 2],
    /// Bounds the reference is checked against at every sample (issue 20).
    pub has_reference_bounds: bool,
    pub reference_bounds: QuadflatReferenceBounds,
}

/// A quadrotor, as the design rule reads it (`Vehicle`; its module documents the conventions:
/// rotor i at `rotor_positions[i]` in the body frame, thrust `F(ω) = c₂ ω² + c₁ ω` along z_B,
/// reaction moment `rotor_directions[i] · M(ω)` about z_B).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatVehicle {
    /// \[kg\]
    pub mass: f64,
    /// Unset: 9.81 m/s².
    pub has_gravity: bool,
    pub gravity: f64,
    /// Ixx, Iyy, Izz \[kg m²\].
    pub inertia: [f64; 3],
    /// Rotor hub positions in the body frame \[m\].
    pub rotor_positions: [[f64; 3]; QUADFLAT_ROTORS],
    /// +1 or −1: the sign of each rotor's reaction moment about z_B.
    pub rotor_directions: [f64; QUADFLAT_ROTORS],
    /// `[c₂, c₁]` of the thrust `F(ω)` \[N\] of one rotor.
    pub thrust_curve: [f64; 2],
    /// `[k₂, k₁]` of the reaction moment `M(ω)` \[N m\] of one rotor.
    pub moment_curve: [f64; 2],
    /// `[ω_min, ω_max]` of the rotor speed command (the unit of the curves' ω).
    pub rotor_speed_range: [f64; 2],
    /// Spin-up time constant \[s\] (0: no lag).
    pub motor_time_constant: f64,
    /// Unset: the spin-up constant.
    pub has_motor_time_constant_down: bool,
    pub motor_time_constant_down: f64,
    /// Unset: no rotor drag.
    pub has_rotor_drag: bool,
    /// `[k_d, k_z]` of RotorPy's per-rotor drag `−ω diag(k_d, k_d, k_z) v`.
    pub rotor_drag: [f64; 2],
}

/// The design rule's constants and choices (`DesignRule`); [`quadflat_design_rule_default`]
/// gives its defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadflatDesignRule {
    /// Ts \[s\].
    pub sample_time: f64,
    /// A `QuadflatLinearization`.
    pub linearization: u32,
    /// Levant differentiators on the measured outputs (else model-based derivatives).
    pub differentiator: bool,
    /// The differentiators told the law's v.
    pub model_aided: bool,
    /// Bound \[m/s⁴\] of the snap the model does not predict (model-aided L).
    pub unmodelled_snap: f64,
    /// With model-based derivatives: a disturbance observer's bandwidth \[rad/s\].
    pub has_disturbance_bandwidth: bool,
    pub disturbance_bandwidth: f64,
    /// A `QuadflatPositionLaw`.
    pub position_law: u32,
    /// A `QuadflatFeedforward`.
    pub feedforward: u32,
    /// Fraction (0, 1] of the snap authority given to the sliding term of x, y, z.
    pub authority_fraction: f64,
    /// Fraction (0, 1] of the yaw angular acceleration authority given to γ4.
    pub yaw_authority_fraction: f64,
    /// Bound \[m\] of the lag chattering of the position channels.
    pub lag_accuracy: f64,
    /// Bound \[rad\] of the lag chattering of ψ.
    pub yaw_lag_accuracy: f64,
    /// γ of x, y, z in the time λt.
    pub normalized_gain: f64,
    /// Bound \[m/s⁴\] of the reference's snap.
    pub snap_bound: f64,
    /// Drive the lagged actuators through the controller's lag compensator (issue 20).
    pub lag_compensation: bool,
}

fn option<T: Copy>(has: bool, value: T) -> Option<T> {
    has.then_some(value)
}

fn invalid_enum(field: &'static str, value: u32) -> Error {
    Error::InvalidEnum { field, value }
}

fn parse_linearization(field: &'static str, value: u32) -> Result<Linearization, Error> {
    match value {
        0 => Ok(Linearization::Feedback),
        1 => Ok(Linearization::Feedforward),
        _ => Err(invalid_enum(field, value)),
    }
}

fn parse_position_law(field: &'static str, value: u32) -> Result<PositionLaw, Error> {
    match value {
        0 => Ok(PositionLaw::Nested),
        1 => Ok(PositionLaw::QuasiContinuous),
        _ => Err(invalid_enum(field, value)),
    }
}

fn parse_feedforward(field: &'static str, value: u32) -> Result<FeedforwardSource, Error> {
    match value {
        0 => Ok(FeedforwardSource::Reference),
        1 => Ok(FeedforwardSource::ReferenceRate),
        _ => Err(invalid_enum(field, value)),
    }
}

const fn linearization_code(l: Linearization) -> u32 {
    match l {
        Linearization::Feedback => QuadflatLinearization::Feedback as u32,
        Linearization::Feedforward => QuadflatLinearization::Feedforward as u32,
    }
}

const fn position_law_code(l: PositionLaw) -> u32 {
    match l {
        PositionLaw::Nested => QuadflatPositionLaw::Nested as u32,
        PositionLaw::QuasiContinuous => QuadflatPositionLaw::QuasiContinuous as u32,
    }
}

const fn feedforward_code(f: FeedforwardSource) -> u32 {
    match f {
        FeedforwardSource::Reference => QuadflatFeedforward::Reference as u32,
        FeedforwardSource::ReferenceRate => QuadflatFeedforward::ReferenceRate as u32,
    }
}

/// An order as `usize`; a `u32` beyond `usize` (no such target here) as `usize::MAX`, which
/// validation refuses.
fn order(value: u32) -> usize {
    usize::try_from(value).unwrap_or(usize::MAX)
}

impl QuadflatConfig {
    /// The C form of `config`. The derivative source that `config` does not use is written as
    /// the paper's differentiators, or an estimator with every field zero (not read).
    pub fn from_config(config: &ControllerConfig) -> Self {
        let differentiator = match config.derivative_source {
            DerivativeSource::Model | DerivativeSource::Estimator(_) => DifferentiatorConfig::PAPER,
            DerivativeSource::Differentiator(d) => d,
        };
        let estimator = match &config.derivative_source {
            DerivativeSource::Estimator(e) => QuadflatEstimator::from_estimator(e),
            DerivativeSource::Model | DerivativeSource::Differentiator(_) => {
                QuadflatEstimator::NONE
            }
        };
        let h = &config.hosm;
        QuadflatConfig {
            linearization: linearization_code(config.linearization),
            sample_time: config.sample_time,
            nominal: QuadflatParams {
                mass: config.nominal.mass,
                gravity: config.nominal.gravity,
                inertia: config.nominal.inertia,
            },
            has_nominal_drag: config.nominal_drag.is_some(),
            nominal_drag: config.nominal_drag.map_or(
                QuadflatRotorDrag {
                    horizontal: 0.0,
                    vertical: 0.0,
                },
                |d| QuadflatRotorDrag {
                    horizontal: d.horizontal,
                    vertical: d.vertical,
                },
            ),
            hosm: QuadflatHosm {
                position_law: position_law_code(h.position_law),
                gains: h.gains,
                time_scales: h.time_scales,
                nested_coefficients: h.nested_coefficients,
                quasi_continuous_coefficients: h.quasi_continuous_coefficients,
                yaw_coefficient: h.yaw_coefficient,
            },
            derivative_source: match config.derivative_source {
                DerivativeSource::Model => QuadflatDerivativeSource::Model as u32,
                DerivativeSource::Differentiator(_) => {
                    QuadflatDerivativeSource::Differentiator as u32
                }
                DerivativeSource::Estimator(_) => QuadflatDerivativeSource::Estimator as u32,
            },
            differentiator: QuadflatDifferentiator {
                lipschitz: differentiator.lipschitz,
                // Orders are 1..=5 in any configuration that validates; a larger one saturates
                // (and is refused again when read back).
                position_order: u32::try_from(differentiator.position_order).unwrap_or(u32::MAX),
                yaw_order: u32::try_from(differentiator.yaw_order).unwrap_or(u32::MAX),
                model_input: differentiator.model_input,
            },
            estimator,
            has_disturbance_bandwidth: config.disturbance_bandwidth.is_some(),
            disturbance_bandwidth: config.disturbance_bandwidth.unwrap_or(0.0),
            feedforward: feedforward_code(config.feedforward),
            has_allocation: config.allocation.is_some(),
            allocation: config.allocation.map_or(
                QuadflatAllocation {
                    arm_length: 0.0,
                    yaw_moment_coefficient: 0.0,
                    min_rotor_thrust: 0.0,
                    max_rotor_thrust: 0.0,
                },
                |a| QuadflatAllocation {
                    arm_length: a.arm_length,
                    yaw_moment_coefficient: a.yaw_moment_coefficient,
                    min_rotor_thrust: a.min_rotor_thrust,
                    max_rotor_thrust: a.max_rotor_thrust,
                },
            ),
            min_thrust: config.guards.min_thrust,
            max_tilt: config.guards.max_tilt,
            max_position_error: config.guards.max_position_error,
            max_velocity_error: config.guards.max_velocity_error,
            max_body_rate: config.guards.max_body_rate,
            has_motor_lag: config.motor_lag.is_some(),
            motor_lag: config.motor_lag.map_or(
                QuadflatMotorLag {
                    time_constant: 0.0,
                    compensated_time_constant: 0.0,
                },
                |l| QuadflatMotorLag {
                    time_constant: l.time_constant,
                    compensated_time_constant: l.compensated_time_constant,
                },
            ),
            has_thrust_range: config.thrust_range.is_some(),
            thrust_range: config.thrust_range.unwrap_or([0.0; 2]),
            has_reference_bounds: config.reference_bounds.is_some(),
            reference_bounds: config.reference_bounds.map_or(
                QuadflatReferenceBounds {
                    snap: 0.0,
                    has_rotor_thrust: false,
                    rotor_thrust: [0.0; 2],
                    torque_arm: [0.0; 3],
                    torque_reserve: [0.0; 3],
                    lag_delay: 0.0,
                },
                |b| QuadflatReferenceBounds {
                    snap: b.snap,
                    has_rotor_thrust: b.rotor_thrust.is_some(),
                    rotor_thrust: b.rotor_thrust.unwrap_or([0.0; 2]),
                    torque_arm: b.torque_arm,
                    torque_reserve: b.torque_reserve,
                    lag_delay: b.lag_delay,
                },
            ),
        }
    }

    /// The configuration this describes (its enumerators checked; its values are checked by
    /// [`ControllerConfig::validate`] when the controller is built).
    pub fn to_config(&self) -> Result<ControllerConfig, Error> {
        let d = &self.differentiator;
        let derivative_source = match self.derivative_source {
            0 => DerivativeSource::Model,
            1 => DerivativeSource::Differentiator(DifferentiatorConfig {
                lipschitz: d.lipschitz,
                position_order: order(d.position_order),
                yaw_order: order(d.yaw_order),
                model_input: d.model_input,
            }),
            2 => DerivativeSource::Estimator(self.estimator.to_estimator()),
            other => return Err(invalid_enum("derivative_source", other)),
        };
        let a = &self.allocation;
        Ok(ControllerConfig {
            linearization: parse_linearization("linearization", self.linearization)?,
            sample_time: self.sample_time,
            nominal: Params {
                mass: self.nominal.mass,
                gravity: self.nominal.gravity,
                inertia: self.nominal.inertia,
            },
            nominal_drag: option(
                self.has_nominal_drag,
                RotorDrag {
                    horizontal: self.nominal_drag.horizontal,
                    vertical: self.nominal_drag.vertical,
                },
            ),
            hosm: HosmConfig {
                position_law: parse_position_law("hosm.position_law", self.hosm.position_law)?,
                gains: self.hosm.gains,
                time_scales: self.hosm.time_scales,
                nested_coefficients: self.hosm.nested_coefficients,
                quasi_continuous_coefficients: self.hosm.quasi_continuous_coefficients,
                yaw_coefficient: self.hosm.yaw_coefficient,
            },
            derivative_source,
            disturbance_bandwidth: option(
                self.has_disturbance_bandwidth,
                self.disturbance_bandwidth,
            ),
            feedforward: parse_feedforward("feedforward", self.feedforward)?,
            allocation: option(
                self.has_allocation,
                AllocationConfig {
                    arm_length: a.arm_length,
                    yaw_moment_coefficient: a.yaw_moment_coefficient,
                    min_rotor_thrust: a.min_rotor_thrust,
                    max_rotor_thrust: a.max_rotor_thrust,
                },
            ),
            guards: GuardConfig {
                min_thrust: self.min_thrust,
                max_tilt: self.max_tilt,
                max_position_error: self.max_position_error,
                max_velocity_error: self.max_velocity_error,
                max_body_rate: self.max_body_rate,
            },
            motor_lag: option(
                self.has_motor_lag,
                MotorLag {
                    time_constant: self.motor_lag.time_constant,
                    compensated_time_constant: self.motor_lag.compensated_time_constant,
                },
            ),
            thrust_range: option(self.has_thrust_range, self.thrust_range),
            reference_bounds: option(
                self.has_reference_bounds,
                ReferenceBounds {
                    snap: self.reference_bounds.snap,
                    rotor_thrust: option(
                        self.reference_bounds.has_rotor_thrust,
                        self.reference_bounds.rotor_thrust,
                    ),
                    torque_arm: self.reference_bounds.torque_arm,
                    torque_reserve: self.reference_bounds.torque_reserve,
                    lag_delay: self.reference_bounds.lag_delay,
                },
            ),
        })
    }
}

impl QuadflatEstimator {
    /// Every field zero and unset: the estimator of a configuration that has none.
    const NONE: QuadflatEstimator = QuadflatEstimator {
        position_noise_density: 0.0,
        has_velocity_noise_density: false,
        velocity_noise_density: 0.0,
        attitude_noise_density: 0.0,
        has_measurement_rate: false,
        measurement_rate: 0.0,
        has_accelerometer: false,
        accelerometer: QuadflatAccelerometer {
            noise_density: 0.0,
            has_rate: false,
            rate: 0.0,
        },
        disturbance_density: 0.0,
        motor_time_constant: 0.0,
        initial_disturbance: 0.0,
    };

    /// The C form of `e`.
    pub fn from_estimator(e: &EstimatorConfig) -> Self {
        let s = &e.sensors;
        QuadflatEstimator {
            position_noise_density: s.position_noise_density,
            has_velocity_noise_density: s.velocity_noise_density.is_some(),
            velocity_noise_density: s.velocity_noise_density.unwrap_or(0.0),
            attitude_noise_density: s.attitude_noise_density,
            has_measurement_rate: s.measurement_rate.is_some(),
            measurement_rate: s.measurement_rate.unwrap_or(0.0),
            has_accelerometer: s.accelerometer.is_some(),
            accelerometer: s.accelerometer.map_or(Self::NONE.accelerometer, |a| {
                QuadflatAccelerometer {
                    noise_density: a.noise_density,
                    has_rate: a.rate.is_some(),
                    rate: a.rate.unwrap_or(0.0),
                }
            }),
            disturbance_density: e.disturbance_density,
            motor_time_constant: e.motor_time_constant,
            initial_disturbance: e.initial_disturbance,
        }
    }

    /// The estimator this describes (validated with the configuration).
    pub fn to_estimator(&self) -> EstimatorConfig {
        EstimatorConfig {
            sensors: SensorNoise {
                position_noise_density: self.position_noise_density,
                velocity_noise_density: option(
                    self.has_velocity_noise_density,
                    self.velocity_noise_density,
                ),
                attitude_noise_density: self.attitude_noise_density,
                measurement_rate: option(self.has_measurement_rate, self.measurement_rate),
                accelerometer: option(
                    self.has_accelerometer,
                    AccelerometerConfig {
                        noise_density: self.accelerometer.noise_density,
                        rate: option(self.accelerometer.has_rate, self.accelerometer.rate),
                    },
                ),
            },
            disturbance_density: self.disturbance_density,
            motor_time_constant: self.motor_time_constant,
            initial_disturbance: self.initial_disturbance,
        }
    }
}

impl QuadflatVehicle {
    /// The C form of `vehicle`.
    pub fn from_vehicle(v: &Vehicle) -> Self {
        QuadflatVehicle {
            mass: v.mass,
            has_gravity: v.gravity.is_some(),
            gravity: v.gravity.unwrap_or(0.0),
            inertia: v.inertia,
            rotor_positions: v.rotor_positions,
            rotor_directions: v.rotor_directions,
            thrust_curve: v.thrust_curve.into(),
            moment_curve: v.moment_curve.into(),
            rotor_speed_range: v.rotor_speed_range,
            motor_time_constant: v.motor_time_constant,
            has_motor_time_constant_down: v.motor_time_constant_down.is_some(),
            motor_time_constant_down: v.motor_time_constant_down.unwrap_or(0.0),
            has_rotor_drag: v.rotor_drag.is_some(),
            rotor_drag: v.rotor_drag.unwrap_or([0.0; 2]),
        }
    }

    /// The vehicle this describes (validated by [`Vehicle::validate`] when used).
    pub fn to_vehicle(&self) -> Vehicle {
        Vehicle {
            mass: self.mass,
            gravity: option(self.has_gravity, self.gravity),
            inertia: self.inertia,
            rotor_positions: self.rotor_positions,
            rotor_directions: self.rotor_directions,
            thrust_curve: SpeedCurve::from(self.thrust_curve),
            moment_curve: SpeedCurve::from(self.moment_curve),
            rotor_speed_range: self.rotor_speed_range,
            motor_time_constant: self.motor_time_constant,
            motor_time_constant_down: option(
                self.has_motor_time_constant_down,
                self.motor_time_constant_down,
            ),
            rotor_drag: option(self.has_rotor_drag, self.rotor_drag),
        }
    }
}

impl QuadflatDesignRule {
    /// The C form of `rule`.
    pub fn from_rule(r: &DesignRule) -> Self {
        QuadflatDesignRule {
            sample_time: r.sample_time,
            linearization: linearization_code(r.linearization),
            differentiator: r.differentiator,
            model_aided: r.model_aided,
            unmodelled_snap: r.unmodelled_snap,
            has_disturbance_bandwidth: r.disturbance_bandwidth.is_some(),
            disturbance_bandwidth: r.disturbance_bandwidth.unwrap_or(0.0),
            position_law: position_law_code(r.position_law),
            feedforward: feedforward_code(r.feedforward),
            authority_fraction: r.authority_fraction,
            yaw_authority_fraction: r.yaw_authority_fraction,
            lag_accuracy: r.lag_accuracy,
            yaw_lag_accuracy: r.yaw_lag_accuracy,
            normalized_gain: r.normalized_gain,
            snap_bound: r.snap_bound,
            lag_compensation: r.lag_compensation,
        }
    }

    /// The rule this describes (its enumerators checked; its values by the rule).
    pub fn to_rule(&self) -> Result<DesignRule, Error> {
        Ok(DesignRule {
            sample_time: self.sample_time,
            linearization: parse_linearization("rule.linearization", self.linearization)?,
            differentiator: self.differentiator,
            model_aided: self.model_aided,
            unmodelled_snap: self.unmodelled_snap,
            disturbance_bandwidth: option(
                self.has_disturbance_bandwidth,
                self.disturbance_bandwidth,
            ),
            position_law: parse_position_law("rule.position_law", self.position_law)?,
            feedforward: parse_feedforward("rule.feedforward", self.feedforward)?,
            authority_fraction: self.authority_fraction,
            yaw_authority_fraction: self.yaw_authority_fraction,
            lag_accuracy: self.lag_accuracy,
            yaw_lag_accuracy: self.yaw_lag_accuracy,
            normalized_gain: self.normalized_gain,
            snap_bound: self.snap_bound,
            lag_compensation: self.lag_compensation,
        })
    }
}

/// The rule's configuration for `vehicle` (as the schema's `design = "authority"`: the vehicle
/// validated, the rule applied, and with [`QuadflatModel::RotorDrag`] the vehicle's rotor drag
/// at hover as the controller's model), validated.
pub fn design_config(
    vehicle: &QuadflatVehicle,
    rule: &QuadflatDesignRule,
    model: u32,
) -> Result<ControllerConfig, Error> {
    let rotor_drag = match model {
        0 => false,
        1 => true,
        other => return Err(invalid_enum("model", other)),
    };
    let rule = rule.to_rule()?;
    let vehicle = vehicle.to_vehicle();
    vehicle.validate().map_err(Error::Vehicle)?;
    let mut config = design(&vehicle.authority(), &rule).map_err(Error::Design)?;
    if rotor_drag {
        config.nominal_drag = Some(vehicle.rotor_drag());
    }
    config.validate().map_err(Error::Config)?;
    Ok(config)
}

/// Fill `config` with the paper's configuration (`ControllerConfig::paper`: Table I parameters,
/// Eq. (11) gains, model-based derivatives, Ts = 1e-4 s, no allocation) for `linearization` (a
/// `QuadflatLinearization`).
///
/// # Safety
/// `config` is null or points to writable memory for a `QuadflatConfig`.
#[no_mangle]
pub unsafe extern "C" fn quadflat_config_paper(
    linearization: u32,
    config: *mut QuadflatConfig,
) -> QuadflatStatus {
    if config.is_null() {
        return QuadflatStatus::NullPointer;
    }
    match parse_linearization("linearization", linearization) {
        Ok(l) => {
            // SAFETY: non-null, writable by the caller's contract.
            unsafe { config.write(QuadflatConfig::from_config(&ControllerConfig::paper(l))) };
            QuadflatStatus::Ok
        }
        Err(e) => e.status(),
    }
}

/// Fill `rule` with the design rule's defaults (`DesignRule::DEFAULT`: Ts = 1 ms, feedback,
/// differentiators, the quasi-continuous law, reference-rate feedforward).
///
/// # Safety
/// `rule` is null or points to writable memory for a `QuadflatDesignRule`.
#[no_mangle]
pub unsafe extern "C" fn quadflat_design_rule_default(
    rule: *mut QuadflatDesignRule,
) -> QuadflatStatus {
    if rule.is_null() {
        return QuadflatStatus::NullPointer;
    }
    // SAFETY: non-null, writable by the caller's contract.
    unsafe { rule.write(QuadflatDesignRule::from_rule(&DesignRule::DEFAULT)) };
    QuadflatStatus::Ok
}

/// Fill `config` with the design rule's configuration for `vehicle` (`model`: a
/// `QuadflatModel`). On an error `config` is not written and, if `message` is not null, the
/// error's text (naming the field) is written there as by `snprintf(message, size, …)`.
///
/// # Safety
/// `vehicle` and `rule` are null or point to initialized structs; `config` is null or writable;
/// `message` is null or points to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn quadflat_config_design(
    vehicle: *const QuadflatVehicle,
    rule: *const QuadflatDesignRule,
    model: u32,
    config: *mut QuadflatConfig,
    message: *mut c_char,
    size: usize,
) -> QuadflatStatus {
    if vehicle.is_null() || rule.is_null() || config.is_null() {
        return QuadflatStatus::NullPointer;
    }
    // SAFETY: non-null and initialized by the caller's contract.
    let (vehicle, rule) = unsafe { (&*vehicle, &*rule) };
    match design_config(vehicle, rule, model) {
        Ok(c) => {
            // SAFETY: non-null, writable by the caller's contract.
            unsafe { config.write(QuadflatConfig::from_config(&c)) };
            QuadflatStatus::Ok
        }
        Err(e) => {
            // SAFETY: the caller's contract on `message`.
            unsafe { write_message(message, size, &e) };
            e.status()
        }
    }
}
