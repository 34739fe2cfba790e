//! `quadflat._native.design_config` / `authority_rates`: the design rule of issue 8
//! (`quad_controller::design`) for `quadflat.design`, which reads RotorPy's `quad_params` into
//! the authority and keeps the option names and defaults.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_controller::{
    design, DerivativeSource, DesignRule, FeedforwardSource, Linearization, Params, PositionLaw,
    VehicleAuthority,
};

fn choice<T: Copy>(name: &str, value: &str, options: &[(&str, T)]) -> PyResult<T> {
    options
        .iter()
        .find(|(n, _)| *n == value)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            PyValueError::new_err(format!("{name} = {value:?}: expected one of {names:?}"))
        })
}

/// `(α, snap)`: angular acceleration authority per axis and snap authority of the horizontal
/// channels (rule step 1, `VehicleAuthority::angular_acceleration`, `::snap`).
#[pyfunction]
fn authority_rates(gravity: f64, inertia: [f64; 3], torque: [f64; 3]) -> ([f64; 3], f64) {
    let v = VehicleAuthority {
        params: Params {
            mass: 1.0,
            gravity,
            inertia,
        },
        torque,
        motor_time_constant: 0.0,
        rotor_thrust: None,
    };
    (v.angular_acceleration(), v.snap())
}

/// The `[controller]` table of the rule (the keys `quadflat.design.design_config` returns).
#[pyfunction]
#[pyo3(signature = (
    *, mass, gravity, inertia, torque, motor_time_constant, sample_time, linearization,
    derivative_source, position_law, feedforward, authority_fraction, yaw_authority_fraction,
    lag_accuracy, yaw_lag_accuracy, normalized_gain, snap_bound, differentiator_input,
    unmodelled_snap, lag_compensation, rotor_thrust = None, disturbance_bandwidth = None
))]
#[allow(clippy::too_many_arguments)]
fn design_config<'py>(
    py: Python<'py>,
    mass: f64,
    gravity: f64,
    inertia: [f64; 3],
    torque: [f64; 3],
    motor_time_constant: f64,
    sample_time: f64,
    linearization: &str,
    derivative_source: &str,
    position_law: &str,
    feedforward: &str,
    authority_fraction: f64,
    yaw_authority_fraction: f64,
    lag_accuracy: f64,
    yaw_lag_accuracy: f64,
    normalized_gain: f64,
    snap_bound: f64,
    differentiator_input: &str,
    unmodelled_snap: f64,
    lag_compensation: bool,
    rotor_thrust: Option<[f64; 2]>,
    disturbance_bandwidth: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let rule = DesignRule {
        sample_time,
        linearization: choice(
            "linearization",
            linearization,
            &[
                ("feedback", Linearization::Feedback),
                ("feedforward", Linearization::Feedforward),
            ],
        )?,
        differentiator: choice(
            "derivative_source",
            derivative_source,
            &[("differentiator", true), ("model", false)],
        )?,
        model_aided: choice(
            "differentiator_input",
            differentiator_input,
            &[("none", false), ("model", true)],
        )?,
        unmodelled_snap,
        disturbance_bandwidth,
        position_law: choice(
            "position_law",
            position_law,
            &[
                ("quasi_continuous", PositionLaw::QuasiContinuous),
                ("nested", PositionLaw::Nested),
            ],
        )?,
        feedforward: choice(
            "feedforward",
            feedforward,
            &[
                ("reference", FeedforwardSource::Reference),
                ("reference_rate", FeedforwardSource::ReferenceRate),
            ],
        )?,
        authority_fraction,
        yaw_authority_fraction,
        lag_accuracy,
        yaw_lag_accuracy,
        normalized_gain,
        snap_bound,
        lag_compensation,
    };
    let vehicle = VehicleAuthority {
        params: Params {
            mass,
            gravity,
            inertia,
        },
        torque,
        motor_time_constant,
        rotor_thrust,
    };
    let c = design(&vehicle, &rule).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let table = PyDict::new(py);
    table.set_item("linearization", linearization)?;
    table.set_item("sample_time", c.sample_time)?;
    table.set_item("position_law", position_law)?;
    table.set_item("gains", c.hosm.gains.to_vec())?;
    table.set_item("time_scales", c.hosm.time_scales.to_vec())?;
    table.set_item("derivative_source", derivative_source)?;
    if let DerivativeSource::Differentiator(d) = c.derivative_source {
        table.set_item("differentiator_lipschitz", d.lipschitz.to_vec())?;
        if d.model_input {
            table.set_item("differentiator_input", "model")?;
        }
    }
    if let Some(w) = c.disturbance_bandwidth {
        table.set_item("disturbance_bandwidth", w)?;
    }
    table.set_item("feedforward", c.feedforward.name())?;
    if let Some(lag) = c.motor_lag {
        table.set_item(
            "motor_lag",
            vec![lag.time_constant, lag.compensated_time_constant],
        )?;
    }
    if let Some(range) = c.thrust_range {
        table.set_item("thrust_range", range.to_vec())?;
    }
    if let Some(b) = c.reference_bounds {
        let bounds = PyDict::new(py);
        bounds.set_item("snap", b.snap)?;
        if let Some(range) = b.rotor_thrust {
            bounds.set_item("rotor_thrust", range.to_vec())?;
        }
        bounds.set_item("torque_arm", b.torque_arm.to_vec())?;
        bounds.set_item("torque_reserve", b.torque_reserve.to_vec())?;
        table.set_item("reference_bounds", bounds)?;
    }
    Ok(table)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(authority_rates, m)?)?;
    m.add_function(wrap_pyfunction!(design_config, m)?)?;
    Ok(())
}
