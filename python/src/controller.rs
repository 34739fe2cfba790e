//! `quadflat.Controller`: `quad_controller::Controller` configured from a `[controller]` table
//! through the scenario files' own parser, its commands, and `ControlError`.

use numpy::PyArray1;
use numpy::PyArray2;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quad_controller::estimator::Estimator;
use quad_controller::schema::{self, ActuatorTable, ControllerTable, ScalarName};
use quad_controller::{Command, Controller, Diagnostics, Params, Real};

use crate::arrays::Rows;
use crate::tables::{from_dict, to_dict};
use crate::vehicle::vehicle_of;

create_exception!(
    quadflat,
    ControlError,
    PyRuntimeError,
    "The controller produced no command: the Rust `quad_controller::ControlError`'s text (stepped \
     before reset, a non-finite input or result, a thrust or tilt outside the flat maps' domain)."
);

fn point<const N: usize>(name: &'static str, value: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let rows = Rows::extract(name, N, value, false)?;
    let data = rows.data();
    Ok(core::array::from_fn(|i| data[i]))
}

/// The flatness-based HOSM controller of `quad-controller` (Bascetta & Incremona, ECC 2021,
/// Section III-B and IV).
///
/// Controller(config=None, params=None, actuators=None, vehicle=None)
///
/// config: the keys of a scenario file's `[controller]` table (scenarios/README.md; the schema
///     of `quad_controller::schema`). Explicit: linearization ("feedback" | "feedforward"),
///     sample_time [s], position_law ("nested" | "quasi_continuous"), gains [g1..g4],
///     time_scales [4], derivative_source ("model" | "differentiator" | "estimator": the
///     state and disturbance Kalman filter, its keys in the dict estimator: sensor noise
///     densities and rates, accelerometer_noise_density, disturbance_snap, motor_time_constant),
///     differentiator_lipschitz [4], differentiator_input ("none" | "model": the
///     differentiators told the law's v as the known x'''', psi''), disturbance_bandwidth
///     (rad/s, with derivative_source = "model": a disturbance observer's estimate of the
///     unmodelled acceleration added to s''), feedforward ("reference" | "reference_rate"),
///     rotor_drag [d_xy, d_z] (1/s: the controller's model with linear rotor drag, the drag_*
///     flat maps; absent: model (1)), scalar ("f64" | "f32": Controller<f32>, its inputs rounded
///     to f32 at each call, its command widened back); missing keys take the paper's values. Or
///     design = "authority" with a `vehicle`: issue 8's design rule, whose constants are keys
///     too (quadflat.design.DEFAULTS). A value None leaves its key unset; unknown keys are
///     rejected with the same error text as in a file.
/// params: the controller's model [m, g, Ixx, Iyy, Izz] (kg, m/s^2, kg m^2) of an explicit
///     config; default the paper's Table I with g = 9.81. Not with a vehicle (its m, g, I are
///     the model).
/// actuators: the keys of an `[actuators]` table (rotor allocation with limits, plus layout
///     u2 = [L(F2 - F4), L(F3 - F1), k(F1 + F3 - F2 - F4)]); None: no allocation.
/// vehicle: a quadflat.Vehicle (or a dict of its keys), with design = "authority".
///
/// Raises ValueError with the scenario parser's message for an invalid configuration.
/// Call reset(t, chi, jet) once, then step(t, chi, jet) every sample_time seconds.
#[pyclass(name = "Controller", module = "quadflat")]
pub struct PyController {
    inner: Scalar,
}

/// The controller in the scalar of its table's `scalar` key.
enum Scalar {
    Double(Box<Controller<f64>>),
    /// `Controller<f32>`: its inputs rounded to f32 at the call, its command widened back.
    Single(Box<Controller<f32>>),
}

impl Scalar {
    fn config(&self) -> &quad_controller::ControllerConfig {
        match self {
            Scalar::Double(c) => c.config(),
            Scalar::Single(c) => c.config(),
        }
    }
}

/// `x` rounded to f32 (the f32 controller's boundary).
fn single(x: f64) -> f32 {
    x as f32
}

fn control_error(error: quad_controller::ControlError) -> PyErr {
    ControlError::new_err(error.to_string())
}

fn value_error(error: impl ToString) -> PyErr {
    PyValueError::new_err(error.to_string())
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (config = None, params = None, actuators = None, vehicle = None))]
    fn new(
        config: Option<&Bound<'_, PyDict>>,
        params: Option<&Bound<'_, PyAny>>,
        actuators: Option<&Bound<'_, PyDict>>,
        vehicle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let table: ControllerTable = match config {
            Some(c) => from_dict("controller", c)?,
            None => ControllerTable::default(),
        };
        let scalar = table.scalar.unwrap_or_default();
        if table.preflight.is_some() {
            return Err(PyValueError::new_err(
                "controller.preflight: read by quadsim, which has the whole reference; here                  check_sampled_reference checks one (HosmController.for_reference(check=...))",
            ));
        }
        let vehicle = vehicle.map(vehicle_of).transpose()?;
        let nominal = match (params, &vehicle) {
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err(
                    "give params or a vehicle, not both (the vehicle's m, g, I are the model)",
                ))
            }
            (Some(p), None) => {
                let [mass, gravity, ixx, iyy, izz] = point::<5>("params", p)?;
                let params = Params {
                    mass,
                    gravity,
                    inertia: [ixx, iyy, izz],
                };
                schema::checked_params("nominal", params).map_err(value_error)?
            }
            (None, Some(v)) => v.params(),
            (None, None) => Params::PAPER,
        };
        let allocation = actuators
            .map(|a| {
                let table: ActuatorTable = from_dict("actuators", a)?;
                schema::resolve_actuators(table).map_err(value_error)
            })
            .transpose()?;
        let config =
            schema::resolve(table, vehicle.as_ref(), nominal, allocation).map_err(value_error)?;
        let inner = match scalar {
            ScalarName::F64 => {
                Scalar::Double(Box::new(Controller::new(config).map_err(value_error)?))
            }
            ScalarName::F32 => {
                Scalar::Single(Box::new(Controller::try_from(config).map_err(value_error)?))
            }
        };
        Ok(PyController { inner })
    }

    /// The resolved configuration as an explicit `[controller]` table (the keys a file would
    /// give for it: with design = "authority", what the rule set), or None for one those keys
    /// cannot express (e.g. with an allocation).
    fn explicit_config<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let scalar = match self.inner {
            Scalar::Double(_) => None,
            Scalar::Single(_) => Some(ScalarName::F32),
        };
        ControllerTable::explicit(self.inner.config())
            .map(|t| to_dict(py, &ControllerTable { scalar, ..t }))
            .transpose()
    }

    /// The scalar the controller computes in: "f64" or "f32" (its inputs rounded to f32).
    #[getter]
    fn scalar(&self) -> &'static str {
        match self.inner {
            Scalar::Double(_) => ScalarName::F64.name(),
            Scalar::Single(_) => ScalarName::F32.name(),
        }
    }

    /// Ts [s]: the controller must be stepped every sample_time seconds.
    #[getter]
    fn sample_time(&self) -> f64 {
        self.inner.config().sample_time
    }

    /// The controller's model [m, g, Ixx, Iyy, Izz].
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.config().nominal.to_array())
    }

    /// Whether the rotor allocation is on (then commands carry rotor_thrusts).
    #[getter]
    fn allocation(&self) -> bool {
        self.inner.config().allocation.is_some()
    }

    /// The configuration as Rust prints it (every resolved value).
    fn __repr__(&self) -> String {
        format!("Controller({:?})", self.inner.config())
    }

    /// Initialise the dynamic extension (xi = u1*, xi_dot = u1_dot* of the reference) and, with
    /// the differentiator source, the estimates, at time t [s], state chi (12) and reference jet
    /// (18). Raises ValueError for a wrong shape, ControlError if the controller refuses.
    #[pyo3(signature = (t, chi, jet))]
    fn reset(&mut self, t: f64, chi: &Bound<'_, PyAny>, jet: &Bound<'_, PyAny>) -> PyResult<()> {
        let chi = point::<12>("chi", chi)?;
        let jet = point::<18>("jet", jet)?;
        match &mut self.inner {
            Scalar::Double(c) => c.reset(t, &chi, &jet),
            Scalar::Single(c) => c.reset(single(t), &chi.map(single), &jet.map(single)),
        }
        .map_err(control_error)
    }

    /// Whether the controller can fly the reference sample ``jet`` (18): raises ControlError
    /// when it is outside the flat maps' domain or beyond the design's ``reference_bounds``
    /// (``quad_controller::feasibility``: snap, thrust, torque, the torque at its attitude),
    /// with the quantity, its value and its limit in the message. Changes nothing; for a whole
    /// reference before flying, ``check_sampled_reference``.
    #[pyo3(signature = (jet))]
    fn check_reference(&self, jet: &Bound<'_, PyAny>) -> PyResult<()> {
        let jet = point::<18>("jet", jet)?;
        match &self.inner {
            Scalar::Double(c) => c.check_reference(&jet),
            Scalar::Single(c) => c.check_reference(&jet.map(single)),
        }
        .map_err(control_error)
    }

    /// The whole reference ``jets`` ((N, 18): the jets at t = 0, Ts, 2 Ts, ..., Ts this
    /// controller's sample time) checked before flying
    /// (``quad_controller::feasibility::check_sampled_reference``): each sample as
    /// ``check_reference`` does (the torque at the reference's attitude with the sliding term's
    /// most included) and each pair of consecutive samples against the lag bound, (tau + Ts)
    /// |x*^(5)| <= A and (tau + Ts) |d psi''/dt| <= gamma_4. Returns None, or (t, reason) for
    /// the first sample refused. Changes nothing; ValueError for a wrong shape.
    #[pyo3(signature = (jets))]
    fn check_sampled_reference(&self, jets: &Bound<'_, PyAny>) -> PyResult<Option<(f64, String)>> {
        let rows = Rows::extract("jets", 18, jets, true)?;
        let samples = rows
            .data()
            .chunks_exact(18)
            .map(|c| core::array::from_fn::<f64, 18, _>(|i| c[i]));
        let refused = match &self.inner {
            Scalar::Double(c) => quad_controller::check_sampled_reference(c, samples),
            Scalar::Single(c) => {
                quad_controller::check_sampled_reference(c, samples.map(|j| j.map(single)))
            }
        };
        Ok(refused.err().map(|r| (r.t, r.error.to_string())))
    }

    /// An accelerometer sample: the specific force f (3) [m/s^2] in the body frame measured at
    /// the sample of the last step (or of the reset, before the first step), for the estimator
    /// (derivative_source = "estimator" with estimator.accelerometer_noise_density); the next
    /// step uses it, a second call before that step replaces it. Raises ValueError for a wrong
    /// shape, ControlError before a reset, without such an estimator, or for a non-finite f (the
    /// controller is then unchanged).
    #[pyo3(signature = (f))]
    fn accelerometer(&mut self, f: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = point::<3>("f", f)?;
        match &mut self.inner {
            Scalar::Double(c) => c.accelerometer(&f),
            Scalar::Single(c) => c.accelerometer(&f.map(single)),
        }
        .map_err(control_error)
    }

    /// The estimator's state after the last step or reset (derivative_source = "estimator"),
    /// else None: a dict of numpy arrays position, velocity, disturbance, disturbance_rate (3
    /// each, world frame x, y, z: p^, v^, d^, r^ of quad_controller::estimator) and covariance
    /// (4x4, of each axis's [p, v, d, r], shared by the axes).
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let estimate = match &self.inner {
            Scalar::Double(c) => c.estimate().map(widened),
            Scalar::Single(c) => c.estimate().map(widened),
        };
        let Some((axes, covariance)) = estimate else {
            return Ok(None);
        };
        let out = PyDict::new(py);
        for (k, name) in ["position", "velocity", "disturbance", "disturbance_rate"]
            .into_iter()
            .enumerate()
        {
            let values: [f64; 3] = core::array::from_fn(|c| axes[c][k]);
            out.set_item(name, PyArray1::from_slice(py, &values))?;
        }
        let rows: Vec<Vec<f64>> = covariance.iter().map(|r| r.to_vec()).collect();
        out.set_item(
            "covariance",
            PyArray2::from_vec2(py, &rows).map_err(value_error)?,
        )?;
        Ok(Some(out))
    }

    /// One sample at time t [s]: measured state chi (12), reference jet (18) -> Command (apply it
    /// during the next sample_time). On ControlError the controller's state is unchanged.
    #[pyo3(signature = (t, chi, jet))]
    fn step(
        &mut self,
        t: f64,
        chi: &Bound<'_, PyAny>,
        jet: &Bound<'_, PyAny>,
    ) -> PyResult<PyCommand> {
        let chi = point::<12>("chi", chi)?;
        let jet = point::<18>("jet", jet)?;
        match &mut self.inner {
            Scalar::Double(c) => c.step(t, &chi, &jet),
            Scalar::Single(c) => c
                .step(single(t), &chi.map(single), &jet.map(single))
                .map(|command| command.to_f64()),
        }
        .map(|command| PyCommand { command })
        .map_err(control_error)
    }
}

/// An estimate's [p̂, v̂, d̂, r̂] per axis and covariance in `f64` (an `f32` one widened exactly).
fn widened<R: Real>(e: &Estimator<R>) -> ([[f64; 4]; 3], [[f64; 4]; 4]) {
    (
        e.axes().map(|a| a.map(R::to_f64)),
        e.covariance().map(|r| r.map(R::to_f64)),
    )
}

/// What to apply during the next sample: u1 [N], u2 [N m] (body torques), rotor_thrusts [N]
/// (F1..F4, None without allocation), saturated (the allocation clipped the request),
/// diagnostics (internal signals).
#[pyclass(name = "Command", module = "quadflat", frozen)]
pub struct PyCommand {
    command: Command,
}

#[pymethods]
impl PyCommand {
    /// Total thrust u1 [N] (xi at the start of the sample, after allocation clipping).
    #[getter]
    fn u1(&self) -> f64 {
        self.command.u1
    }

    /// Body torques u2 [N m] from Eq. (7) (after allocation clipping).
    #[getter]
    fn u2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.command.u2)
    }

    /// Rotor thrusts F1..F4 [N] if the allocation is on, else None.
    #[getter]
    fn rotor_thrusts<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.command
            .rotor_thrusts
            .map(|f| PyArray1::from_slice(py, &f))
    }

    /// Whether the allocation clipped the request.
    #[getter]
    fn saturated(&self) -> bool {
        self.command.saturated
    }

    /// The first of the design's reference bounds the sample's reference exceeds, as the
    /// message ``check_reference`` would raise, or None (within them, or no bounds).
    #[getter]
    fn reference_excess(&self) -> Option<String> {
        self.command.reference_excess.map(|e| e.to_string())
    }

    /// Internal signals of the sample.
    #[getter]
    fn diagnostics(&self) -> PyDiagnostics {
        PyDiagnostics {
            diagnostics: self.command.diagnostics,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Command(u1={:?}, u2={:?}, rotor_thrusts={:?}, saturated={})",
            self.command.u1,
            self.command.u2,
            self.command.rotor_thrusts,
            if self.command.saturated {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// Internal signals of one sample: z (14, the state the linearizing law used), sliding (4x4:
/// s, s', s'', s''' per channel x, y, z, psi), v (4, Eq. 10), xi, xi_dot (at the start of the
/// sample) and xi_ddot (held over it).
#[pyclass(name = "Diagnostics", module = "quadflat", frozen)]
pub struct PyDiagnostics {
    diagnostics: Diagnostics,
}

#[pymethods]
impl PyDiagnostics {
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.diagnostics.z)
    }

    #[getter]
    fn sliding<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self
            .diagnostics
            .sliding
            .iter()
            .map(|r| r.to_vec())
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.diagnostics.v)
    }

    #[getter]
    fn xi(&self) -> f64 {
        self.diagnostics.xi
    }

    #[getter]
    fn xi_dot(&self) -> f64 {
        self.diagnostics.xi_dot
    }

    #[getter]
    fn xi_ddot(&self) -> f64 {
        self.diagnostics.xi_ddot
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyCommand>()?;
    m.add_class::<PyDiagnostics>()?;
    m.add("ControlError", m.py().get_type::<ControlError>())?;
    Ok(())
}
