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
use pyo3::sync::PyOnceLock;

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

/// numpy's `asarray`, `ma.isMaskedArray` and `ma.getmaskarray`, imported once.
static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static IS_MASKED: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
static GET_MASK: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// Whether numpy casts values of `dtype` to float64 with `casting="safe"`: bool, signed and
/// unsigned integers, floats of at most 64 bits (`numpy.can_cast`'s table for the built-in
/// dtypes; float128, complex, object, strings, dates, structured and void are not).
fn casts_safely(dtype: &Bound<'_, PyArrayDescr>) -> bool {
    match dtype.kind() {
        b'b' | b'i' | b'u' => true,
        b'f' => dtype.itemsize() <= 8,
        _ => false,
    }
}

/// `value` as a float64 numpy array, if its dtype casts to float64 safely (module
/// documentation). An exact ndarray of native float64 is taken as it is, without a Python call.
fn float64_array<'py>(
    name: &str,
    value: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = value.py();
    let float64 = PyArrayDescr::of::<f64>(py);
    if value.is_exact_instance_of::<PyUntypedArray>() {
        if let Ok(array) = value.cast::<PyArrayDyn<f64>>() {
            if array.dtype().is_equiv_to(&float64) {
                return Ok(array.clone());
            }
        }
    }
    let not_numbers =
        |e: PyErr| PyValueError::new_err(format!("{name}: expected an array of numbers ({e})"));
    // `asarray` would read a masked array's hidden values as if they were data.
    if value.is_instance_of::<PyUntypedArray>() {
        let masked = IS_MASKED.import(py, "numpy.ma", "isMaskedArray")?;
        let mask = GET_MASK.import(py, "numpy.ma", "getmaskarray")?;
        if masked.call1((value,))?.is_truthy()?
            && mask.call1((value,))?.call_method0("any")?.is_truthy()?
        {
            return Err(PyValueError::new_err(format!(
                "{name}: a masked array with masked values refused (fill them first, e.g. \
                 `.filled(...)`)"
            )));
        }
    }
    let asarray = ASARRAY.import(py, "numpy", "asarray")?;
    let array = asarray.call1((value,)).map_err(not_numbers)?;
    let array = array
        .cast_into::<PyUntypedArray>()
        .map_err(|e| not_numbers(e.into()))?;
    let dtype = array.dtype();
    if !casts_safely(&dtype) {
        let what = match dtype.kind() {
            b'c' => "complex values",
            b'O' => "an array of Python objects",
            _ => "values that numpy does not cast to float64 safely",
        };
        let hint = if dtype.kind() == b'c' {
            "; pass `.real` to drop the imaginary part explicitly"
        } else {
            ""
        };
        return Err(PyValueError::new_err(format!(
            "{name}: {what} (dtype {}) refused: expected real numbers of a dtype numpy casts to \
             float64 safely (bool, integers, float16/32/64){hint}",
            dtype
                .str()
                .map_or_else(|_| "?".to_string(), |s| s.to_string())
        )));
    }
    let array = if dtype.is_equiv_to(&float64) {
        array.into_any()
    } else {
        asarray.call1((array, float64))?
    };
    array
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
