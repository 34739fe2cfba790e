//! The controller of the MCU check: the Crazyflie 2.x of RotorPy (`crazyflie_params.py`) under
//! issue 8's design rule ([`quad_controller::design`]) at the firmware's attitude rate, 500 Hz —
//! the paper's feedback linearization (Fig. 2) with the quasi-continuous position law and Levant
//! differentiators on the measured x, y, z, ψ (the rule's defaults, [`DesignRule::DEFAULT`]).
use quad_controller::vehicle::{SpeedCurve, Vehicle};
use quad_controller::{
    design, ConfigError, ControllerConfig, DesignError, DesignRule, VehicleError,
};

/// The Crazyflie firmware's controller rate (`ATTITUDE_RATE` = 500 Hz) as the sample time \[s\].
pub const SAMPLE_TIME: f64 = 2e-3;

/// RotorPy's arm length of the Crazyflie, `d` \[m\].
const ARM: f64 = 0.043;
/// RotorPy's `0.70710678118` (the X layout's cos 45°), as RotorPy writes it (not 1/√2 exactly).
#[allow(clippy::approx_constant)]
const DIAGONAL: f64 = 0.707_106_781_18;

/// RotorPy's `rotorpy/vehicles/crazyflie_params.py` (RotorPy 3.0.0), key for key as
/// `quadflat.rotorpy.vehicle_from_rotorpy` reads it: mass, Ixx, Iyy, Izz, `rotor_pos` r1..r4,
/// `rotor_directions`, `k_eta`, `k_m` (no linear term), `rotor_speed_min`/`_max`, `tau_m`,
/// `k_d`, `k_z`; gravity 9.81.
pub const CRAZYFLIE: Vehicle = Vehicle {
    mass: 0.03,
    gravity: Some(9.81),
    inertia: [1.43e-5, 1.43e-5, 2.89e-5],
    rotor_positions: [
        [ARM * DIAGONAL, ARM * DIAGONAL, 0.0],
        [ARM * DIAGONAL, -ARM * DIAGONAL, 0.0],
        [-ARM * DIAGONAL, -ARM * DIAGONAL, 0.0],
        [-ARM * DIAGONAL, ARM * DIAGONAL, 0.0],
    ],
    rotor_directions: [1.0, -1.0, 1.0, -1.0],
    thrust_curve: SpeedCurve {
        quadratic: 2.3e-8,
        linear: 0.0,
    },
    moment_curve: SpeedCurve {
        quadratic: 7.8e-10,
        linear: 0.0,
    },
    rotor_speed_range: [0.0, 2500.0],
    motor_time_constant: 0.072,
    motor_time_constant_down: None,
    rotor_drag: Some([10.2506e-7, 7.553e-7]),
};

/// Why [`config`] has no configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    Vehicle(VehicleError),
    Design(DesignError),
    Controller(ConfigError),
}

/// The rule's configuration for [`CRAZYFLIE`] at [`SAMPLE_TIME`], validated.
pub fn config() -> Result<ControllerConfig, Error> {
    CRAZYFLIE.validate().map_err(Error::Vehicle)?;
    let rule = DesignRule {
        sample_time: SAMPLE_TIME,
        ..DesignRule::DEFAULT
    };
    let config = design(&CRAZYFLIE.authority(), &rule).map_err(Error::Design)?;
    config.validate().map_err(Error::Controller)?;
    Ok(config)
}
