"""The maps on arrays of any layout, stride and safely-castable dtype (batch == per point, bit for
bit, property-tested with hypothesis), the refusal of complex, object and string arrays, and the
maps' domain: the same check, and the same error text, as the Rust cross-check program
(`examples/eval_maps`, `quadflat::domain`)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import PAPER_PARAMS, cargo_example
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_maps import MAPS, bits

import quadflat

# Indexes of the layouts the domain reads (quadflat.maps.layout): jet and z chains, chi angles.
JET_Z_D1, JET_Z_D2 = 11, 12
Z_Z_D2 = 10
CHI_PHI, CHI_THETA = 3, 4


def test_the_issue_cases_fortran_order_and_a_column_selection():
    """Issue 19: a Fortran-ordered params and a fancy-index column selection were read in memory
    order; every row now equals its single-point call."""
    jets = np.zeros((3, 18))
    jets[:, JET_Z_D2] = [0.0, 9.81, 19.62]
    params = np.tile(PAPER_PARAMS, (3, 1))
    out = quadflat.flat_to_state(jets, np.asfortranarray(params))
    np.testing.assert_array_equal(out["u1"], [0.5 * 9.81, 0.5 * 19.62, 0.5 * 29.43])
    wide = np.random.default_rng(1).uniform(-1, 1, (5, 18))
    v = wide[:, [4, 9, 14, 17]]  # x'''', y'''', z'''', psi'' of a jet table: Fortran order
    assert v.flags["F_CONTIGUOUS"] and not v.flags["C_CONTIGUOUS"]
    z = np.zeros((5, 14))
    batch = quadflat.linearizing_law(z, v, PAPER_PARAMS)
    for i in range(5):
        single = quadflat.linearizing_law(z[i], np.array(v[i]), PAPER_PARAMS)
        assert bits(batch["u2"][i]).tolist() == bits(single["u2"]).tolist()
        assert bits(batch["xi_ddot"][i]) == bits(single["xi_ddot"])


@pytest.mark.parametrize(
    "value, says",
    [
        (np.zeros(18, dtype=complex), "jet: complex values"),
        (np.zeros(18) + 1e-3j, "(dtype complex128) refused"),
        (np.zeros(18, dtype=object), "jet: an array of Python objects (dtype object) refused"),
        ([0.0] * 17 + [None], "jet: an array of Python objects"),
        ([0.0] * 17 + [2**80], "jet: an array of Python objects"),
        (np.zeros(18, dtype=np.longdouble), "does not cast to float64 safely"),
        (np.array(["0"] * 18), "does not cast to float64 safely (dtype <U1) refused"),
        (np.zeros(18, dtype="m8[s]"), "does not cast to float64 safely"),
    ],
)
def test_complex_object_and_unsafe_dtypes_are_refused(value, says):
    if np.dtype(np.longdouble).itemsize == 8 and isinstance(value, np.ndarray):
        if value.dtype == np.longdouble:
            pytest.skip("long double is float64 on this platform")
    with pytest.raises(ValueError) as error:
        quadflat.flat_to_state(value, PAPER_PARAMS)
    assert says in str(error.value)
    assert "expected real numbers" in str(error.value)


def test_masked_values_are_refused_and_other_byte_orders_read():
    jet = np.ma.masked_array(np.zeros(18), mask=[False] * 17 + [True])
    with pytest.raises(ValueError, match="jet: a masked array with masked values refused"):
        quadflat.flat_to_state(jet, PAPER_PARAMS)
    unmasked = quadflat.flat_to_state(np.ma.masked_array(np.zeros(18)), PAPER_PARAMS)
    big_endian = quadflat.flat_to_state(np.zeros(18, dtype=">f8"), np.array(PAPER_PARAMS, dtype=">f8"))
    native = quadflat.flat_to_state(np.zeros(18), PAPER_PARAMS)
    for out in (unmasked, big_endian):
        assert bits(out["u1"]) == bits(native["u1"])


def test_self_referencing_and_deep_lists_are_value_errors():
    loop: list = []
    loop.append(loop)
    deep: list = []
    node = deep
    for _ in range(10_000):
        node.append([])
        node = node[0]
    for value in (loop, deep):
        with pytest.raises(ValueError, match="jet: expected an array of numbers"):
            quadflat.flat_to_state(value, PAPER_PARAMS)


@pytest.mark.parametrize(
    "dtype",
    [bool, np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.int64, np.uint64]
    + [np.float16, np.float32, np.float64, np.longdouble, np.complex64, np.complex128, object]
    + ["U1", "S1", "m8[s]", "M8[s]", "V8", ">f8", "<i4"],
)
def test_accepted_exactly_when_numpy_casts_to_float64_safely(dtype):
    """The binding's rule is numpy's own (`numpy.can_cast(dtype, float64, "safe")`)."""
    value = np.zeros(18, dtype=dtype)
    if np.can_cast(value.dtype, np.float64, casting="safe"):
        out = quadflat.flat_to_state(value, PAPER_PARAMS)
        assert bits(out["u1"]) == bits(quadflat.flat_to_state(np.zeros(18), PAPER_PARAMS)["u1"])
    else:
        with pytest.raises(ValueError, match="refused: expected real numbers"):
            quadflat.flat_to_state(value, PAPER_PARAMS)


def test_the_controller_refuses_complex_states_too():
    controller = quadflat.Controller()
    with pytest.raises(ValueError, match="chi: complex values"):
        controller.reset(0.0, np.zeros(12, dtype=complex), np.zeros(18))


def eval_maps_error(name: str, inputs: dict) -> str:
    out = cargo_example("quadflat", "eval_maps", [], stdin=json.dumps({"function": name, **inputs}) + "\n")
    assert len(out) == 1 and "error" in out[0], out
    return out[0]["error"]


def rest(name: str) -> dict:
    """Every input of `name` at rest (zero), params the paper's, xi = 1, drag none."""
    _, inputs, _ = MAPS[name]
    case = {port: [0.0] * size if size > 1 else 0.0 for port, size in inputs.items()}
    case["params"] = list(PAPER_PARAMS)
    if "xi" in case:
        case["xi"] = 1.0
    if "drag" in case:
        case["drag"] = [0.0, 0.0]
    return case


def at_rest_but(name: str, **changes) -> dict:
    """`rest(name)` with `changes`: a port name to a scalar, or to {component index: value}."""
    case = rest(name)
    for port, change in changes.items():
        if isinstance(change, dict):
            for index, value in change.items():
                case[port][index] = value
        else:
            case[port] = change
    return case


# Outside the domain with finite-looking results before the shared check: free fall downwards
# (z'' + g < 0 gives |phi| > 90 deg), |phi| >= 90 deg, thrust <= 0, a negative drag-model thrust.
DOMAIN_CASES = [
    ("flat_to_state", at_rest_but("flat_to_state", jet={JET_Z_D2: -20.0}), "jet: z'' + g = -10.19"),
    ("flat_to_input", at_rest_but("flat_to_input", jet={JET_Z_D2: -9.81}), "jet: z'' + g = 0"),
    ("linearizing_law", at_rest_but("linearizing_law", z={Z_Z_D2: -10.0}), "z: z'' + g"),
    ("state_to_flat", at_rest_but("state_to_flat", chi={CHI_PHI: 1.6}), "chi `phi` = 1.6 rad"),
    ("state_to_flat", at_rest_but("state_to_flat", chi={CHI_THETA: -np.pi / 2}), "chi `theta`"),
    ("state_to_flat", at_rest_but("state_to_flat", xi=0.0), "xi = 0 is outside"),
    ("state_to_flat", at_rest_but("state_to_flat", xi=-4.9), "xi = -4.9 is outside"),
    ("state_to_flat", at_rest_but("state_to_flat", params={0: 0.0}), "params `m` = 0"),
    (
        "drag_flat_to_input",
        at_rest_but("drag_flat_to_input", drag={1: 2.0}, jet={JET_Z_D1: -5.0}),
        "the drag model's thrust per mass",
    ),
    (
        "drag_flat_to_state",
        at_rest_but("drag_flat_to_state", drag={0: 0.5}, jet={JET_Z_D1: -20.0}),
        "jet: z'' + g + d_xy z' = -0.18",
    ),
    ("drag_linearizing_law", at_rest_but("drag_linearizing_law", drag={0: -0.1}), "drag `d_xy`"),
    ("drag_state_to_flat", at_rest_but("drag_state_to_flat", chi={CHI_PHI: -2.0}), "chi `phi` = -2 rad"),
]


@pytest.mark.parametrize("name, case, says", DOMAIN_CASES)
def test_points_outside_the_domain_get_eval_maps_error_text(name, case, says):
    function, _, _ = MAPS[name]
    rust = eval_maps_error(name, case)
    assert says in rust, rust
    with pytest.raises(ValueError) as error:
        function(**case)
    assert str(error.value) == f"{name}: input outside the maps' domain: {rust}"
    # In a batch, the same text with the point.
    batched = {port: np.array([rest(name)[port], value]) for port, value in case.items()}
    with pytest.raises(ValueError) as error:
        function(**batched)
    assert str(error.value) == f"{name}: input outside the maps' domain (point 1 of the batch): {rust}"


# --- batch == per point, for any layout, stride and dtype (hypothesis) ------------------------------

FLOAT_DTYPES = [np.float64, np.float32, np.dtype(">f8")]
INT_DTYPES = [np.float64, np.float32, np.float16, np.int64, np.int32, np.int16, np.int8]
LAYOUTS_2D = ["C", "F", "transposed", "strided", "reversed", "columns", "broadcast", "list"]
LAYOUTS_1D = ["C", "strided", "reversed", "broadcast", "list"]


def values(port: str, size: int, rows: int, integers: bool, rng: np.random.Generator) -> np.ndarray:
    """`rows` points (rows = 0: one point) of port `port` inside the maps' domain: with `integers`,
    small integers (exact in every dtype tried), else uniform floats. The thrust direction stays
    well above horizontal: |q''|, |q'| <= 2 (integers) or 1 (floats) against g ~ 10, drag <= 1."""
    shape = (rows, size) if rows else (size,)
    if port == "params":
        low, high = ([1, 1], [3, 3]) if integers else ([0.3, 1e-3], [1.0, 4e-3])
        p = np.empty(shape)
        p[..., 0] = (
            rng.integers(low[0], high[0] + 1, shape[:-1]) if integers else rng.uniform(0.3, 1.0, shape[:-1])
        )
        p[..., 1] = 10.0 if integers else 9.81
        inertia = shape[:-1] + (3,)
        p[..., 2:] = rng.integers(1, 4, inertia) if integers else rng.uniform(1e-3, 4e-3, inertia)
        out = p
    elif port == "drag":
        out = rng.integers(0, 2, shape).astype(float) if integers else rng.uniform(0.0, 1.0, shape)
    elif port == "xi":
        out = rng.integers(2, 11, shape).astype(float) if integers else rng.uniform(2.0, 10.0, shape)
    else:
        out = rng.integers(-2, 3, shape).astype(float) if integers else rng.uniform(-1.0, 1.0, shape)
        if port == "chi":
            out[..., [CHI_PHI, CHI_THETA]] = np.clip(out[..., [CHI_PHI, CHI_THETA]], -1, 1) * (
                1.0 if integers else 0.5
            )
    if size == 1:
        out = out[..., 0]
    return out


def lay_out(data: np.ndarray, layout: str, rng: np.random.Generator):
    """`data` (any dtype) in `layout`; returns (argument, its logical values as float64)."""
    if layout == "broadcast" and data.ndim >= 1 and data.shape[0] > 0:
        data = np.broadcast_to(data[:1], data.shape)
    logical = np.array(data, dtype=np.float64)
    if data.ndim == 0 or layout in ("C", "broadcast"):
        return data, logical
    if layout == "list":
        return data.tolist(), np.array(data.tolist(), dtype=np.float64)
    if layout == "F":
        return np.asfortranarray(data), logical
    if layout == "transposed":
        return np.ascontiguousarray(data.T).T, logical
    if layout == "reversed":
        flipped = data[(slice(None, None, -1),) * data.ndim]
        return np.ascontiguousarray(flipped)[(slice(None, None, -1),) * data.ndim], logical
    if layout == "strided":
        steps = tuple(int(s) for s in rng.integers(1, 4, data.ndim))
        order = "F" if rng.integers(2) else "C"
        big = np.zeros(tuple(n * s + 1 for n, s in zip(data.shape, steps)), dtype=data.dtype, order=order)
        window = tuple(slice(1, 1 + n * s, s) for n, s in zip(data.shape, steps))
        big[window] = data
        return big[window], logical
    if layout == "columns":
        width = data.shape[1] + int(rng.integers(0, 5))
        columns = rng.permutation(width)[: data.shape[1]]
        wide = np.zeros((data.shape[0], width), dtype=data.dtype)
        wide[:, columns] = data
        return wide[:, columns], logical
    raise AssertionError(layout)


@st.composite
def calls(draw):
    name = draw(st.sampled_from(list(MAPS)))
    _, inputs, _ = MAPS[name]
    rows = draw(st.integers(0, 6))
    integers = draw(st.booleans())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    args, logical, batched = {}, {}, {}
    for port, size in inputs.items():
        batched[port] = rows > 0 and draw(st.booleans())
        data = values(port, size, rows if batched[port] else 0, integers, rng)
        dtype = draw(st.sampled_from(INT_DTYPES if integers else FLOAT_DTYPES))
        data = data.astype(dtype)
        if data.ndim == 2:
            layouts = LAYOUTS_2D
        elif data.ndim == 1 and size == 1:  # a batch of scalars
            layouts = LAYOUTS_1D
        else:  # one point: broadcasting its first component would change it
            layouts = [layout for layout in LAYOUTS_1D if layout != "broadcast"]
        args[port], logical[port] = lay_out(data, draw(st.sampled_from(layouts)), rng)
    n = rows if any(batched.values()) else None
    return name, args, logical, batched, n


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(calls())
def test_any_layout_stride_and_dtype_gives_the_per_point_results_bit_for_bit(call):
    name, args, logical, batched, n = call
    function, _, outputs = MAPS[name]
    result = function(**args)
    if n is None:
        expected = function(**logical)
        for port in outputs:
            assert bits(result[port]).tolist() == bits(expected[port]).tolist()
        return
    for i in range(n):
        point = {port: (value[i] if batched[port] else value) for port, value in logical.items()}
        single = function(**{port: np.array(v, dtype=np.float64, order="C") for port, v in point.items()})
        for port in outputs:
            assert bits(result[port][i]).tolist() == bits(single[port]).tolist(), (name, port, i)
    for port, size in outputs.items():
        assert result[port].shape == ((n,) if size == 1 else (n, size))
