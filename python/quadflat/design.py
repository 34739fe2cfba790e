"""The design rule of issue 8: a working ``[controller]`` table for any RotorPy vehicle from its
``quad_params`` alone (docs/ROTORPY.md, "Default configuration rule").

``quad_params`` is read once, into the vehicle description :class:`quadflat.Vehicle`
(:func:`quadflat.rotorpy.vehicle_from_rotorpy`: RotorPy's keys, key for key); everything after
that is Rust: the authority (``quad_controller::Vehicle::authority``), the rule
(``quad_controller::design``) and the ``[controller]`` schema that names and checks the options
(``quad_controller::schema``), so the Rust controller, ``quadsim`` (``[controller] design =
"authority"`` with a ``[vehicle]`` table) and Python share one implementation, and
:data:`DEFAULTS` are the schema's own.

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
   **Slow motors** (issue 20, docs/VEHICLES.md): with ``lag_compensation=True`` (an option;
   default False: on the Crazyflie at 500 Hz it misses a goal flight of docs/ROTORPY_DESIGN.md
   that the default meets) the
   rotors are driven through ``quad_controller::lag``'s compensator (in
   :class:`quadflat.rotorpy.HosmController`), which makes them respond with ``τ_c ≤ τ_m`` but
   multiplies the law's switching by ``τ_m / τ_c`` on its way to them; the rule bounds both, the
   lag chattering ``A τ_c^4 ≤ lag_accuracy`` and the amplified switching ``A τ_m / τ_c ≤
   authority_fraction · snap``, and takes the largest A: ``τ_c^5 = lag_accuracy τ_m /
   (authority_fraction · snap)`` when that is below τ_m (the Crazyflie's 72 ms: τ_c = 41.5 ms,
   A = 506 m/s^4 instead of 56), else no compensation and the A above (the Hummingbird's 5 ms).
   The table then carries ``motor_lag = [τ_m, τ_c]``.
3. **Time scale.** ``λ = (A / normalized_gain)^(1/4)``: the law runs, in the time ``λ t``, with
   the fixed normalized gain ``γ = normalized_gain`` (50: the gain that works on both vehicles at
   λ = 1, issue 7), i.e. the same closed-loop shape on every vehicle, faster where the authority
   allows. (Lowering γ to raise λ at equal A oscillated in the study.)
4. **Sliding variables.** By default Levant's differentiator of order 3 on the measured
   positions (order 1 on yaw) with ``L = 2 A + snap_bound`` (``L_ψ = γ_4``), a bound of
   ``|x⁗| ≤ |x*⁗| + |v_sm|`` with a factor 2 of margin: output feedback, so RotorPy's drag, lag
   and wind become a term of x⁗ that the 4-SMC rejects rather than a bias of the sliding vector.
   It meets the goal on every noise-free flight of the study (held-out vehicles included), i.e.
   with the true state that RotorPy's ``Environment`` feeds by default (``use_mocap=False``); it
   fails with measured positions: already at 1 % of RotorPy's default motion-capture noise
   (0.11 mm per sample) and it diverges with all of it (docs/ROTORPY_DESIGN.md, "RotorPy's
   motion-capture noise"). **With measured positions use** ``derivative_source = "model", model =
   "rotor_drag"`` (s̈, s⃛ from the measured attitude and rates and the commanded thrust through
   the controller's model with RotorPy's rotor drag): it holds at every noise level of the
   study and never diverged, but the wind is a bias it cannot see.
   ``differentiator_input = "model"`` tells the differentiator the law's v as the known x⁗
   (``L = unmodelled_snap``, a bound of ``|x⁗ − v|``); ``disturbance_bandwidth`` [rad/s] adds an
   observer's estimate of the unmodelled acceleration to the model-based s̈ (both tried for the
   noise and not adopted).
5. **Law.** Levant's quasi-continuous 4-SMC on x, y, z: the command is continuous away from
   s = ṡ = s̈ = s⃛ = 0, so the motor lag does not turn it into the A τ_m^4 chattering of the
   sign-based nested law (``position_law = "nested"``, Eq. 11: about 1 cm on the Crazyflie in
   the study, against 1 mm with this law); the SOSM of Eq. (11) on ψ.
6. **Feedforward.** v* of Eq. (10) is the rate of the reference's x⃛*, ψ̇* over the last sample
   (``feedforward = "reference_rate"``), not its x*⁗, ψ̈* (``"reference"``, the paper): within
   ``Ts/2 · max|x*⁽⁵⁾|`` of it on a consistent reference, and 0 where the reference holds still
   but reports a snap (RotorPy's ``MinSnap`` after its end: a constant x*⁗ ≠ 0 with x⃛* = 0,
   which drove the Crazyflie 0.7 m off in 10-s flights; docs/ROTORPY_DESIGN.md).

Option ``model = "rotor_drag"`` (default ``"rigid_body"``, model (1)) gives the controller's model
RotorPy's rotor drag, linearized at hover (``quad_controller::Vehicle::rotor_drag``): RotorPy
applies ``H_i = -ω_i K v_i`` at each rotor (``K = diag(k_d, k_d, k_z)``, ``v_i`` the rotor hub's
body-frame airspeed;
``Multirotor.compute_body_wrench``), so with every rotor at the hover speed
``ω_h = sqrt(m g / (4 k_eta))`` and the hubs' ``ω × r_i`` terms summing to zero (Σ r_i = 0), the
drag per unit mass is ``-diag(d_xy, d_xy, d_z) Rᵀ v`` with ``d_xy = 4 k_d ω_h / m`` and
``d_z = 4 k_z ω_h / m`` — the model of the ``drag_*`` flat maps (``[controller] rotor_drag``).
RotorPy's parasitic drag (``c_D``, quadratic) and translational lift (``k_h``) stay unmodelled.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from . import _native
from ._native import Controller

#: The rule's options and their defaults: the keys of the ``[controller]`` table that
#: ``design = "authority"`` reads (``quad_controller::schema::ControllerTable::rule_defaults``,
#: i.e. ``DesignRule::DEFAULT``; ``disturbance_bandwidth``, unset by default, is absent).
DEFAULTS: dict[str, Any] = _native.design_defaults()


@dataclass(frozen=True)
class Authority:
    """What the vehicle can do around hover: per-axis torque [N m] and angular acceleration
    [rad/s^2], and the snap authority of the horizontal channels [m/s^4]."""

    torque: tuple[float, float, float]
    angular_acceleration: tuple[float, float, float]
    snap: float


def authority(quad_params: Mapping[str, Any]) -> Authority:
    """Rule step 1 for a RotorPy vehicle. Raises ValueError when the rotors cannot hover (F_h
    outside [F_min, F_max]) or a key is missing or invalid."""
    from .rotorpy import vehicle_from_rotorpy

    torque, alpha, snap = vehicle_from_rotorpy(quad_params).authority
    return Authority(torque=tuple(torque), angular_acceleration=tuple(alpha), snap=snap)


def rotor_drag(quad_params: Mapping[str, Any]) -> tuple[float, float]:
    """``(d_xy, d_z)`` [1/s]: RotorPy's rotor drag per unit mass at the hover rotor speed
    ``ω_h`` (module doc), ``4 k_d ω_h / m`` and ``4 k_z ω_h / m``."""
    from .rotorpy import vehicle_from_rotorpy

    return vehicle_from_rotorpy(quad_params).rotor_drag


def design_config(quad_params: Mapping[str, Any], **options: Any) -> dict[str, Any]:
    """The explicit ``[controller]`` table of the rule (module doc) for a RotorPy vehicle: the
    keys the rule set (``gains``, ``time_scales``, ``differentiator_lipschitz``, ``rotor_drag``
    with ``model = "rotor_drag"``) beside the choices, usable with :class:`quadflat.Controller`
    or in a scenario file.

    Options (defaults in :data:`DEFAULTS`): ``sample_time`` [s]; ``linearization``
    ("feedback"/"feedforward"); ``derivative_source`` ("differentiator"/"model");
    ``position_law`` ("quasi_continuous"/"nested"); ``feedforward`` ("reference": v* = x*⁗,
    ψ̈*, Eq. 10 / "reference_rate": v* the rate of x⃛*, ψ̇* over the last sample,
    ``quad_controller::FeedforwardSource``); ``authority_fraction`` (0, 1];
    ``yaw_authority_fraction`` (0, 1]; ``lag_accuracy`` [m], ``yaw_lag_accuracy`` [rad];
    ``normalized_gain`` γ (> 0); ``snap_bound`` [m/s^4], a bound of the reference's |x*⁗|;
    ``model`` ("rigid_body"/"rotor_drag": the controller's model with :func:`rotor_drag`, key
    ``rotor_drag`` of the table; zero drag for a vehicle without ``k_d``, ``k_z``);
    ``differentiator_input`` ("none"/"model"), ``unmodelled_snap`` [m/s^4] (with
    ``differentiator_input = "model"`` only); ``disturbance_bandwidth`` [rad/s] or None (module
    doc, step 4); ``lag_compensation`` (default False; True: drive slow motors through the lag
    compensation, module doc step 2). Unknown options and values outside these sets raise
    ValueError naming them. Besides the rule's gains the table carries ``thrust_range`` (the
    collective range of the rotors: the extension stays within it), ``reference_bounds`` (what
    the design assumes of the reference, checked every sample: ``quad_controller::feasibility``)
    and, with the compensation, ``motor_lag``.
    """
    from .rotorpy import vehicle_from_rotorpy

    table = {"design": "authority", **options}
    controller = Controller(table, vehicle=vehicle_from_rotorpy(quad_params))
    return controller.explicit_config()
