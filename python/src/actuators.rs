//! `quadflat._native.LagCompensator`: the motor-lag compensator of issue 20
//! (`quad_controller::lag`) for `quadflat.rotorpy`, which drives RotorPy's rotor speeds through
//! it.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use quad_controller::lag::CHANNELS;
use quad_controller::{LagCompensator, MotorLag};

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

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLagCompensator>()
}
