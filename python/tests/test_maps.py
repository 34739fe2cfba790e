"""The maps through Python equal the Rust crate's bit for bit; shapes, broadcasting and errors."""

from __future__ import annotations

import inspect
import json
import threading

import numpy as np
import pytest
from conftest import PAPER_PARAMS, cargo_example

import quadflat

MAPS = {
    "flat_to_state": (quadflat.flat_to_state, {"jet": 18, "params": 5}, {"chi": 12, "u1": 1}),
    "flat_to_input": (
        quadflat.flat_to_input,
        {"jet": 18, "params": 5},
        {"u1": 1, "u1_dot": 1, "u1_ddot": 1, "u2": 3},
    ),
    "state_to_flat": (
        quadflat.state_to_flat,
        {"chi": 12, "xi": 1, "xi_dot": 1, "params": 5},
        {"z": 14},
    ),
    "linearizing_law": (quadflat.linearizing_law, {"z": 14, "v": 4, "params": 5}, {"xi_ddot": 1, "u2": 3}),
}
# The variants for the model with linear rotor drag: the same ports plus `drag` = [d_xy, d_z].
MAPS.update(
    {
        "drag_" + name: (getattr(quadflat, "drag_" + name), {**inputs, "drag": 2}, outputs)
        for name, (_, inputs, outputs) in list(MAPS.items())
    }
)


def bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def rust(name: str, cases: list[dict]) -> list[dict]:
    """The Rust crate's outputs (examples/eval_maps) for a list of inputs by name."""
    lines = "".join(json.dumps({"function": name, **case}) + "\n" for case in cases)
    out = cargo_example("quadflat", "eval_maps", [], stdin=lines)
    assert len(out) == len(cases) and not any("error" in o for o in out), out[:3]
    return out


def random_cases(name: str, n: int, seed: int) -> list[dict]:
    """Points inside the maps' domain: moderate tilts, thrust well above 0."""
    rng = np.random.default_rng(seed)
    _, inputs, _ = MAPS[name]
    cases = []
    for _ in range(n):
        case = {}
        for port, size in inputs.items():
            if port == "params":
                value = [rng.uniform(0.3, 1.0), 9.81, *rng.uniform(1e-3, 4e-3, 3)]
            elif port == "drag":
                value = rng.uniform(0.0, 1.0, size)
            elif port == "xi":
                value = rng.uniform(2.0, 10.0)
            elif size == 1:
                value = rng.uniform(-1, 1)
            elif port == "chi":
                value = rng.uniform(-1, 1, size)
                value[3:5] *= 0.5
            else:
                value = rng.uniform(-1, 1, size)
            case[port] = value.tolist() if isinstance(value, np.ndarray) else value
        cases.append(case)
    return cases


@pytest.mark.parametrize("name", list(MAPS))
def test_reference_vectors_bit_for_bit_single_and_batch(name, reference_vectors):
    function, inputs, outputs = MAPS[name]
    cases = [c["inputs"] for c in reference_vectors[name]]
    expected = rust(name, cases)
    batch = function(**{port: np.array([c[port] for c in cases]) for port in inputs})
    for port, size in outputs.items():
        want = np.array([e[port] for e in expected])
        assert batch[port].shape == ((len(cases),) if size == 1 else (len(cases), size))
        np.testing.assert_array_equal(bits(batch[port]), bits(want), err_msg=f"{name}.{port}")
    for case, want in zip(cases, expected):
        single = function(**case)
        for port, size in outputs.items():
            assert single[port].shape == (() if size == 1 else (size,))
            assert bits(single[port]).tolist() == bits(want[port]).tolist()


@pytest.mark.parametrize("name", list(MAPS))
def test_random_batch_with_broadcast_params_bit_for_bit(name):
    function, inputs, outputs = MAPS[name]
    cases = random_cases(name, 500, seed=7)
    params = cases[0]["params"]
    for case in cases:
        case["params"] = params
    expected = rust(name, cases)
    args = {port: np.array([c[port] for c in cases]) for port in inputs if port != "params"}
    batch = function(**args, params=np.array(params))  # 1-D params broadcast over N
    for port in outputs:
        np.testing.assert_array_equal(bits(batch[port]), bits([e[port] for e in expected]))


def test_non_contiguous_and_integer_inputs_are_converted():
    jets = np.zeros((4, 36))
    jets[:, 24] = 1.0  # z_d2 (index 12) of the strided view below
    strided = jets[:, ::2]
    assert not strided.flags["C_CONTIGUOUS"]
    out = quadflat.flat_to_state(strided, [1, 10, 1, 1, 1])  # ints
    np.testing.assert_array_equal(out["u1"], np.full(4, 11.0))


def test_empty_batch():
    out = quadflat.flat_to_state(np.zeros((0, 18)), PAPER_PARAMS)
    assert out["chi"].shape == (0, 12) and out["u1"].shape == (0,)


@pytest.mark.parametrize(
    "call, message",
    [
        (
            lambda: quadflat.flat_to_state(np.zeros(17), PAPER_PARAMS),
            "jet: expected shape (18,) or (N, 18), got (17,)",
        ),
        (lambda: quadflat.flat_to_state(np.zeros((2, 3, 18)), PAPER_PARAMS), "jet: expected shape"),
        (lambda: quadflat.flat_to_state(np.zeros(18), PAPER_PARAMS[:4]), "params: expected shape (5,)"),
        (
            lambda: quadflat.flat_to_state(np.zeros((3, 18)), np.ones((2, 5))),
            "params: batch of 2 points, but jet has 3",
        ),
        (
            lambda: quadflat.flat_to_state(np.full(18, np.nan), PAPER_PARAMS),
            "jet: non-finite value NaN at jet[0]",
        ),
        (
            lambda: quadflat.state_to_flat(np.zeros(12), np.array([1.0, np.inf]), 0.0, PAPER_PARAMS),
            "xi: non-finite value inf at xi[1, 0]",
        ),
        (
            lambda: quadflat.flat_to_state(np.zeros(18), [0.5, 9.81, 0.0, 1e-3, 1e-3]),
            "flat_to_state: input outside the maps' domain: params `ixx` = 0 is outside the domain",
        ),
        (
            lambda: quadflat.linearizing_law(
                np.zeros(14), np.zeros(4), [[0.5, 9.81, 1, 1, 1], [-1, 9.81, 1, 1, 1]]
            ),
            "(point 1 of the batch): params `m` = -1 is outside the domain (must be > 0)",
        ),
        (
            lambda: quadflat.flat_to_state("jet", PAPER_PARAMS),
            "jet: values that numpy does not cast to float64 safely (dtype <U3) refused",
        ),
        (
            lambda: quadflat.flat_to_state([[0.0] * 18, [0.0] * 17], PAPER_PARAMS),
            "jet: expected an array of numbers",
        ),
        (
            lambda: quadflat.drag_flat_to_state(np.zeros(18), PAPER_PARAMS, [0.4, -0.1]),
            "drag `d_z` = -0.1 is outside the domain (must be >= 0)",
        ),
        (
            lambda: quadflat.drag_linearizing_law(np.zeros(14), np.zeros(4), PAPER_PARAMS, [0.4]),
            "drag: expected shape (2,)",
        ),
        (
            lambda: quadflat.state_to_flat(np.zeros(12), np.zeros((2, 1)), 0.0, PAPER_PARAMS),
            "xi: expected shape () or (N,)",
        ),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert message in str(error.value)


def test_point_outside_the_domain_raises_instead_of_returning_nan():
    jets = np.zeros((3, 18))
    jets[1, 12] = -9.81  # z_d2 = -g: zero thrust, attitude undefined
    with pytest.raises(
        ValueError, match=r"flat_to_state: input outside the maps' domain \(point 1 of the batch\)"
    ):
        quadflat.flat_to_state(jets, PAPER_PARAMS)


def test_keyword_names_are_the_contract_names():
    out = quadflat.state_to_flat(chi=np.zeros(12), xi=4.905, xi_dot=0.0, params=PAPER_PARAMS)
    assert list(out) == ["z"]
    with pytest.raises(TypeError):
        quadflat.flat_to_state(jet=np.zeros(18), p=PAPER_PARAMS)


def test_docstrings_read_like_the_generated_rust_header():
    doc = quadflat.flat_to_state.__doc__
    assert str(inspect.signature(quadflat.flat_to_state)) == "(jet, params)"
    for text in (
        "Paper: Eq. (3)-(5).",
        "jet (18 components): Flat-output jet",
        "u1 (scalar): Total thrust u1 = m |alpha| (N)",
        "Raises ValueError",
    ):
        assert text in doc, text
    assert "Eq. (7)" in quadflat.linearizing_law.__doc__


def test_batch_runs_without_the_gil():
    """A Python thread makes progress while one large batch is evaluated."""
    jets = np.zeros((400_000, 18))
    jets[:, 12] = 1.0
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)

    thread = threading.Thread(target=count)
    thread.start()
    before = len(ticks)
    quadflat.flat_to_state(jets, PAPER_PARAMS)
    during = len(ticks) - before
    done.set()
    thread.join()
    assert during > 100, during
