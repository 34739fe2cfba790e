"""Symbolic building blocks shared by the derived maps (`flatness.py`) and the paper-literal baseline
(`literal.py`): the time-derivative operator along the flat-output jet, the jet built from (z, v),
the construction of a CasADi SX Function against a contract signature, and the translational and
rotational parts of model (1) (the translational one optionally with linear rotor drag)."""

import casadi as ca

from contract import POSITION_CHAIN, YAW_CHAIN, jet_index, z_index


class JetDerivative:
    """Time derivative along the flat-output jet.

    D(e) = jtimes(e, jet, shift(jet)), where shift maps every sigma_i^(k) to sigma_i^(k+1). The
    derivative of the highest jet entry of each chain is a fresh symbol (`beyond`); `check_closed`
    verifies that a final expression does not depend on those symbols, i.e. that the jet was long
    enough for the derivatives taken.
    """

    def __init__(self, jet):
        self.jet = jet
        self.beyond = ca.SX.sym("beyond_jet", 4)
        shift = []
        for axis in range(4):
            length = POSITION_CHAIN if axis < 3 else YAW_CHAIN
            shift += [jet[jet_index(axis, k + 1)] for k in range(length - 1)]
            shift.append(self.beyond[axis])
        self.shift = ca.vertcat(*shift)

    def __call__(self, expr):
        return ca.jtimes(expr, self.jet, self.shift)

    def check_closed(self, name, exprs):
        for e in exprs:
            if ca.depends_on(e, self.beyond):
                raise RuntimeError(f"{name}: an output needs flat-output derivatives beyond the jet")


def chain_vector(jet, order):
    """[x^(order), y^(order), z^(order)] from the jet."""
    return ca.vertcat(*[jet[jet_index(axis, order)] for axis in range(3)])


def jet_from_z_and_v(z, v):
    """The jet of Eq. (7): the Brunovsky state z with the highest derivatives taken from v."""
    entries = []
    for axis in range(4):
        length = POSITION_CHAIN if axis < 3 else YAW_CHAIN
        entries += [z[z_index(axis, k)] for k in range(length - 1)]
        entries.append(v[axis])
    return ca.vertcat(*entries)


def make_inputs(signature):
    """One SX symbol vector per input port of the signature."""
    return [ca.SX.sym(port.name, port.size) for port in signature.inputs]


def make_function(signature, inputs, outputs, name=None):
    """SX Function of the signature: dense outputs, common subexpressions eliminated."""
    if len(outputs) != len(signature.outputs):
        raise RuntimeError(f"{signature.name}: {len(outputs)} outputs, contract says {len(signature.outputs)}")
    dense = []
    for port, expr in zip(signature.outputs, outputs):
        expr = ca.densify(ca.SX(expr))
        if expr.shape != (port.size, 1):
            raise RuntimeError(f"{signature.name}.{port.name}: shape {expr.shape}, contract says ({port.size}, 1)")
        dense.append(expr)
    return ca.Function(
        name or signature.name,
        inputs,
        ca.cse(dense),
        [p.name for p in signature.inputs],
        [p.name for p in signature.outputs],
    )


def rigid_body_torque(inertia, omega, omega_dot):
    """u2 = I omega_dot + S(omega) I omega with I = diag(inertia), Eq. (1)/(6)."""
    return inertia * omega_dot + ca.cross(omega, inertia * omega)


def euler_rotation(phi, theta, psi):
    """R = Rz(psi) Rx(phi) Ry(theta) (ZXY Euler angles of model (1)) from sines and cosines."""
    c, s = ca.cos, ca.sin
    rz = ca.vertcat(ca.horzcat(c(psi), -s(psi), 0), ca.horzcat(s(psi), c(psi), 0), ca.horzcat(0, 0, 1))
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c(phi), -s(phi)), ca.horzcat(0, s(phi), c(phi)))
    ry = ca.vertcat(ca.horzcat(c(theta), 0, s(theta)), ca.horzcat(0, 1, 0), ca.horzcat(-s(theta), 0, c(theta)))
    return ca.mtimes([rz, rx, ry])


def model_acceleration(rotation_thrust_axis, thrust, params, drag=None, velocity=None):
    """q_ddot = -g e3 + R e3 u1 / m, model (1); with `drag` = [d_xy, d_z] (1/s) also the linear
    rotor drag -R D R^T q_dot, D = diag(d_xy, d_xy, d_z), written as
    -(d_xy q_dot + (d_z - d_xy) (z_B . q_dot) z_B) with z_B = R e3 (Faessler et al., RA-L 2018)."""
    m, g = params[0], params[1]
    acceleration = ca.vertcat(0, 0, -g) + rotation_thrust_axis * thrust / m
    if drag is None:
        return acceleration
    d_xy, d_z = drag[0], drag[1]
    along_thrust = (d_z - d_xy) * ca.dot(rotation_thrust_axis, velocity)
    return acceleration - (d_xy * velocity + along_thrust * rotation_thrust_axis)
