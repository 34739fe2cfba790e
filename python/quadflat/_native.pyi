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
    def diagnostics(self) -> Diagnostics: ...

class Controller:
    def __init__(
        self,
        config: Optional[Mapping[str, ConfigValue]] = None,
        params: Optional[ArrayLike] = None,
        actuators: Optional[Mapping[str, ConfigValue]] = None,
    ) -> None: ...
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
    def step(self, t: float, chi: ArrayLike, jet: ArrayLike) -> Command: ...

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

def authority_rates(
    gravity: float, inertia: Sequence[float], torque: Sequence[float]
) -> tuple[tuple[float, float, float], float]:
    """``(α, snap)``: angular acceleration authority τ_i / I_i [rad/s^2] per body axis and the
    snap authority g · min(α_x, α_y) [m/s^4] (``quad_controller::VehicleAuthority``)."""

def design_config(
    *,
    mass: float,
    gravity: float,
    inertia: Sequence[float],
    torque: Sequence[float],
    motor_time_constant: float,
    sample_time: float,
    linearization: str,
    derivative_source: str,
    position_law: str,
    feedforward: str,
    authority_fraction: float,
    yaw_authority_fraction: float,
    lag_accuracy: float,
    yaw_lag_accuracy: float,
    normalized_gain: float,
    snap_bound: float,
    differentiator_input: str,
    unmodelled_snap: float,
    disturbance_bandwidth: float | None = None,
) -> dict[str, Any]:
    """The ``[controller]`` table of issue 8's design rule (``quad_controller::design``) for a
    vehicle's hover torque authority and motor time constant. ValueError names a bad input."""
