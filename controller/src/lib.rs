//! Flatness-based feedback and feedforward linearization of a quadrotor with Levant's
//! higher-order sliding-mode controllers, after L. Bascetta and G. P. Incremona, ECC 2021
//! (Section III-B and IV, Eq. (7)–(11)). `no_std`, no allocation, no panics, fixed cost per step.
//!
//! ```text
//! step(t, χ, jet*):
//!   guards                      reference thrust/tilt, state tilt, ξ > 0, finiteness
//!   s, ṡ, s̈, s⃛                 Eq. (9): measured − reference, yaw error wrapped to (−π, π];
//!                               derivatives from the model (z_meas = state_to_flat(χ, ξ, ξ̇)),
//!                               from Levant differentiators on measured x, y, z, ψ, or from the
//!                               estimator (p̂, v̂, model + d̂, model jerk + r̂)
//!   v = v* + v_sm               Eq. (10)–(11), v* = [x⁗* y⁗* z⁗* ψ̈*] or, with
//!                               FeedforwardSource::ReferenceRate, the rate of [x⃛* y⃛* z⃛* ψ̇*]
//!                               over the last sample
//!   z = z_meas | z*             Fig. 2 (feedback) | Fig. 3 (feedforward)
//!   ξ̈, u2 = linearizing_law(z, v)   Eq. (7); u1 = ξ (value at the start of the sample)
//!   ξ, ξ̇ advanced exactly over Ts for the held ξ̈; optional allocation to F1..F4
//! ```
//!
//! Modules: [`config`] (configuration, paper defaults, validation), [`vehicle`] (the vehicle
//! description), [`design`](mod@design) (issue 8's configuration rule from a vehicle's
//! authority), `schema` (feature `schema`: the `[controller]` table and its resolution, shared by
//! quadsim and Python), [`hosm`] (Eq. 11 laws and the
//! time scale λ), [`differentiator`] (discrete Levant differentiator), [`estimator`] (state and
//! disturbance Kalman filter for the sliding variables), [`extension`] (ξ),
//! [`allocation`] (u ↔ F1..F4 with clipping), [`guards`] (domain checks and [`ControlError`]),
//! [`feasibility`] (the reference against the design's bounds), [`lag`] (motor-lag
//! compensation of the actuators), [`controller`] (the step), [`real`] (the scalar it computes
//! in).
//!
//! # Scalar
//!
//! [`Controller<R>`] computes in `R` = `f64` (the default: `Controller::new(config)`) or `f32`
//! (`Controller::<f32>::try_from(config)`, for a flight computer with a single-precision FPU):
//! its inputs, command and state are `R`, its maps quadflat's maps of that scalar. The
//! configuration is `f64` in both; what the step needs of it is rounded to `R` once, when the
//! controller is built. The `f64` controller computes exactly what it did before it was generic.
//!
//! # Example: new → reset → step
//!
//! ```
//! use quad_controller::{ControlError, Controller, ControllerConfig, Linearization};
//! use quadflat::maps::{self, layout::jet};
//! use quadflat::trajectory::Helix;
//!
//! let config = ControllerConfig::paper(Linearization::Feedback);
//! let params = config.nominal.to_array();
//! let ts = config.sample_time;
//! let mut controller = Controller::new(config)?;
//!
//! // Start on the paper's helix, at the state the flat map gives for its reference.
//! let t0 = 6.0;
//! let reference = Helix::PAPER.jet(t0);
//! let state = maps::flat_to_state(&reference, &params).chi;
//! controller.reset(t0, &state, &reference)?;
//!
//! // One sample. The thrust is ξ, which reset set to the reference's thrust (Eq. 5); the
//! // torques come from Eq. (7) with the sliding-mode input, which switches already on the
//! // rounding-level errors of a state on the reference.
//! let command = controller.step(t0, &state, &reference)?;
//! let feedforward = maps::flat_to_input(&reference, &params);
//! assert_eq!(command.u1, feedforward.u1);
//! assert!(command.u2.iter().all(|u| u.is_finite()));
//!
//! // Outside the maps' domain (a free-fall reference: zero thrust) the step is a typed error,
//! // never a NaN command, and the controller is left as it was.
//! let mut falling = Helix::PAPER.jet(t0 + ts);
//! [falling[jet::X_D2], falling[jet::Y_D2], falling[jet::Z_D2]] = [0.0, 0.0, -9.81];
//! let error = controller.step(t0 + ts, &state, &falling).unwrap_err();
//! assert!(matches!(error, ControlError::ThrustNotPositive { .. }));
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```
#![no_std]
// Index loops mirror the equations' subscripts (channel c, derivative k).
#![allow(clippy::needless_range_loop)]
#[cfg(test)]
extern crate std;

pub mod allocation;
pub mod config;
pub mod controller;
pub mod design;
pub mod differentiator;
pub mod estimator;
pub mod extension;
pub mod feasibility;
pub mod guards;
pub mod hosm;
pub mod lag;
pub mod observer;
pub mod real;
#[cfg(feature = "schema")]
pub mod schema;
pub mod vehicle;

pub use config::{
    AllocationConfig, ConfigError, ControllerConfig, DerivativeSource, DifferentiatorConfig,
    FeedforwardSource, GuardConfig, HosmConfig, Linearization, Params, PositionLaw, RotorDrag,
};
pub use controller::{Command, Controller, Diagnostics};
pub use design::{design, DesignError, DesignRule, VehicleAuthority};
pub use estimator::{AccelerometerConfig, EstimatorConfig, SensorNoise};
pub use feasibility::{
    check_sampled_reference, Bound, ReferenceBounds, ReferenceExcess, RefusedSample,
};
pub use guards::{ControlError, Measured, Subject, Tilt};
pub use lag::{LagCommand, LagCompensator, MotorLag};
pub use real::Real;
pub use vehicle::{SpeedCommand, SpeedCurve, Vehicle, VehicleError};
