"""Type stubs of the extension module quadflat._native (Rust, PyO3). Docstrings with units are
on the functions themselves (``help(quadflat.flat_to_state)``)."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt
from typing_extensions import TypeAlias

ArrayLike = npt.ArrayLike
FloatArray: TypeAlias = npt.NDArray[np.float64]

def flat_to_state(jet: ArrayLike, params: ArrayLike) -> dict[str, FloatArray]:
    """Eq. (3)-(5): ``{"chi": (12,) | (N, 12), "u1": () | (N,)}`` from ``jet`` (18) and
    ``params`` [m g Ixx Iyy Izz]."""

def flat_to_input(jet: ArrayLike, params: ArrayLike) -> dict[str, FloatArray]:
    """Eq. (5)-(6): ``{"u1", "u1_dot", "u1_ddot": () | (N,), "u2": (3,) | (N, 3)}``."""

def state_to_flat(
    chi: ArrayLike, xi: ArrayLike, xi_dot: ArrayLike, params: ArrayLike
) -> dict[str, FloatArray]:
    """Inverse map: ``{"z": (14,) | (N, 14)}`` from ``chi`` (12), ``xi``, ``xi_dot`` (scalars
    or (N,))."""

def linearizing_law(z: ArrayLike, v: ArrayLike, params: ArrayLike) -> dict[str, FloatArray]:
    """Eq. (7): ``{"xi_ddot": () | (N,), "u2": (3,) | (N, 3)}`` from ``z`` (14) and ``v`` (4)."""

def drag_flat_to_state(jet: ArrayLike, params: ArrayLike, drag: ArrayLike) -> dict[str, FloatArray]:
    """:func:`flat_to_state` of the model with linear rotor drag, ``drag`` = [d_xy d_z] (1/s)."""

def drag_flat_to_input(jet: ArrayLike, params: ArrayLike, drag: ArrayLike) -> dict[str, FloatArray]:
    """:func:`flat_to_input` of the model with linear rotor drag, ``drag`` = [d_xy d_z] (1/s)."""

def drag_state_to_flat(
    chi: ArrayLike, xi: ArrayLike, xi_dot: ArrayLike, params: ArrayLike, drag: ArrayLike
) -> dict[str, FloatArray]:
    """:func:`state_to_flat` of the model with linear rotor drag, ``drag`` = [d_xy d_z] (1/s)."""

def drag_linearizing_law(
    z: ArrayLike, v: ArrayLike, params: ArrayLike, drag: ArrayLike
) -> dict[str, FloatArray]:
    """:func:`linearizing_law` of the model with linear rotor drag, ``drag`` = [d_xy d_z] (1/s)."""

ConfigValue: TypeAlias = Union[bool, int, float, str, Sequence[ConfigValue], Mapping[str, ConfigValue]]

class ControlError(RuntimeError):
    """The controller produced no command (the Rust ControlError's text)."""

class Diagnostics:
    @property
    def z(self) -> FloatArray:
        """(14,) the state the linearizing law used."""
    @property
    def sliding(self) -> FloatArray:
        """(4, 4) s, s', s'', s''' per channel x, y, z, psi (Eq. 9)."""
    @property
    def v(self) -> FloatArray:
        """(4,) v = v* + v_sm (Eq. 10)."""
    @property
    def xi(self) -> float:
        """Thrust state xi [N] at the start of the sample."""
    @property
    def xi_dot(self) -> float:
        """d(xi)/dt [N/s] at the start of the sample."""
    @property
    def xi_ddot(self) -> float:
        """d2(xi)/dt2 [N/s^2] held over the sample."""

class Command:
    @property
    def u1(self) -> float:
        """Total thrust [N]."""
    @property
    def u2(self) -> FloatArray:
        """(3,) body torques [N m]."""
    @property
    def rotor_thrusts(self) -> Optional[FloatArray]:
        """(4,) F1..F4 [N] if the allocation is on, else None."""
    @property
    def saturated(self) -> bool:
        """Whether the allocation clipped the request."""
    @property
    def reference_excess(self) -> Optional[str]:
        """The design bound the sample's reference exceeds, or None."""
    @property
    def diagnostics(self) -> Diagnostics: ...

class Vehicle:
    """The vehicle description (``quad_controller::Vehicle``, the ``[vehicle]`` table)."""

    def __init__(self, **keys: ConfigValue) -> None: ...
    @staticmethod
    def from_rotorpy(quad_params: Mapping[str, Any]) -> Vehicle:
        """The description of RotorPy's ``quad_params`` (``quadflat.rotorpy.vehicle_from_rotorpy``)."""
    def to_dict(self) -> dict[str, Any]:
        """The description's keys (those left to their default absent)."""
    @property
    def defaults(self) -> dict[str, float]:
        """The keys left to their physical default, with the value used."""
    @property
    def params(self) -> FloatArray:
        """[m g Ixx Iyy Izz]."""
    @property
    def hover_speed(self) -> float:
        """Rotor speed at hover [rad/s]."""
    @property
    def rotor_thrust_range(self) -> tuple[float, float]:
        """A rotor's thrust at the speed limits [N]."""
    @property
    def allocation(self) -> FloatArray:
        """(4, 4) thrust and torques per unit rotor thrust near hover."""
    @property
    def authority(self) -> tuple[list[float], list[float], float]:
        """(hover torque authority [N m], angular acceleration [rad/s^2], snap [m/s^4])."""
    @property
    def rotor_drag(self) -> tuple[float, float]:
        """(d_xy, d_z) [1/s] at the hover rotor speed."""
    @property
    def rotor_speed_range(self) -> tuple[float, float]:
        """[w_min, w_max] [rad/s]."""
    @property
    def motor_time_constant(self) -> float:
        """The slower of the spin-up and spin-down time constants [s]."""
    def rotor_speed_commands(self, thrusts: Sequence[float]) -> tuple[FloatArray, list[bool]]:
        """(4,) speeds [rad/s] for rotor thrusts [N] within the range, and which were clipped."""
    def rotor_thrusts_at(self, speeds: Sequence[float]) -> FloatArray:
        """(4,) thrusts [N] of rotor speeds [rad/s]."""

class LagCompensator:
    """The motor-lag compensator (``quad_controller::lag``) on four actuator channels."""

    def __init__(
        self,
        time_constant: float,
        compensated_time_constant: float,
        sample_time: float,
        applied: Sequence[float],
    ) -> None: ...
    @property
    def predicted(self) -> FloatArray:
        """(4,) the actuators' predicted values now."""
    def command(
        self,
        desired: Sequence[float],
        low: Sequence[float],
        high: Sequence[float],
        measured: Optional[Sequence[float]] = None,
    ) -> tuple[FloatArray, list[bool]]:
        """(command (4,), saturated (4 bools)) for the next sample."""

class Controller:
    def __init__(
        self,
        config: Optional[Mapping[str, Optional[ConfigValue]]] = None,
        params: Optional[ArrayLike] = None,
        actuators: Optional[Mapping[str, ConfigValue]] = None,
        vehicle: Optional[Union[Vehicle, Mapping[str, ConfigValue]]] = None,
    ) -> None: ...
    @property
    def scalar(self) -> str:
        """ "f64" or "f32" (Controller<f32>: inputs rounded to f32, command widened back)."""
    def explicit_config(self) -> Optional[dict[str, Any]]:
        """The resolved configuration as an explicit ``[controller]`` table (None if its keys
        cannot express it)."""
    @property
    def sample_time(self) -> float:
        """Ts [s]."""
    @property
    def params(self) -> FloatArray:
        """The controller's model [m g Ixx Iyy Izz]."""
    @property
    def allocation(self) -> bool:
        """Whether the rotor allocation is on."""
    def reset(self, t: float, chi: ArrayLike, jet: ArrayLike) -> None: ...
    def check_reference(self, jet: ArrayLike) -> None:
        """Raises ControlError for a reference sample outside the maps' domain or beyond the
        design's reference_bounds (the torque at its attitude included)."""
    def check_sampled_reference(self, jets: ArrayLike) -> Optional[tuple[float, str]]:
        """The whole reference (N, 18), sampled at Ts from t = 0, checked before flying: each
        sample as check_reference, each pair of samples against the lag bound ((tau + Ts)
        |x*^(5)| <= A, (tau + Ts) |d psi''/dt| <= gamma_4). None, or (t, reason) of the first
        sample refused."""
    def step(self, t: float, chi: ArrayLike, jet: ArrayLike) -> Command: ...
    def accelerometer(self, f: ArrayLike) -> None:
        """A specific force [m/s^2] (body frame) measured at the last step's sample, for the
        estimator's next step."""
    def estimate(self) -> Optional[dict[str, FloatArray]]:
        """position, velocity, disturbance, disturbance_rate (3 each) and covariance (4x4) of the
        estimator after the last step, or None without one."""

def campaign_shard(
    campaign: Optional[Union[str, "os.PathLike[str]"]] = None,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    shard: int = 1,
    shards: int = 1,
    threads: Optional[int] = None,
) -> str:
    """Shard ``shard`` of ``shards`` of a ``quadsim`` campaign (file or the default one; ``runs``
    and ``seed`` override it), run in Rust without the GIL; its JSON Lines stream (header, then
    one record per run, in run order). ValueError for a bad campaign or shard."""

def campaign_merge(streams: Sequence[str]) -> str:
    """The ``campaign.json`` text of a campaign from its shards' streams, as ``quadsim merge``
    writes it. ValueError for streams of different campaigns, missing or repeated runs."""

def design_defaults() -> dict[str, Any]:
    """The design rule's keys of the ``[controller]`` table with their defaults
    (``quad_controller::schema::ControllerTable::rule_defaults``; ``quadflat.design.DEFAULTS``)."""
