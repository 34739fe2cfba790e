"""A RotorPy controller: the flatness-based HOSM controller of ``quadflat`` behind RotorPy's
controller interface (``update(t, state, flat_output) -> dict``).

RotorPy (PyPI ``rotorpy`` 3.0.0, ``pip install ./python[rotorpy]``) is only needed to *run* it in
RotorPy's simulator; this module imports nothing from RotorPy, it reads RotorPy's dicts.

Conventions, taken from RotorPy's own code (``rotorpy/vehicles/multirotor.py``,
``rotorpy/controllers/quadrotor_control.py``) and tested against it (``python/tests``):

- world frame z up, gravity 9.81 m/s^2 (RotorPy's ``Multirotor.g``), as in model (1);
- ``state["q"]`` is the body-to-world rotation as a unit quaternion ``[i, j, k, w]`` (scalar last,
  scipy's ``Rotation.from_quat``); ``state["w"]`` the body-frame angular velocity, which is our
  (p, q, r); ``state["v"]`` the world-frame velocity;
- our attitude is ZXY Euler angles, R = Rz(psi) Rx(phi) Ry(theta), extracted from R as
  phi = atan2(R21, hypot(R20, R22)), theta = atan2(-R20, R22), psi = atan2(-R01, R11) (valid for
  |phi| < 90 deg, the flat maps' domain); psi is unwrapped from call to call (the first call takes
  the branch nearest the reference yaw);
- ``cmd_moment`` is the body-frame torque M in RotorPy's ``w_dot = I^-1 (M - w x I w)``, i.e.
  our u2 (``I w_dot = u2 - w x I w``) with no sign change, and ``cmd_thrust`` is our u1;
- rotor thrusts: RotorPy's allocation ``f_to_TM`` (rows: sum F_i; (r_i x e3)_x,y F_i; k_m/k_eta
  times the rotor direction F_i), inverted; rotor i at ``rotor_pos["r<i>"]``, spinning as
  ``rotor_directions`` (Hummingbird and Crazyflie: X layout, r1 front-left, directions
  [1, -1, 1, -1]). The controller's own plus-layout allocation is not used here.

Actuators (issue 20, docs/VEHICLES.md): the controller's (u1, u2) is the input it wants
*applied*; :class:`HosmController` turns it into rotor speeds through RotorPy's allocation and
the vehicle's thrust curve (``F = k_eta w^2``, inverted exactly by
``quad_controller::Vehicle::rotor_speed_command``), within ``[rotor_speed_min,
rotor_speed_max]``, and, when the design compensates the motor lag (``motor_lag`` in the
configuration: the rule's for slow motors with ``lag_compensation=True``), drives the speeds through
``quad_controller::lag``'s compensator, from its own prediction of the rotor speeds or, with
``rotor_speed_feedback=True``, from RotorPy's measured ``state["rotor_speeds"]``. Its
``control_abstraction`` is then ``"cmd_motor_speeds"``, else ``"cmd_ctbm"``. The returned dict
carries ``cmd_motor_speeds`` (within the limits), ``cmd_motor_thrusts`` (their thrusts) and
``cmd_thrust``, ``cmd_moment`` (with compensation: the wrench of those thrusts; without: (u1,
u2), which RotorPy allocates and clips to the same speeds), so a Multirotor built with any of the
three abstractions turns the same speeds; ``rotor_saturated``, per rotor whether the limits
clipped its speed command; and ``cmd_q``, ``cmd_w``: the attitude and body rates of the
reference (Eq. 3-4), which RotorPy's plotter reads (the simulator does not).

:func:`check_reference` samples a RotorPy trajectory before flying and refuses one beyond the
vehicle's authority or not a derivative chain (:class:`ReferenceInfeasible`), and
:meth:`HosmController.for_reference` builds the controller for it (the design's ``snap_bound``
raised to the reference's snap where the design does not cover it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Optional

import numpy as np

from ._native import Command, ControlError, Controller, LagCompensator, Vehicle, flat_to_input, flat_to_state

#: RotorPy's gravitational acceleration (``Multirotor.g``), m/s^2.
GRAVITY = 9.81

_POSITION_KEYS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")


def params_from_rotorpy(quad_params: Mapping[str, Any], gravity: float = GRAVITY) -> np.ndarray:
    """Our vehicle parameters ``[m, g, Ixx, Iyy, Izz]`` from RotorPy's ``quad_params`` dict.

    Raises ValueError for a missing key or a non-diagonal inertia (model (1) has a diagonal one).
    """
    try:
        mass, ixx, iyy, izz = (float(quad_params[k]) for k in ("mass", "Ixx", "Iyy", "Izz"))
        products = [float(quad_params.get(k, 0.0)) for k in ("Ixy", "Ixz", "Iyz")]
    except KeyError as e:
        raise ValueError(f"quad_params: missing key {e}") from None
    if any(p != 0.0 for p in products):
        raise ValueError(
            f"quad_params: products of inertia Ixy, Ixz, Iyz = {products}: model (1) needs a diagonal inertia"
        )
    return np.array([mass, gravity, ixx, iyy, izz])


def vehicle_from_rotorpy(quad_params: Mapping[str, Any]) -> Vehicle:
    """The vehicle description (:class:`quadflat.Vehicle`) of RotorPy's ``quad_params``, key for
    key with RotorPy's own meaning and defaults (``rotorpy/vehicles/multirotor.py``): mass;
    Ixx, Iyy, Izz (Ixy, Ixz, Iyz must be 0: model (1) has a diagonal inertia); ``rotor_pos``
    (in its dict order) and ``rotor_directions``; ``k_eta``, ``k_m`` (RotorPy's rotors are
    ``F = k_eta ω²``, ``M = k_m ω²``: no linear term); ``rotor_speed_min``/``_max``; ``tau_m``
    (RotorPy's one motor time constant, spin-up and down); ``k_d``, ``k_z`` (rotor drag; RotorPy
    takes 0 for a missing one, and so does this: the vehicle then lists ``rotor_drag`` among its
    ``defaults``). Gravity: RotorPy's 9.81.

    Raises ValueError naming a missing key (every key RotorPy itself requires is required here;
    ``tau_m`` included: it sets the rule's lag bound), a non-diagonal inertia, a rotor count
    other than 4, or what :class:`quadflat.Vehicle` refuses.
    """

    def number(key: str) -> float:
        if key not in quad_params:
            raise ValueError(f"quad_params: missing key {key!r}")
        return float(quad_params[key])

    products = [float(quad_params.get(k, 0.0)) for k in ("Ixy", "Ixz", "Iyz")]
    if any(p != 0.0 for p in products):
        raise ValueError(
            f"quad_params: products of inertia Ixy, Ixz, Iyz = {products}: model (1) needs a diagonal inertia"
        )
    for key in ("rotor_pos", "rotor_directions"):
        if key not in quad_params:
            raise ValueError(f"quad_params: missing key {key!r}")
    positions = [np.asarray(p, float).tolist() for p in quad_params["rotor_pos"].values()]
    directions = np.asarray(quad_params["rotor_directions"], float).tolist()
    if len(positions) != 4 or len(directions) != 4:
        raise ValueError(f"quad_params: {len(positions)} rotors, expected 4")
    keys: dict[str, Any] = {
        "mass": number("mass"),
        "gravity": GRAVITY,
        "inertia": [number(k) for k in ("Ixx", "Iyy", "Izz")],
        "rotor_positions": positions,
        "rotor_directions": directions,
        "thrust_curve": [number("k_eta"), 0.0],
        "moment_curve": [number("k_m"), 0.0],
        "rotor_speed_range": [number("rotor_speed_min"), number("rotor_speed_max")],
        "motor_time_constant": number("tau_m"),
    }
    if "k_d" in quad_params or "k_z" in quad_params:
        keys["rotor_drag"] = [float(quad_params.get(k, 0.0)) for k in ("k_d", "k_z")]
    return Vehicle(**keys)


class RotorGeometry:
    """RotorPy's rotor allocation and limits for one vehicle (``quad_params``).

    ``f_to_tm`` maps rotor thrusts [N] to [thrust N, moments N m] exactly as RotorPy builds it;
    ``min_thrust``/``max_thrust`` are k_eta * rotor_speed_{min,max}^2 [N].
    """

    def __init__(self, quad_params: Mapping[str, Any]):
        try:
            positions = [np.asarray(quad_params["rotor_pos"][k], float) for k in quad_params["rotor_pos"]]
            directions = np.asarray(quad_params["rotor_directions"], float)
            self.k_eta = float(quad_params["k_eta"])
            k_m = float(quad_params["k_m"])
            speed_min = float(quad_params["rotor_speed_min"])
            speed_max = float(quad_params["rotor_speed_max"])
        except KeyError as e:
            raise ValueError(f"quad_params: missing key {e}") from None
        if len(positions) != 4 or directions.shape != (4,):
            raise ValueError(f"quad_params: {len(positions)} rotors, expected 4")
        e3 = np.array([0.0, 0.0, 1.0])
        moments = np.column_stack([np.cross(r, e3)[:2] for r in positions])
        self.f_to_tm = np.vstack([np.ones(4), moments, (k_m / self.k_eta) * directions])
        self.tm_to_f = np.linalg.inv(self.f_to_tm)
        self.speed_min, self.speed_max = speed_min, speed_max
        self.min_thrust = self.k_eta * speed_min**2
        self.max_thrust = self.k_eta * speed_max**2

    def rotor_thrusts(self, u1: float, u2: np.ndarray) -> np.ndarray:
        """F1..F4 [N] giving thrust u1 and moments u2 (unclipped)."""
        return self.tm_to_f @ np.array([u1, u2[0], u2[1], u2[2]])

    def motor_speeds(self, thrusts: np.ndarray) -> np.ndarray:
        """Signed motor speeds [rad/s] for rotor thrusts, as RotorPy computes them."""
        s = thrusts / self.k_eta
        return np.sign(s) * np.sqrt(np.abs(s))


def rotation_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (body to world) of a unit quaternion ``[i, j, k, w]``."""
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def euler_zxy_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """(phi, theta, psi) with R = Rz(psi) Rx(phi) Ry(theta), |phi| <= 90 deg, psi in (-pi, pi]."""
    phi = math.atan2(r[2, 1], math.hypot(r[2, 0], r[2, 2]))
    theta = math.atan2(-r[2, 0], r[2, 2])
    psi = math.atan2(-r[0, 1], r[1, 1])
    return phi, theta, psi


def euler_zxy_from_quaternion(q: np.ndarray) -> tuple[float, float, float]:
    """(phi, theta, psi), ZXY, of a RotorPy quaternion ``[i, j, k, w]``."""
    return euler_zxy_from_rotation(rotation_from_quaternion(q))


def quaternion_from_euler_zxy(phi: float, theta: float, psi: float) -> np.ndarray:
    """RotorPy quaternion ``[i, j, k, w]`` of R = Rz(psi) Rx(phi) Ry(theta)."""

    def axis(k: int, angle: float) -> np.ndarray:
        q = np.zeros(4)
        q[k], q[3] = math.sin(angle / 2), math.cos(angle / 2)
        return q

    def product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        (ax, ay, az, aw), (bx, by, bz, bw) = a, b
        return np.array(
            [
                aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw,
                aw * bw - ax * bx - ay * by - az * bz,
            ]
        )

    q = product(product(axis(2, psi), axis(0, phi)), axis(1, theta))
    return q if q[3] >= 0 else -q


def wrap_angle(a: float) -> float:
    """a wrapped to (-pi, pi]."""
    w = math.remainder(a, 2 * math.pi)
    return math.pi if w == -math.pi else w


def jet_from_flat_output(flat_output: Mapping[str, Any]) -> np.ndarray:
    """Our jet (18) from RotorPy's flat output: ``x`` .. ``x_ddddot`` (3 each), ``yaw``,
    ``yaw_dot`` and ``yaw_ddot`` (0 when absent: RotorPy's controller template does not list it).

    Raises ValueError for a missing key or a wrong shape.
    """
    jet = np.empty(18)
    for order, key in enumerate(_POSITION_KEYS):
        if key not in flat_output:
            raise ValueError(f"flat_output: missing key {key!r}")
        value = np.asarray(flat_output[key], float)
        if value.shape != (3,):
            raise ValueError(f"flat_output[{key!r}]: expected shape (3,), got {value.shape}")
        jet[order:15:5] = value
    for order, key in enumerate(("yaw", "yaw_dot", "yaw_ddot")):
        if key not in flat_output and key != "yaw_ddot":
            raise ValueError(f"flat_output: missing key {key!r}")
        jet[15 + order] = float(flat_output.get(key, 0.0))
    return jet


class StateConverter:
    """RotorPy state dict -> our chi (12), with yaw unwrapped from call to call."""

    def __init__(self) -> None:
        self._psi: Optional[float] = None

    def reset(self) -> None:
        self._psi = None

    def __call__(self, state: Mapping[str, Any], reference_yaw: float = 0.0) -> np.ndarray:
        try:
            x, v, q, w = (np.asarray(state[k], float) for k in ("x", "v", "q", "w"))
        except KeyError as e:
            raise ValueError(f"state: missing key {e}") from None
        for key, value, size in (("x", x, 3), ("v", v, 3), ("q", q, 4), ("w", w, 3)):
            if value.shape != (size,):
                raise ValueError(f"state[{key!r}]: expected shape ({size},), got {value.shape}")
        phi, theta, psi = euler_zxy_from_quaternion(q)
        anchor = reference_yaw if self._psi is None else self._psi
        psi = anchor + wrap_angle(psi - anchor)
        self._psi = psi
        return np.array([x[0], x[1], x[2], phi, theta, psi, v[0], v[1], v[2], w[0], w[1], w[2]])


class HosmController:
    """The flatness-based HOSM controller (``quadflat.Controller``) as a RotorPy controller.

    HosmController(quad_params, config=None, rotor_speed_feedback=False, **options)

    quad_params: RotorPy's vehicle dict (e.g. ``rotorpy.vehicles.hummingbird_params.quad_params``):
        mass, Ixx, Iyy, Izz (products of inertia must be 0), rotor_pos, rotor_directions, k_eta,
        k_m, rotor_speed_min/max, tau_m (all required, :func:`vehicle_from_rotorpy`). The
        controller's model is [mass, 9.81, Ixx, Iyy, Izz].
    config: the keys of a scenario file's ``[controller]`` table (see ``quadflat.Controller``);
        missing keys take the paper's values, including sample_time = 1e-4 s.
    options: without ``config``, the options of the design rule of issue 8
        (:func:`quadflat.design.design_config`: sample_time, derivative_source, position_law,
        feedforward, authority_fraction, lag_compensation, ...); with neither, the rule's
        defaults, i.e. the study's best configuration derived from ``quad_params`` for the true
        state, which RotorPy's ``Environment`` feeds by default (differentiators on the measured
        positions, the motor lag compensated where the rule finds the motors slow). **With
        measured, noisy positions** (``use_mocap=True``, a real vehicle) use
        ``derivative_source="model", model="rotor_drag"``: the default fails from 0.1 mm of
        position noise on (docs/ROTORPY_DESIGN.md). ``derivative_source="estimator"`` puts the
        state and disturbance estimator (``quad_controller::estimator``, a Kalman filter on the
        measured position and velocity) in front of the sliding variables, its settings in
        ``estimator={...}`` (noise densities, ``accelerometer_noise_density`` to fuse RotorPy's
        ``Imu`` through :class:`ImuFeed`): an option, not the default. Giving both is an error.
    rotor_speed_feedback: with the lag compensation, start each sample's compensation from
        RotorPy's measured ``state["rotor_speeds"]`` (an inner rotor-speed loop) instead of the
        compensator's prediction.

    Sample time: the controller runs at its own Ts = ``config["sample_time"]``, on the samples
    t0, t0 + Ts, ... (t0 = the first update's t). Each ``update(t, ...)`` runs every sample that
    is due by t (t_k <= t, up to a millionth of Ts), all on the state and reference given at t,
    and returns the latest command; RotorPy then holds it over its own step. So with RotorPy's
    step equal to Ts (e.g. 1 kHz and Ts = 1e-3) there is one controller sample per update; with a
    shorter RotorPy step the command is held over several updates (zero-order hold at Ts); with a
    longer one (e.g. the paper's Ts = 1e-4 at 1 kHz) several samples run on the same measurement
    and only the last command reaches the vehicle, for RotorPy's whole step. That last case is
    refused (ValueError) with ``feedforward = "reference_rate"`` (the design rule's default): its
    v* is the rate of the reference between samples, which one reference for several samples
    would make 0; and with the lag compensation, whose prediction assumes each sample's command
    is held for Ts.

    ``update`` raises ``quadflat.ControlError`` when the controller refuses the sample (thrust or
    tilt outside the flat maps' domain, non-finite values); the sample's time is in the message.
    ``last_command`` is the latest :class:`quadflat.Command` (diagnostics included; its
    ``reference_excess`` names a design bound the reference exceeds), ``saturated_samples`` the
    number of samples with a rotor speed command clipped at a limit.
    """

    #: The RotorPy control abstraction of ``update``'s output (``cmd_thrust``, ``cmd_moment``);
    #: an instance whose design compensates the motor lag sets ``"cmd_motor_speeds"``.
    control_abstraction = "cmd_ctbm"

    def __init__(
        self,
        quad_params: Mapping[str, Any],
        config: Optional[Mapping[str, Any]] = None,
        rotor_speed_feedback: bool = False,
        **options: Any,
    ):
        if config is not None and options:
            raise ValueError(f"give either config or design options, not both (options: {sorted(options)})")
        self.params = params_from_rotorpy(quad_params)
        self.geometry = RotorGeometry(quad_params)
        #: The vehicle description (:func:`vehicle_from_rotorpy`): the rule's input and the thrust
        #: curve and speed range the rotor commands go through.
        self.vehicle = vehicle_from_rotorpy(quad_params)
        if config is None:
            # The rule's table: the options and the vehicle cross to Rust once.
            table = {"design": "authority", **options}
            self.controller = Controller(table, vehicle=self.vehicle)
        else:
            self.controller = Controller(dict(config), self.params)
        self.sample_time = self.controller.sample_time
        #: The resolved configuration as an explicit ``[controller]`` table.
        self.config = self.controller.explicit_config()
        resolved = self.config or {}
        # The reference-rate feedforward differences the references of consecutive samples, so
        # it needs a new reference every sample (see update).
        self._needs_fresh_reference = resolved.get("feedforward") == "reference_rate"
        lag = resolved.get("motor_lag")
        #: (tau, tau_c) [s] of the lag compensation, or None.
        self.motor_lag: Optional[tuple[float, float]] = (
            None if lag is None else (float(lag[0]), float(lag[1]))
        )
        if self.motor_lag is not None and self.motor_lag[0] != self.vehicle.motor_time_constant:
            raise ValueError(
                f"config motor_lag time constant {self.motor_lag[0]} s is not the vehicle's "
                f"{self.vehicle.motor_time_constant} s"
            )
        self.rotor_speed_feedback = bool(rotor_speed_feedback)
        #: The RotorPy control abstraction of ``update``'s output: rotor speeds when the lag is
        #: compensated (the compensation is in the rotor speeds), else thrust and moments.
        self.control_abstraction = "cmd_ctbm" if self.motor_lag is None else "cmd_motor_speeds"
        self._state = StateConverter()
        self._t0: Optional[float] = None
        self._samples = 0
        self._output: Optional[dict[str, Any]] = None
        self._compensator: Optional[LagCompensator] = None
        self.last_command: Optional[Command] = None
        self.saturated_samples = 0
        # Accelerometer samples by the time of the update whose state they were measured on.
        self._last_t: Optional[float] = None
        self._accelerometer: list[tuple[float, np.ndarray]] = []

    @classmethod
    def for_reference(
        cls,
        quad_params: Mapping[str, Any],
        trajectory: Any,
        t_final: float,
        rotor_speed_feedback: bool = False,
        check: bool = True,
        **options: Any,
    ) -> "HosmController":
        """The design rule's controller for one reference, or :class:`ReferenceInfeasible` before
        flying. The reference is sampled over [0, t_final] at the rule's Ts; where
        :data:`REFERENCE_SNAP_MARGIN` times its largest |x*⁗| exceeds what the design covers,
        the differentiators' L = 2 A + snap_bound, ``snap_bound`` is raised by the difference;
        then every sample is checked (:func:`check_jets`; ``check=False``: not checked, for
        isolating a cause only). ``trajectory.update`` must not depend on being called in order
        (RotorPy's circle, Lissajous, MinSnap; not ForwardYaw)."""
        if "config" in options:
            raise ValueError("for_reference designs the controller: give design options, not config")
        from .design import DEFAULTS, design_config

        sample_time = float(options.get("sample_time", DEFAULTS["sample_time"]))
        jets = sample_reference(trajectory, t_final, sample_time)
        needed = REFERENCE_SNAP_MARGIN * float(np.abs(jets[:, [4, 9, 14]]).max())
        # The design covers |x*⁗| <= 2 A + snap_bound, its differentiators' L (its
        # reference_bounds' snap): raise snap_bound by what is missing.
        covered = float(design_config(quad_params, **options)["reference_bounds"]["snap"])
        if needed > covered:
            bound = float(options.get("snap_bound", DEFAULTS["snap_bound"]))
            options = dict(options, snap_bound=bound + needed - covered)
        controller = cls(quad_params, rotor_speed_feedback=rotor_speed_feedback, **options)
        if check:
            fraction = float(options.get("authority_fraction", DEFAULTS["authority_fraction"]))
            check_jets(quad_params, jets, sample_time, controller, fraction)
        return controller

    def reset(self) -> None:
        """Forget the past: the next update re-initialises the controller at its t."""
        self._state.reset()
        self._t0 = None
        self._samples = 0
        self._output = None
        self._compensator = None
        self.last_command = None
        self.saturated_samples = 0
        self._last_t = None
        self._accelerometer = []

    @property
    def takes_accelerometer(self) -> bool:
        """Whether the controller's estimator fuses an accelerometer
        (``estimator={"accelerometer_noise_density": ...}``)."""
        estimator = (self.config or {}).get("estimator") or {}
        return estimator.get("accelerometer_noise_density") is not None

    def accelerometer(self, specific_force: Any) -> None:
        """An accelerometer sample [m/s^2] (body frame, RotorPy's ``Imu`` ``accel``) measured on
        the state of the last :meth:`update` (as RotorPy's loop measures it, :class:`ImuFeed`).
        The estimator takes it as the measurement at the controller sample of that time, at the
        next sample; a sample measured between two controller samples (RotorPy's step shorter
        than Ts) is not used.

        Raises ValueError for a wrong shape or a non-finite value, before the first update, or
        for a controller whose estimator takes no accelerometer."""
        f = np.asarray(specific_force, float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise ValueError(f"accelerometer: expected 3 finite numbers, got {specific_force!r}")
        if not self.takes_accelerometer:
            raise ValueError(
                'accelerometer: the controller takes none (derivative_source="estimator", '
                'estimator={"accelerometer_noise_density": ...})'
            )
        if self._last_t is None:
            raise ValueError("accelerometer: no update yet (the sample belongs to an update's state)")
        self._accelerometer = [(t, g) for t, g in self._accelerometer[-3:] if t != self._last_t]
        self._accelerometer.append((self._last_t, f))

    def _feed_accelerometer(self, t_k: float) -> None:
        """Hand the controller the accelerometer sample of the controller sample before t_k."""
        previous = t_k - self.sample_time
        for t, f in self._accelerometer:
            if abs(t - previous) <= 1e-6 * self.sample_time:
                self.controller.accelerometer(f)
                return

    def update(self, t: float, state: Mapping[str, Any], flat_output: Mapping[str, Any]) -> dict[str, Any]:
        """RotorPy's controller interface: the command for time t (see the class doc)."""
        jet = jet_from_flat_output(flat_output)
        chi = self._state(state, reference_yaw=jet[15])
        self._last_t = t
        measured = None
        if self.motor_lag is not None and (self._t0 is None or self.rotor_speed_feedback):
            try:
                measured = np.asarray(state["rotor_speeds"], float)
            except KeyError:
                raise ValueError(
                    "state: missing key 'rotor_speeds' (the lag compensation starts from the rotors' speeds)"
                ) from None
            if measured.shape != (4,) or not np.all(np.isfinite(measured)):
                raise ValueError(f"state['rotor_speeds']: expected 4 finite values, got {measured!r}")
        if self._t0 is None:
            self.controller.reset(t, chi, jet)
            self._t0 = t
            if self.motor_lag is not None:
                tau, tau_c = self.motor_lag
                self._compensator = LagCompensator(tau, tau_c, self.sample_time, measured.tolist())
        due = math.floor((t - self._t0) / self.sample_time + 1e-6) + 1
        if due - self._samples > 1 and (self._needs_fresh_reference or self.motor_lag is not None):
            why = 'feedforward = "reference_rate"' if self._needs_fresh_reference else "the lag compensation"
            raise ValueError(
                f"update at t = {t:.6f} s: {due - self._samples} controller samples on one update; "
                f"{why} needs one update per sample (RotorPy's step <= sample_time = "
                f'{self.sample_time} s), or use feedforward = "reference" and lag_compensation = False'
            )
        while self._samples < due:
            t_k = self._t0 + self._samples * self.sample_time
            try:
                if self._accelerometer:
                    self._feed_accelerometer(t_k)
                self.last_command = self.controller.step(t_k, chi, jet)
            except ControlError as e:
                raise ControlError(f"t = {t_k:.6f} s: {e}") from None
            self._samples += 1
            # One actuation per sample: the compensator's prediction advances by Ts each time.
            self._output = self._rotorpy_output(self.last_command, jet, measured)
            self.saturated_samples += any(self._output["rotor_saturated"])
        if self._output is None:
            raise ValueError(f"update: t is before the controller's first sample t0 = {self._t0}")
        return self._output

    def _rotorpy_output(
        self, command: Command, jet: np.ndarray, measured: Optional[np.ndarray]
    ) -> dict[str, Any]:
        g, v = self.geometry, self.vehicle
        speeds, saturated = v.rotor_speed_commands(g.rotor_thrusts(command.u1, command.u2).tolist())
        if self._compensator is None:
            # RotorPy allocates (u1, u2) and clips the speeds itself: the same speeds.
            cmd_thrust, cmd_moment = command.u1, command.u2
        else:
            feedback = measured.tolist() if self.rotor_speed_feedback else None
            low, high = v.rotor_speed_range
            speeds, clipped = self._compensator.command(speeds.tolist(), [low] * 4, [high] * 4, feedback)
            saturated = [a or b for a, b in zip(saturated, clipped)]
        thrusts = v.rotor_thrusts_at(speeds.tolist())
        if self._compensator is not None:
            wrench = g.f_to_tm @ thrusts
            cmd_thrust, cmd_moment = float(wrench[0]), wrench[1:]
        # The reference's attitude and body rates (Eq. 3-4): RotorPy's plots read them; the
        # simulator does not use them with cmd_ctbm.
        reference = flat_to_state(jet, self.params)["chi"]
        return {
            "cmd_thrust": cmd_thrust,
            "cmd_moment": cmd_moment,
            "cmd_motor_thrusts": thrusts,
            "cmd_motor_speeds": speeds,
            "rotor_saturated": saturated,
            "cmd_q": quaternion_from_euler_zxy(*reference[3:6]),
            "cmd_w": reference[9:12],
        }


#: :meth:`HosmController.for_reference`'s margin on the reference's largest snap.
REFERENCE_SNAP_MARGIN = 1.1

#: Relative tolerance of the derivative-chain check of :func:`check_jets` (on top of the
#: trapezoid rule's own error).
CHAIN_TOLERANCE = 1e-2


class ReferenceInfeasible(ValueError):
    """A reference the vehicle cannot fly with the design, found before flying: ``t`` [s], the
    first sample that fails, and ``reason``."""

    def __init__(self, t: float, reason: str):
        super().__init__(f"reference at t = {t:.4f} s: {reason}")
        self.t = t
        self.reason = reason


def sample_reference(trajectory: Any, t_final: float, sample_time: float) -> np.ndarray:
    """The jets (N, 18) of ``trajectory.update(t)`` at t = 0, Ts, ..., t_final."""
    if not (np.isfinite(t_final) and t_final > 0 and np.isfinite(sample_time) and sample_time > 0):
        raise ValueError(f"t_final = {t_final!r}, sample_time = {sample_time!r}: expected finite values > 0")
    steps = int(round(t_final / sample_time))
    return np.array([jet_from_flat_output(trajectory.update(k * sample_time)) for k in range(steps + 1)])


def check_jets(
    quad_params: Mapping[str, Any],
    jets: np.ndarray,
    sample_time: float,
    controller: HosmController,
    authority_fraction: float,
) -> None:
    """Raises :class:`ReferenceInfeasible` at the first sample (t = k * sample_time) of ``jets``
    that fails, the checks in this order:

    1. **a derivative chain**: per axis, the rate over each sample of x*, x*', x*'' equals the
       mean of the next derivative (the trapezoid rule) within the rule's own error (estimated
       from the change of the derivative after next) and :data:`CHAIN_TOLERANCE` of the next
       derivative's size (what the law and the
       reference-rate feedforward rely on; RotorPy's ``ThreeDCircularTraj`` with a z radius
       reports z*''' with the wrong sign);
    2. **the controller's own check of the whole reference** (``Controller.check_sampled_reference``,
       Rust's ``quad_controller::feasibility``, the one implementation): each sample within the
       flat maps' domain and the design's ``reference_bounds`` (snap, thrust, torque per axis,
       and the torque at the reference's attitude with the most the sliding term can add), and
       each pair of consecutive samples within the lag bound ((tau + Ts) |x*⁽⁵⁾| <= A,
       (tau + Ts) |dψ̈/dt| <= γ4, tau = tau_c where the design compensates the motors);
    3. **every rotor within authority**: the rotor thrusts of the reference's inputs (Eq. 5-6,
       RotorPy's allocation), led by the motor lag as the compensation drives them (speeds
       w* + tau_m dw*/dt), within [F_min + r, F_max - r], r = ``authority_fraction`` of the
       hover margin (the share of the rotors kept for the sliding term).
    """
    ts = sample_time
    rate = np.diff(jets, axis=0) / ts
    mean = 0.5 * (jets[1:] + jets[:-1])
    change = np.abs(np.diff(jets, axis=0))
    for axis in range(3):
        for order in range(3):
            i = 5 * axis + order
            # The trapezoid rule's own error, Ts^2/12 times the third derivative of x^(order),
            # about Ts/12 times the change of x^(order+2) over the sample (twice, for margin),
            # and the relative tolerance on the next derivative.
            size = np.maximum(np.abs(jets[1:, i + 1]), np.abs(jets[:-1, i + 1]))
            tolerance = change[:, i + 2] / 6 + CHAIN_TOLERANCE * size + 1e-9
            bad = np.nonzero(np.abs(rate[:, i] - mean[:, i + 1]) > tolerance)[0]
            if len(bad):
                k = int(bad[0])
                name = "xyz"[axis] + "'" * order
                raise ReferenceInfeasible(
                    (k + 1) * ts,
                    f"not a derivative chain: the rate of {name}* over the sample is {rate[k, i]:.6g}, "
                    f"the mean of its next derivative {mean[k, i + 1]:.6g}",
                )
    refused = controller.controller.check_sampled_reference(jets)
    if refused is not None:
        raise ReferenceInfeasible(*refused)
    g = controller.geometry
    tau = controller.vehicle.motor_time_constant
    inputs = flat_to_input(jets, controller.params)
    thrusts = np.column_stack([inputs["u1"], inputs["u2"]]) @ g.tm_to_f.T
    hover = float(controller.params[0]) * GRAVITY / 4
    reserve = authority_fraction * min(g.max_thrust - hover, hover - g.min_thrust)
    low, high = g.min_thrust + reserve, g.max_thrust - reserve
    speeds = np.sqrt(np.maximum(thrusts, 0.0) / g.k_eta)
    led = speeds.copy()
    led[1:] += tau * np.diff(speeds, axis=0) / ts
    led_thrusts = np.where(thrusts < 0, thrusts, g.k_eta * np.sign(led) * led * led)
    excess = np.maximum(low - led_thrusts, led_thrusts - high)
    bad = np.nonzero((excess > 0).any(axis=1))[0]
    if len(bad):
        k = int(bad[0])
        rotor = int(np.argmax(excess[k]))
        raise ReferenceInfeasible(
            k * ts,
            f"rotor {rotor + 1} needs {led_thrusts[k, rotor]:.4g} N "
            f"(its thrust {thrusts[k, rotor]:.4g} N led by "
            f"the motor lag tau_m = {tau} s), outside [{low:.4g}, {high:.4g}] N: the rotors' range less "
            f"the share authority_fraction = {authority_fraction} of the hover margin kept for the law",
        )


def check_reference(
    quad_params: Mapping[str, Any], trajectory: Any, t_final: float, controller: HosmController
) -> None:
    """:func:`check_jets` on ``trajectory`` sampled at ``controller``'s Ts over [0, t_final]
    (:func:`sample_reference`), with the design rule's default authority fraction."""
    from .design import DEFAULTS

    jets = sample_reference(trajectory, t_final, controller.sample_time)
    check_jets(quad_params, jets, controller.sample_time, controller, float(DEFAULTS["authority_fraction"]))


class ImuFeed:
    """RotorPy's estimator hook (``Environment(..., estimator=ImuFeed(controller))``) that hands
    RotorPy's ``Imu`` accelerometer to a :class:`HosmController` whose estimator fuses it with the
    motion capture (``derivative_source="estimator"``, ``estimator={"accelerometer_noise_density":
    ...}``: the fusion is the Rust estimator's, ``quad_controller::estimator``, (E6) there).

    RotorPy calls ``step(ground_truth_state, control, imu_measurement, mocap_measurement)`` before
    every ``controller.update`` with the IMU sample of the previous step's state: this passes
    ``imu_measurement["accel"]`` to :meth:`HosmController.accelerometer` and never reads the
    ground truth (the motion capture reaches the controller through ``update``, with
    ``use_mocap=True``). It returns RotorPy's estimator dict: ``filter_state`` = the controller's
    estimate after its last sample: position, velocity, disturbance acceleration and its rate,
    each x, y, z (12), and ``covariance`` its 12 x 12 covariance (the axes are independent and
    share one 4 x 4 covariance).

    Raises ValueError if the controller's estimator takes no accelerometer.
    """

    def __init__(self, controller: HosmController):
        if not controller.takes_accelerometer:
            raise ValueError(
                'ImuFeed: the controller takes no accelerometer (derivative_source="estimator", '
                'estimator={"accelerometer_noise_density": ...})'
            )
        self.controller = controller

    def step(
        self,
        ground_truth_state: Mapping[str, Any],
        controller_command: Mapping[str, Any],
        imu_measurement: Mapping[str, Any],
        mocap_measurement: Mapping[str, Any],
    ) -> dict[str, Any]:
        del ground_truth_state  # never read: an estimator sees the sensors only
        self.controller.accelerometer(imu_measurement["accel"])
        estimate = self.controller.controller.estimate()
        if estimate is None:
            return {"filter_state": np.zeros(12), "covariance": np.zeros((12, 12))}
        keys = ("position", "velocity", "disturbance", "disturbance_rate")
        return {
            "filter_state": np.concatenate([estimate[k] for k in keys]),
            "covariance": np.kron(estimate["covariance"], np.eye(3)),
        }
