"""Reference vectors (codegen/IR.md): random points inside the valid region (thrust > 0,
|phi|, |theta| < 80 deg) and the outputs CasADi's numeric evaluation of the derived maps gives there.

Sampling is seeded (random.Random) and sequential, so the points, and thus the file, are identical
on every run."""

import json
import math
import random

import casadi as ca

from contract import DRAG_PREFIX, GENERATED_NOTICE, JET_SIZE, POSITION_AXES, POSITION_CHAIN, SIGNATURE_BY_NAME, YAW_CHAIN, Z_SIZE, jet_index, z_index

SEED = 1622  # first page of the paper in the ECC 2021 proceedings
CASES_PER_FUNCTION = 100
MAX_TILT = math.radians(80.0)
MIN_THRUST_OVER_G = 0.3

# Table I of the paper (g = 9.81); every sampled parameter varies by up to +-30 %.
PAPER_PARAMS = (0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3)
PARAM_SPREAD = 0.3
# Magnitude bounds of the sampled flat-output derivatives, by order: position (m), velocity,
# acceleration, jerk, snap; yaw (rad), yaw rate, yaw acceleration.
POSITION_BOUNDS = (10.0, 5.0, 8.0, 20.0, 100.0)
YAW_RATE_BOUNDS = (3.0, 10.0)
BODY_RATE_BOUND = 3.0
XI_RANGE = (0.5, 15.0)
XI_DOT_BOUND = 20.0
# Linear rotor drag [d_xy, d_z] (1/s) of the drag maps' points, each uniform in [0, MAX_DRAG]:
# RotorPy's Hummingbird and Crazyflie have d_xy ~ 0.2-0.4 1/s (4 k_d omega_hover / m).
MAX_DRAG = 1.0


def paper_tilt(jet, g, d_xy=None):
    """(phi, theta, |alpha|) by Eq. (4) as printed; with `d_xy`, for alpha shifted by d_xy q_dot
    (the model with linear rotor drag, flatness.py)."""
    a1, a2, a3 = jet[jet_index(0, 2)], jet[jet_index(1, 2)], jet[jet_index(2, 2)] + g
    if d_xy is not None:
        a1, a2, a3 = (a + d_xy * jet[jet_index(axis, 1)] for axis, a in enumerate((a1, a2, a3)))
    s, c = math.sin(jet[jet_index(3, 0)]), math.cos(jet[jet_index(3, 0)])
    phi = math.atan2(s * a1 - c * a2, a3)
    theta = math.atan2(s * a2 + c * a1, math.sqrt(a3 * a3 + (s * a1 - c * a2) ** 2))
    return phi, theta, math.sqrt(a1 * a1 + a2 * a2 + a3 * a3)


def _yaw(rng):
    """Uniform in (-pi, pi]."""
    return math.pi - 2.0 * math.pi * rng.random()


def sample_params(rng):
    return [p * rng.uniform(1.0 - PARAM_SPREAD, 1.0 + PARAM_SPREAD) for p in PAPER_PARAMS]


def sample_drag(rng):
    """[d_xy, d_z] (1/s) of a drag map's point."""
    return [rng.uniform(0.0, MAX_DRAG), rng.uniform(0.0, MAX_DRAG)]


def sample_jet(rng, g, drag=None):
    """A jet with thrust per mass >= 0.3 g and |phi|, |theta| < 80 deg (rejection sampling); with
    `drag`, for the model with linear rotor drag (thrust per mass |alpha| + (d_z - d_xy) z_B . q_dot)."""
    while True:
        jet = [rng.uniform(-b, b) for _axis in POSITION_AXES for b in POSITION_BOUNDS]
        jet += [_yaw(rng)] + [rng.uniform(-b, b) for b in YAW_RATE_BOUNDS]
        if drag is None:
            phi, theta, thrust = paper_tilt(jet, g)
        else:
            phi, theta, norm_alpha = paper_tilt(jet, g, drag[0])
            alpha = [jet[jet_index(axis, 2)] + drag[0] * jet[jet_index(axis, 1)] for axis in range(3)]
            alpha[2] += g
            along = sum(a * jet[jet_index(axis, 1)] for axis, a in enumerate(alpha)) / norm_alpha
            thrust = norm_alpha + (drag[1] - drag[0]) * along
        if thrust >= MIN_THRUST_OVER_G * g and abs(phi) < MAX_TILT and abs(theta) < MAX_TILT:
            return jet


def split_jet(jet):
    """(z, v) of Eq. (7) for a jet: v holds the highest derivative of each chain."""
    z = [0.0] * Z_SIZE
    v = []
    for axis in range(4):
        length = POSITION_CHAIN if axis < 3 else YAW_CHAIN
        for k in range(length - 1):
            z[z_index(axis, k)] = jet[jet_index(axis, k)]
        v.append(jet[jet_index(axis, length - 1)])
    return z, v


def join_jet(z, v):
    """Inverse of split_jet: the jet whose first components are z and highest derivatives v."""
    jet = [0.0] * JET_SIZE
    for axis in range(4):
        length = POSITION_CHAIN if axis < 3 else YAW_CHAIN
        for k in range(length - 1):
            jet[jet_index(axis, k)] = z[z_index(axis, k)]
        jet[jet_index(axis, length - 1)] = v[axis]
    return jet


def sample_state(rng):
    """chi, xi, xi_dot with |phi|, |theta| < 80 deg and xi > 0."""
    chi = [rng.uniform(-POSITION_BOUNDS[0], POSITION_BOUNDS[0]) for _ in range(3)]
    chi += [rng.uniform(-MAX_TILT, MAX_TILT), rng.uniform(-MAX_TILT, MAX_TILT), _yaw(rng)]
    chi += [rng.uniform(-POSITION_BOUNDS[1], POSITION_BOUNDS[1]) for _ in range(3)]
    chi += [rng.uniform(-BODY_RATE_BOUND, BODY_RATE_BOUND) for _ in range(3)]
    return chi, rng.uniform(*XI_RANGE), rng.uniform(-XI_DOT_BOUND, XI_DOT_BOUND)


def sample_inputs(name, rng):
    """Input values (in contract order) of one random point for map `name`."""
    params = sample_params(rng)
    if name.startswith(DRAG_PREFIX):
        drag = sample_drag(rng)
        name = name[len(DRAG_PREFIX):]
        model = [params, drag]
    else:
        drag = None
        model = [params]
    if name in ("flat_to_state", "flat_to_input"):
        return [sample_jet(rng, params[1], drag), *model]
    if name == "state_to_flat":
        return [*sample_state(rng), *model]
    if name == "linearizing_law":
        return [*split_jet(sample_jet(rng, params[1], drag)), *model]
    raise KeyError(name)


def evaluate(function, inputs):
    """Numeric outputs of a CasADi Function: floats for size-1 ports, lists otherwise."""
    results = function.call([ca.DM(x) for x in inputs])
    values = []
    for dm in results:
        flat = [float(x) for x in ca.vec(dm).full().ravel()]
        values.append(flat[0] if len(flat) == 1 else flat)
    return values


def build_cases(functions):
    """{name: [(inputs, outputs), ...]} for every map, CASES_PER_FUNCTION points each."""
    rng = random.Random(SEED)
    cases = {}
    for name, function in functions.items():
        cases[name] = []
        for _ in range(CASES_PER_FUNCTION):
            inputs = sample_inputs(name, rng)
            cases[name].append((inputs, evaluate(function, inputs)))
    return cases


def reference_text(cases, casadi_version, source_sha256):
    """The reference-vector file text, one case per line."""
    lines = [
        "{",
        f'  "generated": {json.dumps(GENERATED_NOTICE)},',
        '  "format": "quadflat-reference-vectors",',
        '  "version": 1,',
        f'  "casadi_version": {json.dumps(casadi_version)},',
        f'  "source_sha256": {json.dumps(source_sha256)},',
        '  "functions": {',
    ]
    names = list(cases)
    for fi, name in enumerate(names):
        sig = SIGNATURE_BY_NAME[name]
        lines.append(f"    {json.dumps(name)}: [")
        for ci, (inputs, outputs) in enumerate(cases[name]):
            case = {
                "inputs": {p.name: x for p, x in zip(sig.inputs, inputs)},
                "outputs": {p.name: y for p, y in zip(sig.outputs, outputs)},
            }
            comma = "," if ci + 1 < len(cases[name]) else ""
            lines.append("      " + json.dumps(case, allow_nan=False) + comma)
        lines.append("    ]" + ("," if fi + 1 < len(names) else ""))
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"
