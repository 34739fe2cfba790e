"""Numerical self-checks of the derived maps, run by derive.py before anything is written.

Each check compares two independent routes at the reference points and returns its largest
relative error. Errors are relative per group of like quantities (e.g. the three jerks, the nine
entries of R): max |a - b| / max |b| over the group, so a group is judged on its own scale.
Tolerance 1e-9: both routes are straight-line double-precision formulas of a few hundred
operations on well-conditioned points (tilt < 80 deg, thrust >= 0.3 g), so rounding stays many
orders below it, while any formula or sign error is O(1).
"""

import math

import casadi as ca

from contract import DRAG_PREFIX, PAPER_SIGNATURES, POSITION_CHAIN, jet_index, z_index
from flatness import FlatAttitude
from reference import evaluate, join_jet, paper_tilt, split_jet

TOLERANCE = 1e-9


class SelfCheckError(RuntimeError):
    pass


def relative_error(a, b):
    a = a if isinstance(a, list) else [a]
    b = b if isinstance(b, list) else [b]
    scale = max(abs(x) for x in b)
    diff = max(abs(x - y) for x, y in zip(a, b))
    return diff / scale if scale > 0 else diff


def _euler_rotation_numeric(phi, theta, psi):
    """R = Rz(psi) Rx(phi) Ry(theta), the matrix of model (1) as printed, row-major."""
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return [
        [cp * ct - sf * sp * st, -cf * sp, cp * st + ct * sf * sp],
        [ct * sp + cp * sf * st, cf * cp, sp * st - cp * ct * sf],
        [-cf * st, sf, cf * ct],
    ]


def _chain(jet, order):
    return [jet[jet_index(axis, order)] for axis in range(3)]


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _attitude_function():
    jet, params = ca.SX.sym("jet", 18), ca.SX.sym("params", 5)
    return ca.Function("attitude", [jet, params], [FlatAttitude(jet, params).rotation()])


def check_attitude(functions, jets_and_params):
    """Algebraic R vs Rz Rx Ry of Eq. (4)'s angles; phi, theta, p, q, r vs Eq. (4) as printed."""
    attitude = _attitude_function()
    errors = {"R algebraic vs Euler": 0.0, "phi, theta vs Eq. (4)": 0.0, "p, q, r vs Eq. (4)": 0.0, "u1 vs Eq. (5)": 0.0}
    for jet, params in jets_and_params:
        m = params[0]
        phi, theta, norm_alpha = paper_tilt(jet, params[1])
        psi, psi_dot = jet[jet_index(3, 0)], jet[jet_index(3, 1)]
        euler = _euler_rotation_numeric(phi, theta, psi)
        (rot,) = evaluate(attitude, [jet, params])  # column-major 3x3
        algebraic = [[rot[row + 3 * col] for col in range(3)] for row in range(3)]
        errors["R algebraic vs Euler"] = max(
            errors["R algebraic vs Euler"], relative_error(sum(algebraic, []), sum(euler, []))
        )
        chi, u1 = evaluate(functions["flat_to_state"], [jet, params])
        errors["phi, theta vs Eq. (4)"] = max(errors["phi, theta vs Eq. (4)"], relative_error(chi[3:5], [phi, theta]))
        jerk = _chain(jet, 3)
        col = [[euler[i][j] for i in range(3)] for j in range(3)]
        u1_paper = m * norm_alpha
        p = -(m / u1_paper) * _dot(col[1], jerk)
        q = (m / u1_paper) * _dot(col[0], jerk)
        r = math.tan(theta) * (p + math.cos(phi) * math.sin(theta) * psi_dot) + math.cos(phi) * math.cos(theta) * psi_dot
        errors["p, q, r vs Eq. (4)"] = max(errors["p, q, r vs Eq. (4)"], relative_error(chi[9:12], [p, q, r]))
        errors["u1 vs Eq. (5)"] = max(errors["u1 vs Eq. (5)"], relative_error(u1, u1_paper))
    return errors


def check_thrust_closed_form(functions, jets_and_params):
    """Derived u1_ddot vs the paper's closed form m/|a| [a'g + b'b - (a'b)^2/(a'a)]."""
    worst = 0.0
    for jet, params in jets_and_params:
        _u1, _u1_dot, u1_ddot, _u2 = evaluate(functions["flat_to_input"], [jet, params])
        alpha = _chain(jet, 2)
        alpha[2] += params[1]
        beta, gamma = _chain(jet, 3), _chain(jet, 4)
        aa, ab = _dot(alpha, alpha), _dot(alpha, beta)
        closed = params[0] / math.sqrt(aa) * (_dot(alpha, gamma) + _dot(beta, beta) - ab * ab / aa)
        worst = max(worst, relative_error(u1_ddot, closed))
    return {"u1_ddot vs closed form": worst}


def check_round_trip(functions, jets_and_models, prefix=""):
    """state_to_flat(flat_to_state(jet), u1, u1_dot) = jet's first components, per derivative order
    (`prefix`: the model variant; each point is (jet, params) or (jet, params, drag))."""
    worst = 0.0
    for jet, *model in jets_and_models:
        chi, u1 = evaluate(functions[prefix + "flat_to_state"], [jet, *model])
        _u1, u1_dot, _u1_ddot, _u2 = evaluate(functions[prefix + "flat_to_input"], [jet, *model])
        (z,) = evaluate(functions[prefix + "state_to_flat"], [chi, u1, u1_dot, *model])
        expected_z, _v = split_jet(jet)
        for order in range(POSITION_CHAIN - 1):
            indices = [z_index(axis, order) for axis in range(3)]
            worst = max(worst, relative_error([z[i] for i in indices], [expected_z[i] for i in indices]))
        for order in range(2):
            worst = max(worst, relative_error(z[z_index(3, order)], expected_z[z_index(3, order)]))
    return {f"{prefix}state_to_flat({prefix}flat_to_state(jet)) vs jet": worst}


def check_law_matches_input_map(functions, zvs, prefix=""):
    """linearizing_law(z, v) = (u1_ddot, u2) of flat_to_input on the matching jet."""
    worst = 0.0
    for z, v, *model in zvs:
        jet = join_jet(z, v)
        xi_ddot, u2_law = evaluate(functions[prefix + "linearizing_law"], [z, v, *model])
        _u1, _u1_dot, u1_ddot, u2 = evaluate(functions[prefix + "flat_to_input"], [jet, *model])
        worst = max(worst, relative_error(xi_ddot, u1_ddot), relative_error(u2_law, u2))
    return {f"{prefix}linearizing_law vs {prefix}flat_to_input": worst}


def check_drag_model(functions, jets_and_models):
    """The drag maps invert the model with linear rotor drag, written here independently of
    symbolic.py: at drag_flat_to_state's state and thrust, q_ddot = -g e3 + (u1/m) R e3 - R D R^T q_dot
    (D = diag(d_xy, d_xy, d_z), R from the state's Euler angles) equals the jet's acceleration."""
    worst = 0.0
    for jet, params, drag in jets_and_models:
        chi, u1 = evaluate(functions[DRAG_PREFIX + "flat_to_state"], [jet, params, drag])
        rot = _euler_rotation_numeric(chi[3], chi[4], chi[5])
        velocity = chi[6:9]
        diagonal = [drag[0], drag[0], drag[1]]
        body = [diagonal[j] * sum(rot[i][j] * velocity[i] for i in range(3)) for j in range(3)]
        model = [
            rot[i][2] * u1 / params[0] - sum(rot[i][j] * body[j] for j in range(3)) - (params[1] if i == 2 else 0.0)
            for i in range(3)
        ]
        worst = max(worst, relative_error(model, _chain(jet, 2)))
    return {"drag maps' q_ddot vs the drag model": worst}


def check_zero_drag(functions, cases):
    """The drag maps at drag = [0, 0] against the paper's maps on the paper's points, output by output."""
    errors = {}
    for name in (s.name for s in PAPER_SIGNATURES):
        worst = 0.0
        for inputs, outputs in cases[name]:
            for paper, variant in zip(outputs, evaluate(functions[DRAG_PREFIX + name], [*inputs, [0.0, 0.0]])):
                worst = max(worst, relative_error(variant, paper))
        errors[f"{DRAG_PREFIX}{name} at zero drag vs {name}"] = worst
    return errors


def check_against_literal(functions, literal_functions, cases):
    """Derived maps vs the paper-literal ones (Euler angles, tan, closed-form u1_ddot), output by output."""
    errors = {}
    for name, points in cases.items():
        worst = 0.0
        for inputs, outputs in points:
            for derived, literal in zip(outputs, evaluate(literal_functions[name], inputs)):
                worst = max(worst, relative_error(derived, literal))
        errors[f"{name} vs paper-literal"] = worst
    return errors


def run_all(functions, literal_functions, cases):
    """All checks; returns {check: max relative error}; raises SelfCheckError if any exceeds TOLERANCE."""

    def points(name):
        return [tuple(inputs) for inputs, _ in cases[name]]

    jets = points("flat_to_state") + points("flat_to_input")
    zvs = points("linearizing_law")
    drag_jets = points(DRAG_PREFIX + "flat_to_state") + points(DRAG_PREFIX + "flat_to_input")
    errors = {}
    errors.update(check_attitude(functions, jets))
    errors.update(check_thrust_closed_form(functions, jets))
    errors.update(check_round_trip(functions, jets))
    errors.update(check_law_matches_input_map(functions, zvs))
    errors.update(check_against_literal(functions, literal_functions, {n: cases[n] for n in literal_functions}))
    errors.update(check_drag_model(functions, drag_jets))
    errors.update(check_round_trip(functions, drag_jets, DRAG_PREFIX))
    errors.update(check_law_matches_input_map(functions, points(DRAG_PREFIX + "linearizing_law"), DRAG_PREFIX))
    errors.update(check_zero_drag(functions, cases))
    failed = {k: e for k, e in errors.items() if not e <= TOLERANCE}
    if failed:
        raise SelfCheckError(
            "self-check failed (tolerance %g): %s" % (TOLERANCE, ", ".join(f"{k}: {e:.3e}" for k, e in failed.items()))
        )
    return errors
