//! `quadflat._native.LagCompensator` and `rotor_speeds`: the actuator stage of issue 20
//! (`quad_controller::lag`, `quad_controller::thrust_curve`) for `quadflat.rotorpy`, which reads
//! RotorPy's rotor geometry and limits and drives the rotor speeds through them.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use quad_controller::lag::CHANNELS;
use quad_controller::{LagCompensator, MotorLag, ThrustCurve};

/// The motor-lag compensator of `quad_controller::lag` on four actuator channels (rotor speeds).
///
/// LagCompensator(time_constant, compensated_time_constant, sample_time, applied)
///
/// time_constant: the motors' first-order lag tau [s] (> 0); compensated_time_constant: the
/// time constant tau_c in [0, tau] they should show; sample_time: Ts [s] (> 0), the command is
/// held over each sample; applied: (4,) the actuators' values now. Raises ValueError naming an
/// invalid argument.
#[pyclass(name = "LagCompensator", module = "quadflat")]
pub struct PyLagCompensator {
    inner: LagCompensator,
}

fn four(name: &str, values: Vec<f64>) -> PyResult<[f64; CHANNELS]> {
    values.try_into().map_err(|v: Vec<f64>| {
        PyValueError::new_err(format!(
            "{name}: expected {CHANNELS} values, got {}",
            v.len()
        ))
    })
}

#[pymethods]
impl PyLagCompensator {
    #[new]
    fn new(
        time_constant: f64,
        compensated_time_constant: f64,
        sample_time: f64,
        applied: Vec<f64>,
    ) -> PyResult<Self> {
        let lag = MotorLag {
            time_constant,
            compensated_time_constant,
        };
        lag.validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if !(sample_time.is_finite() && sample_time > 0.0) {
            return Err(PyValueError::new_err(format!(
                "sample_time = {sample_time}: expected a finite value > 0"
            )));
        }
        let applied = four("applied", applied)?;
        if applied.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err("applied: expected finite values"));
        }
        Ok(PyLagCompensator {
            inner: LagCompensator::new(&lag, sample_time, applied),
        })
    }

    /// (4,) the actuators' values now, as predicted from the commands so far.
    #[getter]
    fn predicted<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.predicted())
    }

    /// The command for the next sample: ``(command (4,), saturated (4 bools))``. ``desired``:
    /// the values the actuators should follow; ``low``, ``high``: the limits; ``measured``: the
    /// actuators' measured values now (else the prediction is used).
    #[pyo3(signature = (desired, low, high, measured = None))]
    fn command<'py>(
        &mut self,
        py: Python<'py>,
        desired: Vec<f64>,
        low: Vec<f64>,
        high: Vec<f64>,
        measured: Option<Vec<f64>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<bool>)> {
        let desired = four("desired", desired)?;
        let (low, high) = (four("low", low)?, four("high", high)?);
        let measured = measured.map(|m| four("measured", m)).transpose()?;
        let values = desired.iter().chain(&low).chain(&high);
        if values.chain(measured.iter().flatten()).any(|v| v.is_nan()) {
            return Err(PyValueError::new_err("LagCompensator.command: NaN input"));
        }
        if (0..CHANNELS).any(|i| low[i] > high[i]) {
            return Err(PyValueError::new_err(format!(
                "LagCompensator.command: limits low {low:?} above high {high:?}"
            )));
        }
        let limits = core::array::from_fn(|i| [low[i], high[i]]);
        let out = self.inner.command(&desired, measured.as_ref(), &limits);
        Ok((
            PyArray1::from_slice(py, &out.command),
            out.saturated.to_vec(),
        ))
    }
}

/// Rotor speeds [rad/s] for rotor thrusts [N] through the thrust curve F = k2 w^2 + k1 w
/// (``quad_controller::thrust_curve``: the exact inverse; RotorPy's signed square root for
/// k1 = 0), clipped to [speed_min, speed_max] (infinite limits: unclipped): ``(speeds (4,),
/// saturated (4 bools))``.
#[pyfunction]
#[pyo3(signature = (thrusts, quadratic, speed_min, speed_max, linear = 0.0))]
fn rotor_speeds<'py>(
    py: Python<'py>,
    thrusts: Vec<f64>,
    quadratic: f64,
    speed_min: f64,
    speed_max: f64,
    linear: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<bool>)> {
    if !(quadratic.is_finite() && quadratic > 0.0) {
        return Err(PyValueError::new_err(format!(
            "quadratic = {quadratic}: expected a finite value > 0"
        )));
    }
    if !(linear.is_finite() && linear >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "linear = {linear}: expected a finite value >= 0"
        )));
    }
    if speed_min.is_nan() || speed_max.is_nan() || speed_min > speed_max {
        return Err(PyValueError::new_err(format!(
            "speed limits [{speed_min}, {speed_max}]: expected min <= max (infinite: unclipped)"
        )));
    }
    let thrusts = four("thrusts", thrusts)?;
    if thrusts.iter().any(|f| f.is_nan()) {
        return Err(PyValueError::new_err("rotor_speeds: NaN thrust"));
    }
    let curve = ThrustCurve { quadratic, linear };
    let commands = thrusts.map(|f| curve.speed_within(f, [speed_min, speed_max]));
    Ok((
        PyArray1::from_slice(py, &commands.map(|c| c.speed)),
        commands.iter().map(|c| c.saturated).collect(),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLagCompensator>()?;
    m.add_function(wrap_pyfunction!(rotor_speeds, m)?)?;
    Ok(())
}
