//! Conversion of Python inputs to f64 rows, with errors that name the argument.
//!
//! Anything `numpy.asarray` turns into an array of a dtype numpy casts to float64 safely
//! (`numpy.can_cast(dtype, float64, "safe")`: bool, integers, float16/32/64) is accepted, in any
//! memory layout — C or Fortran order, transposed, strided, negatively strided, broadcast (zero
//! strides), a fancy-index selection — and read in logical (row-major) order: the data are
//! borrowed when the array is C-contiguous and copied in logical order otherwise. Complex,
//! object, string and other dtypes are refused with a ValueError: numpy would drop an imaginary
//! part with only a warning, and call `float()` on arbitrary objects; so is a masked array with
//! masked values (whose hidden data `asarray` would read).

use numpy::{
    PyArrayDescr, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One input argument as row-major f64 data: a single point (`rows == None`, `size` values) or a
/// batch of `rows` points.
pub struct Rows<'py> {
    pub name: &'static str,
    pub size: usize,
    pub rows: Option<usize>,
    array: PyReadonlyArrayDyn<'py, f64>,
    /// A row-major copy when the array is not C-contiguous.
    copy: Option<Vec<f64>>,
}

fn shape_text(shape: &[usize]) -> String {
    let items: Vec<String> = shape.iter().map(ToString::to_string).collect();
    if items.len() == 1 {
        format!("({},)", items[0])
    } else {
        format!("({})", items.join(", "))
    }
}

/// `value` as a float64 numpy array, if its dtype casts to float64 safely.
fn float64_array<'py>(
    name: &str,
    value: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = value.py();
    let numpy = py.import("numpy")?;
    let not_numbers =
        |e: PyErr| PyValueError::new_err(format!("{name}: expected an array of numbers ({e})"));
    // `asarray` would read a masked array's hidden values as if they were data.
    let ma = numpy.getattr("ma")?;
    if ma.call_method1("isMaskedArray", (value,))?.is_truthy()?
        && ma
            .call_method1("getmaskarray", (value,))?
            .call_method0("any")?
            .is_truthy()?
    {
        return Err(PyValueError::new_err(format!(
            "{name}: a masked array with masked values refused (fill them first, e.g. \
             `.filled(...)`)"
        )));
    }
    let array = numpy
        .call_method1("asarray", (value,))
        .map_err(not_numbers)?;
    let array = array
        .cast_into::<PyUntypedArray>()
        .map_err(|e| not_numbers(e.into()))?;
    let dtype = array.dtype();
    let float64 = PyArrayDescr::of::<f64>(py);
    let dtype_name = dtype
        .str()
        .map_or_else(|_| "?".to_string(), |s| s.to_string());
    let refused = |what: &str, hint: &str| {
        PyValueError::new_err(format!(
            "{name}: {what} (dtype {dtype_name}) refused: expected real numbers of a dtype \
             numpy casts to float64 safely (bool, integers, float16/32/64){hint}"
        ))
    };
    match dtype.kind() {
        b'c' => {
            return Err(refused(
                "complex values",
                "; pass `.real` to drop the imaginary part explicitly",
            ))
        }
        b'O' => return Err(refused("an array of Python objects", "")),
        _ => {}
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("casting", "safe")?;
    let safe: bool = numpy
        .call_method("can_cast", (&dtype, &float64), Some(&kwargs))?
        .extract()?;
    if !safe {
        return Err(refused(
            "values that numpy does not cast to float64 safely",
            "",
        ));
    }
    numpy
        .call_method1("asarray", (array, float64))?
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|e| not_numbers(e.into()))
}

impl<'py> Rows<'py> {
    /// Converts `value` (module documentation) and checks its shape: `(size,)` or, if `batch`
    /// is allowed, `(N, size)`; for `size == 1`, `()` or `(N,)`.
    pub fn extract(
        name: &'static str,
        size: usize,
        value: &Bound<'py, PyAny>,
        batch: bool,
    ) -> PyResult<Self> {
        let array = float64_array(name, value)?.readonly();
        let shape = array.shape().to_vec();
        // A scalar port is a 0-d value or, batched, a 1-D array of N values.
        let expected = match (size, batch) {
            (1, true) => "() or (N,)".to_string(),
            (1, false) => "()".to_string(),
            (_, true) => format!("({size},) or (N, {size})"),
            (_, false) => format!("({size},)"),
        };
        let rows = match (size, shape.as_slice()) {
            (1, []) => None,
            (1, [n]) if batch => Some(*n),
            (_, [n]) if *n == size && size > 1 => None,
            (_, [n, m]) if batch && *m == size && size > 1 => Some(*n),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{name}: expected shape {expected}, got {}",
                    shape_text(&shape)
                )))
            }
        };
        // Borrowed only in standard (C, row-major) layout; otherwise copied in logical order
        // (numpy's own `is_contiguous` also accepts Fortran order, whose memory order is not
        // the logical one).
        let view = array.as_array();
        let copy = match view.to_slice() {
            Some(_) => None,
            None => Some(view.iter().copied().collect()),
        };
        let rows = Rows {
            name,
            size,
            rows,
            array,
            copy,
        };
        Ok(rows)
    }

    /// All values, row-major.
    pub fn data(&self) -> &[f64] {
        match &self.copy {
            Some(copy) => copy,
            None => self.array.as_array().to_slice().unwrap_or(&[]),
        }
    }

    /// ValueError naming the first non-finite value, if any.
    pub fn check_finite(&self) -> PyResult<()> {
        let data = self.data();
        match data.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(PyValueError::new_err(format!(
                "{}: non-finite value {} at {}",
                self.name,
                data[k],
                self.index_text(k)
            ))),
        }
    }

    /// `name[j]` or `name[i, j]` for flat index `k`.
    pub fn index_text(&self, k: usize) -> String {
        match self.rows {
            None => format!("{}[{k}]", self.name),
            Some(_) => format!("{}[{}, {}]", self.name, k / self.size, k % self.size),
        }
    }
}
