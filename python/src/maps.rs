//! The generated maps of `quadflat::maps` on numpy arrays — the paper's four and their variants
//! for the model with linear rotor drag (`drag_*`) — one point or a batch, the batch loop in Rust
//! without the GIL. Docstrings come from the IR (`build.rs`).

use numpy::ndarray::IxDyn;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadflat::maps::Map;

use crate::arrays::Rows;

/// Checks, evaluates and packs one call of `map` on `args` (its input ports, in order): every
/// point's inputs are checked against the maps' domain ([`quadflat::domain::Domain`], the check
/// of `examples/eval_maps.rs`) before [`Map::evaluate`], and its outputs must be finite.
fn call<'py>(
    py: Python<'py>,
    map: Map,
    args: &[&Bound<'py, PyAny>],
) -> PyResult<Bound<'py, PyDict>> {
    let inputs = map
        .inputs()
        .iter()
        .zip(args)
        .map(|(port, value)| {
            let rows = Rows::extract(port.name, port.len, value, true)?;
            rows.check_finite()?;
            Ok(rows)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut batch: Option<(usize, &'static str)> = None;
    for input in &inputs {
        match (input.rows, batch) {
            (Some(n), None) => batch = Some((n, input.name)),
            (Some(n), Some((m, first))) if n != m => {
                return Err(PyValueError::new_err(format!(
                    "{}: batch of {n} points, but {first} has {m}",
                    input.name
                )))
            }
            _ => {}
        }
    }
    let n = batch.map_or(1, |(n, _)| n);
    // Each input's values, its size and its stride between points (0: one point for all).
    let slices: Vec<(&[f64], usize, usize)> = inputs
        .iter()
        .map(|input| {
            let stride = if input.rows.is_some() { input.size } else { 0 };
            (input.data(), input.size, stride)
        })
        .collect();
    let sizes: Vec<usize> = map.outputs().iter().map(|port| port.len).collect();
    let (input_len, output_len) = (map.input_len(), map.output_len());
    let domain = quadflat::domain::Domain::of(map);
    let (columns, failure) = py.detach(|| {
        let mut columns: Vec<Vec<f64>> = sizes
            .iter()
            .map(|&size| Vec::with_capacity(n * size))
            .collect();
        let mut point = [0.0; Map::MAX_INPUT_LEN];
        let mut out = [0.0; Map::MAX_OUTPUT_LEN];
        for i in 0..n {
            // The shapes were checked on extraction: every point has its `size` values.
            let mut offset = 0;
            for &(data, size, stride) in &slices {
                let Some(values) = data.get(i * stride..i * stride + size) else {
                    return (
                        columns,
                        Some((i, "internal error: a short input".to_string())),
                    );
                };
                point[offset..offset + size].copy_from_slice(values);
                offset += size;
            }
            let (point, out) = (&point[..input_len], &mut out[..output_len]);
            if let Err(error) = domain.check(point) {
                return (columns, Some((i, error.to_string())));
            }
            if let Err(error) = map.evaluate(point, out) {
                return (columns, Some((i, format!("internal error: {error}"))));
            }
            if !out.iter().fold(true, |ok, v| ok & v.is_finite()) {
                return (
                    columns,
                    Some((
                        i,
                        "the results are not finite (the inputs are too large for f64)".to_string(),
                    )),
                );
            }
            let mut offset = 0;
            for (column, &size) in columns.iter_mut().zip(&sizes) {
                column.extend_from_slice(&out[offset..offset + size]);
                offset += size;
            }
        }
        (columns, None)
    });
    if let Some((i, why)) = failure {
        let at = batch.map_or(String::new(), |_| format!(" (point {i} of the batch)"));
        return Err(PyValueError::new_err(format!(
            "{}: input outside the maps' domain{at}: {why}",
            map.name()
        )));
    }
    let result = PyDict::new(py);
    for (port, column) in map.outputs().iter().zip(columns) {
        let shape: Vec<usize> = match (batch.is_some(), port.len) {
            (true, 1) => vec![n],
            (true, _) => vec![n, port.len],
            (false, 1) => vec![],
            (false, _) => vec![port.len],
        };
        let array = PyArray1::from_vec(py, column).reshape(IxDyn(&shape))?;
        result.set_item(port.name, array)?;
    }
    Ok(result)
}

/// One `#[pyfunction]` per map: its arguments are the map's input ports, in order; the
/// docstring is the one `build.rs` wrote from the IR.
macro_rules! map_function {
    ($name:ident, $map:ident, $($arg:ident),+) => {
        #[doc = include_str!(concat!(env!("OUT_DIR"), "/docs/", stringify!($name), ".txt"))]
        #[pyfunction]
        #[pyo3(signature = ($($arg),+))]
        fn $name<'py>(py: Python<'py>, $($arg: &Bound<'py, PyAny>),+) -> PyResult<Bound<'py, PyDict>> {
            call(py, Map::$map, &[$($arg),+])
        }
    };
}

map_function!(flat_to_state, FlatToState, jet, params);
map_function!(flat_to_input, FlatToInput, jet, params);
map_function!(state_to_flat, StateToFlat, chi, xi, xi_dot, params);
map_function!(linearizing_law, LinearizingLaw, z, v, params);
map_function!(drag_flat_to_state, DragFlatToState, jet, params, drag);
map_function!(drag_flat_to_input, DragFlatToInput, jet, params, drag);
map_function!(
    drag_state_to_flat,
    DragStateToFlat,
    chi,
    xi,
    xi_dot,
    params,
    drag
);
map_function!(drag_linearizing_law, DragLinearizingLaw, z, v, params, drag);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(flat_to_state, m)?)?;
    m.add_function(wrap_pyfunction!(flat_to_input, m)?)?;
    m.add_function(wrap_pyfunction!(state_to_flat, m)?)?;
    m.add_function(wrap_pyfunction!(linearizing_law, m)?)?;
    m.add_function(wrap_pyfunction!(drag_flat_to_state, m)?)?;
    m.add_function(wrap_pyfunction!(drag_flat_to_input, m)?)?;
    m.add_function(wrap_pyfunction!(drag_state_to_flat, m)?)?;
    m.add_function(wrap_pyfunction!(drag_linearizing_law, m)?)?;
    Ok(())
}
