//! The generated maps of `quadflat::maps` on numpy arrays — the paper's four and their variants
//! for the model with linear rotor drag (`drag_*`) — one point or a batch, the batch loop in Rust
//! without the GIL. Docstrings come from the IR (`build.rs`).

use numpy::ndarray::IxDyn;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadflat::maps;

use crate::arrays::Rows;

/// The largest number of inputs and of output values per point over the maps.
const MAX_INPUTS: usize = 5;
const MAX_OUTPUT_VALUES: usize = 16;

/// A map's ports (name, size) in the contract's order, and its evaluation on one point:
/// `eval(inputs, out)` writes the outputs concatenated into `out`.
struct Map {
    name: &'static str,
    inputs: &'static [(&'static str, usize)],
    outputs: &'static [(&'static str, usize)],
    eval: fn(&[&[f64]; MAX_INPUTS], &mut [f64; MAX_OUTPUT_VALUES]),
}

const PARAMS: (&str, usize) = ("params", 5);
const DRAG: (&str, usize) = ("drag", 2);

/// The first `N` values of a point, by reference (its shape was checked on extraction; a short
/// slice, which cannot occur, reads as NaN and is reported as a non-finite result).
#[inline(always)]
fn fixed<const N: usize>(values: &[f64]) -> &[f64; N] {
    values.first_chunk().unwrap_or(&[f64::NAN; N])
}

const FLAT_TO_STATE: Map = Map {
    name: "flat_to_state",
    inputs: &[("jet", 18), PARAMS],
    outputs: &[("chi", 12), ("u1", 1)],
    eval: |x, out| {
        let r = maps::flat_to_state(fixed(x[0]), fixed(x[1]));
        out[..12].copy_from_slice(&r.chi);
        out[12] = r.u1;
    },
};

const FLAT_TO_INPUT: Map = Map {
    name: "flat_to_input",
    inputs: &[("jet", 18), PARAMS],
    outputs: &[("u1", 1), ("u1_dot", 1), ("u1_ddot", 1), ("u2", 3)],
    eval: |x, out| {
        let r = maps::flat_to_input(fixed(x[0]), fixed(x[1]));
        out[0] = r.u1;
        out[1] = r.u1_dot;
        out[2] = r.u1_ddot;
        out[3..6].copy_from_slice(&r.u2);
    },
};

const STATE_TO_FLAT: Map = Map {
    name: "state_to_flat",
    inputs: &[("chi", 12), ("xi", 1), ("xi_dot", 1), PARAMS],
    outputs: &[("z", 14)],
    eval: |x, out| {
        let r = maps::state_to_flat(
            fixed(x[0]),
            fixed::<1>(x[1])[0],
            fixed::<1>(x[2])[0],
            fixed(x[3]),
        );
        out[..14].copy_from_slice(&r.z);
    },
};

const LINEARIZING_LAW: Map = Map {
    name: "linearizing_law",
    inputs: &[("z", 14), ("v", 4), PARAMS],
    outputs: &[("xi_ddot", 1), ("u2", 3)],
    eval: |x, out| {
        let r = maps::linearizing_law(fixed(x[0]), fixed(x[1]), fixed(x[2]));
        out[0] = r.xi_ddot;
        out[1..4].copy_from_slice(&r.u2);
    },
};

/// One point of the generated map `map` through its by-name dispatch `maps::Map::evaluate` (the
/// drag maps: their ports are the paper maps' plus `drag`, so no hand-written call is needed):
/// the inputs concatenated in port order, the outputs NaN unless written (a short input, which
/// cannot occur, is reported as a non-finite result).
fn dispatch(map: maps::Map, x: &[&[f64]; MAX_INPUTS], out: &mut [f64; MAX_OUTPUT_VALUES]) {
    let mut inputs = [f64::NAN; maps::Map::MAX_INPUT_LEN];
    let mut len = 0;
    for (port, values) in map.inputs().iter().zip(x) {
        if let Some(values) = values.get(..port.len) {
            inputs[len..len + port.len].copy_from_slice(values);
        }
        len += port.len;
    }
    out.fill(f64::NAN);
    let _ = map.evaluate(&inputs[..len], &mut out[..map.output_len()]);
}

const DRAG_FLAT_TO_STATE: Map = Map {
    name: "drag_flat_to_state",
    inputs: &[("jet", 18), PARAMS, DRAG],
    outputs: FLAT_TO_STATE.outputs,
    eval: |x, out| dispatch(maps::Map::DragFlatToState, x, out),
};

const DRAG_FLAT_TO_INPUT: Map = Map {
    name: "drag_flat_to_input",
    inputs: &[("jet", 18), PARAMS, DRAG],
    outputs: FLAT_TO_INPUT.outputs,
    eval: |x, out| dispatch(maps::Map::DragFlatToInput, x, out),
};

const DRAG_STATE_TO_FLAT: Map = Map {
    name: "drag_state_to_flat",
    inputs: &[("chi", 12), ("xi", 1), ("xi_dot", 1), PARAMS, DRAG],
    outputs: STATE_TO_FLAT.outputs,
    eval: |x, out| dispatch(maps::Map::DragStateToFlat, x, out),
};

const DRAG_LINEARIZING_LAW: Map = Map {
    name: "drag_linearizing_law",
    inputs: &[("z", 14), ("v", 4), PARAMS, DRAG],
    outputs: LINEARIZING_LAW.outputs,
    eval: |x, out| dispatch(maps::Map::DragLinearizingLaw, x, out),
};

/// Checks, evaluates and packs one call of `map` on `args` (in the contract's input order).
fn call<'py>(
    py: Python<'py>,
    map: &Map,
    args: &[&Bound<'py, PyAny>],
) -> PyResult<Bound<'py, PyDict>> {
    let inputs = map
        .inputs
        .iter()
        .zip(args)
        .map(|(&(name, size), value)| {
            let rows = Rows::extract(name, size, value, true)?;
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
    if let Some(params) = inputs.iter().find(|input| input.name == PARAMS.0) {
        check_params(params)?;
    }
    if let Some(drag) = inputs.iter().find(|input| input.name == DRAG.0) {
        check_drag(drag)?;
    }
    let n = batch.map_or(1, |(n, _)| n);
    let width: usize = map.outputs.iter().map(|&(_, size)| size).sum();
    let slices: Vec<(&[f64], usize)> = inputs
        .iter()
        .map(|input| {
            (
                input.data(),
                if input.rows.is_some() { input.size } else { 0 },
            )
        })
        .collect();
    let eval = map.eval;
    let sizes: Vec<usize> = map.outputs.iter().map(|&(_, size)| size).collect();
    let (columns, first_bad) = py.detach(|| {
        let mut columns: Vec<Vec<f64>> = sizes
            .iter()
            .map(|&size| Vec::with_capacity(n * size))
            .collect();
        let mut first_bad = None;
        let mut out = [0.0; MAX_OUTPUT_VALUES];
        let mut point: [&[f64]; MAX_INPUTS] = [&[]; MAX_INPUTS];
        for i in 0..n {
            for (slot, &(data, stride)) in point.iter_mut().zip(&slices) {
                *slot = &data[i * stride..];
            }
            eval(&point, &mut out);
            let values = &out[..width];
            if first_bad.is_none() && !values.iter().fold(true, |ok, v| ok & v.is_finite()) {
                first_bad = Some(i);
            }
            let mut offset = 0;
            for (column, &size) in columns.iter_mut().zip(&sizes) {
                column.extend_from_slice(&values[offset..offset + size]);
                offset += size;
            }
        }
        (columns, first_bad)
    });
    if let Some(i) = first_bad {
        let at = batch.map_or(String::new(), |_| format!(" (point {i} of the batch)"));
        return Err(PyValueError::new_err(format!(
            "{}: input outside the maps' domain{at}: the results are not finite (the maps need \
             thrust > 0, i.e. [x_d2, y_d2, z_d2 + g] != 0, and |phi|, |theta| < 90 deg)",
            map.name
        )));
    }
    let result = PyDict::new(py);
    for (&(name, size), column) in map.outputs.iter().zip(columns) {
        let shape: Vec<usize> = match (batch.is_some(), size) {
            (true, 1) => vec![n],
            (true, _) => vec![n, size],
            (false, 1) => vec![],
            (false, _) => vec![size],
        };
        let array = PyArray1::from_vec(py, column).reshape(IxDyn(&shape))?;
        result.set_item(name, array)?;
    }
    Ok(result)
}

/// m, g, Ixx, Iyy, Izz > 0 on every row.
fn check_params(params: &Rows<'_>) -> PyResult<()> {
    match params.data().iter().position(|&v| v <= 0.0) {
        None => Ok(()),
        Some(k) => Err(PyValueError::new_err(format!(
            "params: {} = {} is outside the physical domain (m, g, Ixx, Iyy, Izz must be > 0)",
            params.index_text(k),
            params.data()[k]
        ))),
    }
}

/// d_xy, d_z >= 0 on every row (the controller's rule; finiteness is checked already).
fn check_drag(drag: &Rows<'_>) -> PyResult<()> {
    match drag.data().iter().position(|&v| v < 0.0) {
        None => Ok(()),
        Some(k) => Err(PyValueError::new_err(format!(
            "drag: {} = {} is negative (d_xy, d_z must be >= 0)",
            drag.index_text(k),
            drag.data()[k]
        ))),
    }
}

/// One `#[pyfunction]` per map: its arguments are the map's input ports, in order; the
/// docstring is the one `build.rs` wrote from the IR.
macro_rules! map_function {
    ($name:ident, $map:ident, $($arg:ident),+) => {
        #[doc = include_str!(concat!(env!("OUT_DIR"), "/docs/", stringify!($name), ".txt"))]
        #[pyfunction]
        #[pyo3(signature = ($($arg),+))]
        fn $name<'py>(py: Python<'py>, $($arg: &Bound<'py, PyAny>),+) -> PyResult<Bound<'py, PyDict>> {
            call(py, &$map, &[$($arg),+])
        }
    };
}

map_function!(flat_to_state, FLAT_TO_STATE, jet, params);
map_function!(flat_to_input, FLAT_TO_INPUT, jet, params);
map_function!(state_to_flat, STATE_TO_FLAT, chi, xi, xi_dot, params);
map_function!(linearizing_law, LINEARIZING_LAW, z, v, params);
map_function!(drag_flat_to_state, DRAG_FLAT_TO_STATE, jet, params, drag);
map_function!(drag_flat_to_input, DRAG_FLAT_TO_INPUT, jet, params, drag);
map_function!(
    drag_state_to_flat,
    DRAG_STATE_TO_FLAT,
    chi,
    xi,
    xi_dot,
    params,
    drag
);
map_function!(
    drag_linearizing_law,
    DRAG_LINEARIZING_LAW,
    z,
    v,
    params,
    drag
);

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
