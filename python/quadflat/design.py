"""The design rule of issue 8: a working ``[controller]`` table for any RotorPy vehicle from its
``quad_params`` alone (docs/ROTORPY.md, "Default configuration rule").

The rule, in the controller's own terms (``quad-controller``: ``v_sm = -γ λ^ρ U(s, ṡ/λ, …)``,
crate docs of ``hosm``; ``U ∈ [-1, 1]``):

1. **Authority.** Around hover (each rotor at F_h = m g / 4), the largest torque per body axis
   that keeps the total thrust is ``τ_i = Σ_r |a_ri| ΔF`` with ``ΔF = min(F_max - F_h, F_h -
   F_min)`` and ``a_r`` the rotor's row of RotorPy's allocation (arm ``y_r``, ``-x_r``, and
   ``k_m / k_eta`` times the spin direction for yaw). So the angular acceleration authority is
   ``α_i = τ_i / I_i`` and, since x⁗ ≈ g θ̈ near hover (Eq. 1 differentiated twice), the snap
   authority of the horizontal channels is ``g · min(α_x, α_y)``.
2. **Amplitude.** The sliding term's amplitude ``A = γ λ^4`` of x, y, z is the smaller of the
   fraction ``authority_fraction`` (0.15) of that snap authority (the rest is left to the
   reference's own torques, the disturbance and the yaw channel) and ``lag_accuracy / τ_m^4``:
   a sign-based 4-SMC behind an actuator lag τ_m chatters with an amplitude of order
   ``A τ_m^4`` in s (real sliding of order ρ = 4 with respect to the parasitic time constant), so
   this bounds it by ``lag_accuracy`` (1.5 mm). Yaw: ``γ_4`` (with ``λ_4 = 1``) is the smaller of
   ``yaw_authority_fraction`` (0.1) of ``α_z`` and ``yaw_lag_accuracy / τ_m^2`` (ρ = 2; 10 mrad).
   Measured (docs/ROTORPY.md): a yaw gain beyond the yaw authority chatters the rotor pairs
   against each other, and through the lagged, quadratic rotors that costs thrust (the z error).
3. **Time scale.** ``λ = (A / normalized_gain)^(1/4)``: the law runs, in the time ``λ t``, with
   the fixed normalized gain ``γ = normalized_gain`` (50: the gain that works on both vehicles at
   λ = 1, issue 7), i.e. the same closed-loop shape on every vehicle, faster where the authority
   allows. (Lowering γ to raise λ at equal A oscillated in the study.)
4. **Differentiator.** Levant's differentiator of order 3 on the measured positions (order 1 on
   yaw) with ``L = 2 A + snap_bound`` (``L_ψ = γ_4``): a bound of ``|x⁗| ≤ |x*⁗| + |v_sm|`` with
   a factor 2 of margin for the transients (``L = A + snap_bound`` lagged in the study); this
   removes the drag bias of the model-based derivatives.
5. **Law.** Levant's quasi-continuous 4-SMC on x, y, z: the command is continuous away from
   s = ṡ = s̈ = s⃛ = 0, so the motor lag does not turn it into the A τ_m^4 chattering of the
   sign-based nested law (``position_law = "nested"``, Eq. 11: about 1 cm on the Crazyflie in
   the study, against 1 mm with this law); the SOSM of Eq. (11) on ψ.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

#: RotorPy's gravitational acceleration (``Multirotor.g``), m/s^2.
GRAVITY = 9.81

#: Defaults of the rule's options (see :func:`design_config`).
DEFAULTS: dict[str, Any] = {
    "sample_time": 1e-3,
    "linearization": "feedback",
    "derivative_source": "differentiator",
    "position_law": "quasi_continuous",
    "authority_fraction": 0.15,
    "yaw_authority_fraction": 0.1,
    "lag_accuracy": 1.5e-3,
    "yaw_lag_accuracy": 1e-2,
    "normalized_gain": 50.0,
    "snap_bound": 20.0,
}


@dataclass(frozen=True)
class Authority:
    """What the vehicle can do around hover: per-axis torque [N m] and angular acceleration
    [rad/s^2], and the snap authority of the horizontal channels [m/s^4]."""

    torque: tuple[float, float, float]
    angular_acceleration: tuple[float, float, float]
    snap: float


def authority(quad_params: Mapping[str, Any], gravity: float = GRAVITY) -> Authority:
    """Rule step 1. Raises ValueError when the rotors cannot hover (F_h outside [F_min, F_max])."""
    from .rotorpy import RotorGeometry

    geometry = RotorGeometry(quad_params)
    mass = float(quad_params["mass"])
    inertia = [float(quad_params[k]) for k in ("Ixx", "Iyy", "Izz")]
    hover = mass * gravity / 4
    margin = min(geometry.max_thrust - hover, hover - geometry.min_thrust)
    if not margin > 0:
        raise ValueError(
            f"quad_params: hover thrust per rotor {hover:.4g} N is outside the rotor range "
            f"[{geometry.min_thrust:.4g}, {geometry.max_thrust:.4g}] N"
        )
    torque = tuple(float(np.abs(geometry.f_to_tm[1 + i]).sum() * margin) for i in range(3))
    alpha = tuple(t / i for t, i in zip(torque, inertia))
    return Authority(torque=torque, angular_acceleration=alpha, snap=gravity * min(alpha[0], alpha[1]))


def _positive(name: str, value: Any) -> float:
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} = {value!r}: expected a finite value > 0")
    return v


def yaw_fraction_of(o: Mapping[str, Any]) -> float:
    f = _positive("yaw_authority_fraction", o["yaw_authority_fraction"])
    if f > 1:
        raise ValueError(f"yaw_authority_fraction = {f!r}: expected a value in (0, 1]")
    return f


def design_config(quad_params: Mapping[str, Any], **options: Any) -> dict[str, Any]:
    """The ``[controller]`` table of the rule (module doc) for a RotorPy vehicle.

    Options (defaults in :data:`DEFAULTS`): ``sample_time`` [s]; ``linearization``
    ("feedback"/"feedforward"); ``derivative_source`` ("differentiator"/"model");
    ``position_law`` ("quasi_continuous"/"nested"); ``authority_fraction`` (0, 1];
    ``normalized_gain`` γ (> 0); ``snap_bound`` [m/s^4], a bound of the reference's |x*⁗|.
    Unknown options raise ValueError naming them.
    """
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown}; expected some of {sorted(DEFAULTS)}")
    o = {**DEFAULTS, **options}
    fraction = _positive("authority_fraction", o["authority_fraction"])
    if fraction > 1:
        raise ValueError(f"authority_fraction = {fraction!r}: expected a value in (0, 1]")
    gain = _positive("normalized_gain", o["normalized_gain"])
    snap = _positive("snap_bound", o["snap_bound"])
    a = authority(quad_params)
    tau = float(quad_params.get("tau_m", 0.0))
    if not (np.isfinite(tau) and tau >= 0):
        raise ValueError(f"quad_params: tau_m = {tau!r}: expected a finite value >= 0")
    lag = _positive("lag_accuracy", o["lag_accuracy"])
    yaw_lag = _positive("yaw_lag_accuracy", o["yaw_lag_accuracy"])
    amplitude = fraction * a.snap
    yaw_amplitude = yaw_fraction_of(o) * a.angular_acceleration[2]
    if tau > 0:
        amplitude = min(amplitude, lag / tau**4)
        yaw_amplitude = min(yaw_amplitude, yaw_lag / tau**2)
    scale = (amplitude / gain) ** 0.25
    config: dict[str, Any] = {
        "linearization": o["linearization"],
        "sample_time": _positive("sample_time", o["sample_time"]),
        "position_law": o["position_law"],
        "gains": [gain, gain, gain, yaw_amplitude],
        "time_scales": [scale, scale, scale, 1.0],
        "derivative_source": o["derivative_source"],
    }
    if o["derivative_source"] == "differentiator":
        lip = 2 * amplitude + snap
        config["differentiator_lipschitz"] = [lip, lip, lip, yaw_amplitude]
    return config
