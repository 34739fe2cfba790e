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
2. **Amplitude.** The sliding term's amplitude ``A = γ λ^4`` is the fraction ``authority_fraction``
   of that snap authority (the rest is the reference's own torques, the disturbance and the yaw
   channel), the same for x, y and z; yaw: ``A_ψ = γ_4 λ_4^2`` = the same fraction of ``α_z``.
3. **Time scale.** ``λ = (A / normalized_gain)^(1/4)`` (``λ_4 = (A_ψ / normalized_gain)^(1/2)``):
   the law then runs, in the time ``λ t``, with the fixed normalized gain ``γ = normalized_gain``,
   i.e. the same closed-loop shape on every vehicle, only faster where the authority is larger.
4. **Differentiator.** Levant's differentiator of order 3 on the measured positions (order 1 on
   yaw) with ``L = A + snap_bound`` (``L_ψ = A_ψ``): the bound of ``|x⁗| ≤ |x*⁗| + |v_sm|``.
5. **Law.** Levant's quasi-continuous 4-SMC on x, y, z (the command is continuous away from the
   origin, so the rotors do not chatter), the SOSM of Eq. (11) on ψ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

#: RotorPy's gravitational acceleration (``Multirotor.g``), m/s^2.
GRAVITY = 9.81

#: Defaults of the rule's options (see :func:`design_config`).
DEFAULTS: dict[str, Any] = {
    "sample_time": 1e-3,
    "linearization": "feedback",
    "derivative_source": "differentiator",
    "position_law": "nested",
    "authority_fraction": 0.1,
    "yaw_authority_fraction": 0.1,
    "lag_accuracy": 1e-3,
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
        lip = amplitude + snap
        config["differentiator_lipschitz"] = [lip, lip, lip, yaw_amplitude]
    return config
