//! `quadflat.Vehicle`: the vehicle description `quad_controller::Vehicle` (the `[vehicle]` table
//! of a scenario file, key for key), validated on construction, with what the design rule reads
//! of it.

use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_controller::Vehicle;

use crate::tables::{from_dict, to_dict};

/// A quadrotor as the design rule and the allocation see it (`quad_controller::Vehicle`; the
/// `[vehicle]` table of scenarios/README.md, key for key).
///
/// Vehicle(**keys)
///
/// keys: mass [kg]; inertia [Ixx, Iyy, Izz] [kg m^2] (principal, model (1)); rotor_positions
///     (4 x 3) [m] in the body frame (x forward, z along the thrust); rotor_directions (4) +1/-1,
///     the sign of each rotor's reaction moment about z_B; thrust_curve [c2, c1]: a rotor's
///     thrust F = c2 w^2 + c1 w [N] at speed w [rad/s]; moment_curve [k2, k1]: its reaction
///     moment [N m]; rotor_speed_range [w_min, w_max] [rad/s]; motor_time_constant [s] (the
///     rotor speed's first-order response, spin-up); optional, with a physical default listed
///     in `defaults`: gravity (9.81 m/s^2), motor_time_constant_down (spin-down: the spin-up
///     constant), rotor_drag [k_d, k_z] (RotorPy's per-rotor drag -w diag(k_d, k_d, k_z) v: none).
///
/// Raises ValueError naming the key for a missing, unknown or invalid key, or a vehicle that
/// cannot hover (m g / 4 outside the rotors' thrust range) or whose rotors cannot produce every
/// torque. `Vehicle.from_rotorpy(quad_params)` builds one from RotorPy's dict.
#[pyclass(name = "Vehicle", module = "quadflat", frozen)]
pub struct PyVehicle {
    pub(crate) inner: Vehicle,
}

#[pymethods]
impl PyVehicle {
    #[new]
    #[pyo3(signature = (**keys))]
    fn new(py: Python<'_>, keys: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner = match keys {
            Some(keys) => parse(keys)?,
            None => parse(&PyDict::new(py))?,
        };
        Ok(PyVehicle { inner })
    }

    /// The description of RotorPy's `quad_params` dict, key for key
    /// (`quadflat.rotorpy.vehicle_from_rotorpy`, which documents the mapping).
    #[staticmethod]
    fn from_rotorpy<'py>(
        py: Python<'py>,
        quad_params: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        py.import("quadflat.rotorpy")?
            .getattr("vehicle_from_rotorpy")?
            .call1((quad_params,))
    }

    /// The description as a dict of its keys (those left to their default absent).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &self.inner)
    }

    /// The keys left to their physical default, with the value used.
    #[getter]
    fn defaults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (key, value) in self.inner.defaults() {
            d.set_item(key, value)?;
        }
        Ok(d)
    }

    /// The controller's model [m, g, Ixx, Iyy, Izz].
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.params().to_array())
    }

    /// Rotor speed at hover [rad/s] (4 F(w_h) = m g).
    #[getter]
    fn hover_speed(&self) -> f64 {
        self.inner.hover_speed()
    }

    /// [F(w_min), F(w_max)]: a rotor's thrust range [N].
    #[getter]
    fn rotor_thrust_range(&self) -> (f64, f64) {
        let [low, high] = self.inner.rotor_thrust_range();
        (low, high)
    }

    /// (4, 4): rows total thrust and body torques per unit thrust of each rotor (column) near
    /// hover, [1, y_r, -x_r, d_r M'(w_h)/F'(w_h)].
    #[getter]
    fn allocation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.inner.allocation().iter().map(|r| r.to_vec()).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// (torque [N m], angular acceleration [rad/s^2], snap [m/s^4]): the hover torque authority
    /// per body axis, tau_i / I_i, and g min(alpha_x, alpha_y) (the design rule's step 1).
    #[getter]
    fn authority(&self) -> ([f64; 3], [f64; 3], f64) {
        let a = self.inner.authority();
        (a.torque, a.angular_acceleration(), a.snap())
    }

    /// (d_xy, d_z) [1/s]: the rotor drag per unit mass at the hover rotor speed, 4 k_d w_h / m
    /// and 4 k_z w_h / m (the model of the drag_* flat maps).
    #[getter]
    fn rotor_drag(&self) -> (f64, f64) {
        let d = self.inner.rotor_drag();
        (d.horizontal, d.vertical)
    }

    fn __repr__(&self) -> String {
        format!("Vehicle({:?})", self.inner)
    }
}

/// A `Vehicle` or a dict of its keys, as the description.
pub fn vehicle_of(value: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
    if let Ok(v) = value.cast::<PyVehicle>() {
        return Ok(v.get().inner);
    }
    let dict = value.cast::<PyDict>().map_err(|_| {
        PyValueError::new_err("vehicle: expected a quadflat.Vehicle or a dict of its keys")
    })?;
    parse(dict)
}

/// The description of a dict of its keys, validated.
fn parse(keys: &Bound<'_, PyDict>) -> PyResult<Vehicle> {
    let vehicle: Vehicle = from_dict("vehicle", keys)?;
    vehicle
        .validate()
        .map_err(|e| PyValueError::new_err(format!("invalid [vehicle]: {e}")))?;
    Ok(vehicle)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVehicle>()
}
