//! The controller of the MCU check: the Crazyflie 2.x of RotorPy (`crazyflie_params.py`) under
//! issue 8's design rule ([`quad_controller::design`]) at the firmware's attitude rate, 500 Hz —
//! the paper's feedback linearization (Fig. 2) with the quasi-continuous position law and Levant
//! differentiators on the measured x, y, z, ψ (the rule's defaults, [`DesignRule::DEFAULT`]) —
//! and the same design with the state and disturbance estimator in front of the sliding
//! variables ([`Setup::Estimator`], issue 16), as the schema's `design = "authority"` with
//! `derivative_source = "estimator"` builds it.
use quad_controller::vehicle::Vehicle;
use quad_controller::{
    design, ConfigError, ControllerConfig, DerivativeSource, DesignError, DesignRule,
    EstimatorConfig, SensorNoise, VehicleError,
};

/// The Crazyflie firmware's controller rate (`ATTITUDE_RATE` = 500 Hz) as the sample time \[s\].
pub const SAMPLE_TIME: f64 = 2e-3;

/// RotorPy's `rotorpy/vehicles/crazyflie_params.py` (RotorPy 3.0.0).
pub const CRAZYFLIE: Vehicle = Vehicle::ROTORPY_CRAZYFLIE;

/// Why [`config`] has no configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    Vehicle(VehicleError),
    Design(DesignError),
    Controller(ConfigError),
}

/// q of the estimator's (E10) for RotorPy's motion capture ([`SensorNoise::ROTORPY`]) at
/// [`SAMPLE_TIME`], gravity 9.81 and the rule's U ([`DesignRule::DEFAULT`]'s
/// `unmodelled_snap`): what the schema derives (`quad_controller::estimator::
/// disturbance_density`, checked equal by this crate's tests: 10^(3/4)), written out because
/// its search runs the filter over 20 s of samples for each of its candidates, in software
/// `f64` on the microcontroller, at every start.
pub const DISTURBANCE_DENSITY: f64 = 5.623_413_251_903_491;

/// The controllers the MCU check runs: one vehicle and rule, two sources of the sliding
/// variables' derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setup {
    /// The rule's Levant differentiators on the measured x, y, z, ψ.
    Differentiators,
    /// The state and disturbance estimator on the measured position and velocity, RotorPy's
    /// motion-capture noise ([`SensorNoise::ROTORPY`]) and the vehicle's motor lag.
    Estimator,
}

impl Setup {
    /// Every setup, in the order the check runs them.
    pub const ALL: [Setup; 2] = [Setup::Differentiators, Setup::Estimator];

    /// What the lines add to the scalar's name (`f32`, `f32-estimator`).
    pub fn suffix(self) -> &'static str {
        match self {
            Setup::Differentiators => "",
            Setup::Estimator => "-estimator",
        }
    }

    /// The setup's configuration for [`CRAZYFLIE`] at [`SAMPLE_TIME`], validated.
    pub fn config(self) -> Result<ControllerConfig, Error> {
        CRAZYFLIE.validate().map_err(Error::Vehicle)?;
        let rule = DesignRule {
            sample_time: SAMPLE_TIME,
            ..DesignRule::DEFAULT
        };
        let mut config = design(&CRAZYFLIE.authority(), &rule).map_err(Error::Design)?;
        if self == Setup::Estimator {
            config.derivative_source = DerivativeSource::Estimator(EstimatorConfig {
                sensors: SensorNoise::ROTORPY,
                disturbance_density: DISTURBANCE_DENSITY,
                motor_time_constant: CRAZYFLIE.motor_time_constant,
                initial_disturbance: config.nominal.gravity,
            });
        }
        config.validate().map_err(Error::Controller)?;
        Ok(config)
    }
}

/// The configuration of [`Setup::Differentiators`].
pub fn config() -> Result<ControllerConfig, Error> {
    Setup::Differentiators.config()
}
