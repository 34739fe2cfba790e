//! Conversion of Python inputs to f64 rows, with errors that name the argument.

use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// One input argument as row-major f64 data: a single point (`rows == None`, `size` values) or a
/// batch of `rows` points.
pub struct Rows<'py> {
    pub name: &'static str,
    pub size: usize,
    pub rows: Option<usize>,
    array: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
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

impl<'py> Rows<'py> {
    /// Converts `value` (anything `numpy.asarray(value, float64)` accepts) and checks its shape:
    /// `(size,)` or, if `batch` is allowed, `(N, size)`; for `size == 1`, `()` or `(N,)`.
    pub fn extract(
        name: &'static str,
        size: usize,
        value: &Bound<'py, PyAny>,
        batch: bool,
    ) -> PyResult<Self> {
        let array: PyArrayLikeDyn<'py, f64, AllowTypeChange> = value.extract().map_err(|e| {
            PyValueError::new_err(format!("{name}: expected an array of numbers ({e})"))
        })?;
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
        // `as_slice` needs a C-contiguous array; otherwise copy in logical (row-major) order.
        let copy = match array.as_slice() {
            Ok(_) => None,
            Err(_) => Some(array.as_array().iter().copied().collect()),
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

    /// The values of point `i` (the single point whatever `i`, if not batched).
    /// All values, row-major.
    pub fn data(&self) -> &[f64] {
        match &self.copy {
            Some(copy) => copy,
            None => self.array.as_slice().unwrap_or(&[]),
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
