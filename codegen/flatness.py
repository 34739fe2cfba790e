"""The derived flat maps: the CasADi SX Functions that are emitted as Rust.

Two model variants of one derivation: model (1) of the paper (`flat_to_state`, ...) and model (1)
with linear rotor drag (`drag_flat_to_state`, ...; Faessler, Franchi, Scaramuzza, RA-L 2018):
q_ddot = -g e3 + (u1/m) z_B - R D R^T q_dot, D = diag(d_xy, d_xy, d_z). Since
R D R^T = d_xy I + (d_z - d_xy) z_B z_B^T,
    alpha := q_ddot + g e3 + d_xy q_dot = (u1/m - (d_z - d_xy) z_B . q_dot) z_B,
so the attitude is the paper's with alpha shifted by d_xy q_dot (z_B = alpha/|alpha|, and
alpha_dot = jerk + d_xy q_ddot takes the place of the jerk in p, q), the thrust is
u1 = m (|alpha| + (d_z - d_xy) z_B . q_dot), and the rotational dynamics (no drag torque) and
everything derived from u1 and omega by differentiation along the jet are unchanged. With
drag = None the code below builds exactly the paper's expressions (the same tapes).

Cost-conscious formulation (the emitted code is what the controller runs every step):
- The attitude is built algebraically from the thrust direction alpha and the heading
  x_C = [cos psi, sin psi, 0] (no Euler angles, no atan2/tan): z_B = alpha/|alpha|,
  y_B = (alpha x x_C)/|alpha x x_C|, x_B = y_B x z_B, R = [x_B y_B z_B]. This is
  R = Rz(psi) Rx(phi) Ry(theta) with phi, theta of Eq. (4) (checked numerically in `selfcheck.py`).
  p, q, r of Eq. (4) use the columns of R expanded in alpha and x_C (see `FlatAttitude`).
- Every time derivative is the symbolic directional derivative along the jet (`JetDerivative`), so
  flat_to_input and linearizing_law need only sin psi, cos psi and two square roots.
- flat_to_state returns phi, theta as angles (the two atan2 of Eq. (4)); their arguments reuse the
  square root of the y_B normalization, since |alpha x x_C|^2 = (sigma3'' + g)^2 + (s psi sigma1'' - c psi sigma2'')^2.
"""

import casadi as ca

from contract import DRAG_PREFIX, SIGNATURE_BY_NAME, jet_index
from symbolic import (
    JetDerivative,
    chain_vector,
    euler_rotation,
    jet_from_z_and_v,
    make_function,
    make_inputs,
    model_acceleration,
    rigid_body_torque,
)


class FlatAttitude:
    """Thrust, attitude and body rates as algebraic functions of the jet, Eq. (4)-(5).

    With alpha, the heading x_C = [c psi, s psi, 0], y = alpha x x_C, c = alpha . x_C (= |alpha| s theta),
    |y| = |alpha| c theta and s = alpha . alpha, the columns of R are
    z_B = alpha/|alpha|, y_B = y/|y|, x_B = y_B x z_B = (s x_C - c alpha)/(|y| |alpha|),
    so that Eq. (4) reads (m/u1 = 1/|alpha|; R31 = -c alpha3/(|y| |alpha|), R33 = alpha3/|alpha|):
    p = -(y . alpha_dot)/(|y| |alpha|), q = (s x_C . alpha_dot - c alpha . alpha_dot)/(|y| s)
    (alpha_dot = jerk for model (1)),
    r = t theta (p - R31 psi_dot) + R33 psi_dot = (c/|y|) p + psi_dot alpha3 |alpha|/|y|^2
    (t theta = -R31/R33 = c/|y|, and |y|^2 + c^2 = s).

    With linear rotor drag (`drag` = [d_xy, d_z], module doc) alpha is shifted by d_xy q_dot, alpha_dot =
    jerk + d_xy q_ddot and u1 = m (|alpha| + (d_z - d_xy) z_B . q_dot).
    """

    def __init__(self, jet, params, drag=None):
        m, g = params[0], params[1]
        self.alpha = chain_vector(jet, 2) + ca.vertcat(0, 0, g)
        alpha_dot = chain_vector(jet, 3)
        if drag is not None:
            d_xy = drag[0]
            self.alpha = self.alpha + d_xy * chain_vector(jet, 1)
            alpha_dot = alpha_dot + d_xy * chain_vector(jet, 2)
        psi, psi_dot = jet[jet_index(3, 0)], jet[jet_index(3, 1)]
        self.heading = ca.vertcat(ca.cos(psi), ca.sin(psi), 0)
        self.y_direction = ca.cross(self.alpha, self.heading)
        self.sin_theta_scaled = ca.dot(self.alpha, self.heading)
        self.sq_alpha = ca.sumsqr(self.alpha)
        self.norm_alpha = ca.sqrt(self.sq_alpha)
        # |y|^2 = alpha3^2 + (s psi alpha1 - c psi alpha2)^2, as under the square root of Eq. (4)'s theta.
        sq_y = self.alpha[2] ** 2 + self.y_direction[2] ** 2
        self.norm_y = ca.sqrt(sq_y)
        if drag is None:
            self.u1 = m * self.norm_alpha
        else:
            along_thrust = (drag[1] - drag[0]) * ca.dot(self.alpha, chain_vector(jet, 1)) / self.norm_alpha
            self.u1 = m * (self.norm_alpha + along_thrust)
        p = -ca.dot(self.y_direction, alpha_dot) / (self.norm_y * self.norm_alpha)
        q = (self.sq_alpha * ca.dot(self.heading, alpha_dot) - self.sin_theta_scaled * ca.dot(self.alpha, alpha_dot)) / (
            self.norm_y * self.sq_alpha
        )
        r = (self.sin_theta_scaled / self.norm_y) * p + psi_dot * self.alpha[2] * self.norm_alpha / sq_y
        self.omega = ca.vertcat(p, q, r)

    def rotation(self):
        """R = [x_B y_B z_B] (used by the self-check against Rz(psi) Rx(phi) Ry(theta))."""
        z_b = self.alpha / self.norm_alpha
        y_b = self.y_direction / self.norm_y
        return ca.horzcat(ca.cross(y_b, z_b), y_b, z_b)

    def phi(self):
        """phi = atan2(s psi sigma1'' - c psi sigma2'', sigma3'' + g), Eq. (4)."""
        return ca.atan2(self.y_direction[2], self.alpha[2])

    def theta(self):
        """theta = atan2(s psi sigma2'' + c psi sigma1'', sqrt((sigma3'' + g)^2 + (s psi sigma1'' - c psi sigma2'')^2)), Eq. (4)."""
        return ca.atan2(self.sin_theta_scaled, self.norm_y)


def _inputs(name):
    """The signature of map `name` and its input symbols; `drag` is None for the paper's model."""
    sig = SIGNATURE_BY_NAME[name]
    inputs = make_inputs(sig)
    named = {port.name: symbol for port, symbol in zip(sig.inputs, inputs)}
    return sig, inputs, named, named.get("drag")


def _flat_to_state(prefix):
    sig, inputs, named, drag = _inputs(prefix + "flat_to_state")
    jet, params = named["jet"], named["params"]
    att = FlatAttitude(jet, params, drag)
    position = chain_vector(jet, 0)
    velocity = chain_vector(jet, 1)
    chi = ca.vertcat(position, att.phi(), att.theta(), jet[jet_index(3, 0)], velocity, att.omega)
    return make_function(sig, inputs, [chi, att.u1])


def _flat_to_input(prefix):
    sig, inputs, named, drag = _inputs(prefix + "flat_to_input")
    jet, params = named["jet"], named["params"]
    att = FlatAttitude(jet, params, drag)
    d = JetDerivative(jet)
    u1_dot = d(att.u1)
    u1_ddot = d(u1_dot)
    u2 = rigid_body_torque(params[2:5], att.omega, d(att.omega))
    outputs = [att.u1, u1_dot, u1_ddot, u2]
    d.check_closed(sig.name, outputs)
    return make_function(sig, inputs, outputs)


def _state_to_flat(prefix):
    sig, inputs, named, drag = _inputs(prefix + "state_to_flat")
    chi, xi, xi_dot, params = named["chi"], named["xi"], named["xi_dot"], named["params"]
    phi, theta, psi = chi[3], chi[4], chi[5]
    omega = chi[9:12]
    # Acceleration from the model with u1 = xi, as a function of a symbolic R (and, with drag, of
    # the velocity); its time derivative along the model (R' = R S(omega), xi' = xi_dot, and the
    # velocity's derivative the acceleration itself) by symbolic differentiation; then R := R(Phi).
    r_sym = ca.SX.sym("R", 3, 3)
    if drag is None:
        acceleration = model_acceleration(r_sym[:, 2], xi, params)
        jerk = ca.jtimes(
            acceleration,
            ca.vertcat(ca.vec(r_sym), xi),
            ca.vertcat(ca.vec(ca.mtimes(r_sym, ca.skew(omega))), xi_dot),
        )
    else:
        velocity = chi[6:9]
        acceleration = model_acceleration(r_sym[:, 2], xi, params, drag, velocity)
        jerk = ca.jtimes(
            acceleration,
            ca.vertcat(ca.vec(r_sym), xi, velocity),
            ca.vertcat(ca.vec(ca.mtimes(r_sym, ca.skew(omega))), xi_dot, acceleration),
        )
    acceleration, jerk = ca.substitute([acceleration, jerk], [r_sym], [euler_rotation(phi, theta, psi)])
    # omega = M(phi, theta) Phi_dot: c(theta) r - s(theta) p = c(phi) psi_dot.
    psi_dot = (ca.cos(theta) * omega[2] - ca.sin(theta) * omega[0]) / ca.cos(phi)
    z = []
    for axis in range(3):
        z += [chi[axis], chi[6 + axis], acceleration[axis], jerk[axis]]
    z += [psi, psi_dot]
    return make_function(sig, inputs, [ca.vertcat(*z)])


def _linearizing_law(prefix, flat_to_input):
    sig, inputs, named, drag = _inputs(prefix + "linearizing_law")
    model = [named["params"]] if drag is None else [named["params"], drag]
    _u1, _u1_dot, u1_ddot, u2 = flat_to_input(jet_from_z_and_v(named["z"], named["v"]), *model)
    return make_function(sig, inputs, [u1_ddot, u2])


def _model_variant(prefix):
    flat_to_input = _flat_to_input(prefix)
    return {
        prefix + "flat_to_state": _flat_to_state(prefix),
        prefix + "flat_to_input": flat_to_input,
        prefix + "state_to_flat": _state_to_flat(prefix),
        prefix + "linearizing_law": _linearizing_law(prefix, flat_to_input),
    }


def build_functions():
    """The derived maps, in contract order, as {name: casadi.Function}: the paper's four, then
    their variants for the model with linear rotor drag."""
    return {**_model_variant(""), **_model_variant(DRAG_PREFIX)}
