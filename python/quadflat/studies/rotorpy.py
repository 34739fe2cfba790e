"""Our controller against RotorPy's ``SE3Control`` on RotorPy's own vehicles and trajectories.

``python -m quadflat.studies.rotorpy --out docs/rotorpy --doc docs/ROTORPY.md`` regenerates every
number and figure of docs/ROTORPY.md: it writes ``results.json`` (every run, every metric),
``errors.png`` (error traces) and rewrites the marked tables of the document.

The flight loop (:func:`fly`) is RotorPy's ``simulate`` loop without the sensors it does not need
(IMU, motion capture, estimator: with ``use_mocap=False`` they do not reach the controller), in
the same order: the wind is sampled at the new time on the old position, ``Multirotor.step``
integrates over one step with the command held, then the trajectory and the controller are
evaluated at the new time on the new state. ``python/tests`` checks that it gives RotorPy's
``simulate`` states bit for bit. Unlike ``simulate`` it records a controller error as a divergence
instead of losing the flight.

With ``mocap_seed`` the controller sees what RotorPy's ``simulate`` gives it with
``use_mocap=True``: RotorPy's ``MotionCapture`` with its own default noise (:class:`SeededMocap`),
measured on the state after each step; the metrics stay on the true state.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import sys
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

from .. import ControlError, flat_to_input, flat_to_state
from ..rotorpy import (
    HosmController,
    RotorGeometry,
    euler_zxy_from_quaternion,
    jet_from_flat_output,
    params_from_rotorpy,
    quaternion_from_euler_zxy,
    wrap_angle,
)

#: RotorPy's own divergence limits (``rotorpy.simulate.safety_exit``), plus ours on the position.
MAX_SPEED = 20.0  # m/s, any axis
MAX_BODY_RATE = 100.0  # rad/s, any axis
MAX_POSITION_ERROR = 5.0  # m, norm


def vehicles() -> dict[str, dict[str, Any]]:
    from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
    from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird

    return {"hummingbird": hummingbird, "crazyflie": crazyflie}


def trajectory(name: str) -> Any:
    """A fresh RotorPy trajectory object; yaw 0 on all three."""
    if name == "circle":
        from rotorpy.trajectories.circular_traj import ThreeDCircularTraj

        # 2 m radius, 0.2 Hz, horizontal (the "new user" case).
        return ThreeDCircularTraj(
            center=np.zeros(3), radius=np.array([2.0, 2.0, 0.0]), freq=np.array([0.2, 0.2, 0.0])
        )
    if name == "lissajous":
        from rotorpy.trajectories.lissajous_traj import TwoDLissajous

        # Figure eight, x = sin(t), y = sin(2t) (m, rad/s), at 1 m.
        return TwoDLissajous(A=1.0, B=1.0, a=1.0, b=2.0, height=1.0)
    if name == "minsnap":
        from rotorpy.trajectories.minsnap import MinSnap

        points = np.array(
            [[0.0, 0.0, 0.0], [1.5, 0.0, 0.5], [1.5, 1.5, 1.0], [0.0, 1.5, 0.5], [0.0, 0.0, 0.0]]
        )
        return MinSnap(points=points, v_avg=1.0, verbose=False)
    raise ValueError(f"unknown trajectory {name!r}")


def wind(name: str) -> Any:
    from rotorpy.wind.default_winds import NoWind, SinusoidWind

    if name == "none":
        return NoWind()
    if name == "sinusoid":
        return SinusoidWind(
            amplitudes=np.array([1.0, 1.0, 0.5]),
            frequencies=np.array([0.5, 0.4, 0.3]),
            phase=np.zeros(3),
        )
    raise ValueError(f"unknown wind {name!r}")


def initial_state(quad_params: Mapping[str, Any], flat_output: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The reference's flat state at t = 0 (Eq. 3-4) with the rotor speeds of its thrust and
    torques (Eq. 5-6 through RotorPy's allocation): the same start for every controller."""
    params = params_from_rotorpy(quad_params)
    jet = jet_from_flat_output(flat_output)
    chi = flat_to_state(jet, params)["chi"]
    inputs = flat_to_input(jet, params)
    geometry = RotorGeometry(quad_params)
    thrusts = geometry.rotor_thrusts(float(inputs["u1"]), inputs["u2"])
    return {
        "x": chi[0:3].copy(),
        "v": chi[6:9].copy(),
        "q": quaternion_from_euler_zxy(*chi[3:6]),
        "w": chi[9:12].copy(),
        "wind": np.zeros(3),
        "rotor_speeds": geometry.motor_speeds(thrusts),
    }


#: What RotorPy's motion capture measures (the state keys its controllers read).
MOCAP_QUANTITIES = ("x", "v", "q", "w")


class SeededMocap:
    """RotorPy's motion capture (``rotorpy.sensors.external_mocap.MotionCapture``, its default
    ``mocap_params``, no artifacts, sampled at ``rate``) with its own seeded random stream.

    ``MotionCapture`` draws from numpy's global generator, which RotorPy's ``Multirotor.step``
    draws from too (its motor noise, 0 for RotorPy's vehicles); so each measurement runs on this
    object's own generator state, swapped in for the call, and the global state is left as it was.
    The same seed gives the same noise sequence, whoever else uses numpy's global generator.

    White noise per sample of standard deviation ``density * sqrt(rate / 2)`` (RotorPy's
    ``rate_scale``) on the position, the velocity, the body rates and, as the rotation vector of
    a right-multiplied perturbation (``q * exp(δφ)``), the attitude: :attr:`noise_std`.
    """

    def __init__(self, rate: float, seed: int, noise_scale: float = 1.0):
        """``noise_scale`` multiplies every noise density of RotorPy's defaults (1: as shipped)."""
        from rotorpy.sensors.external_mocap import MotionCapture

        if not (np.isfinite(noise_scale) and noise_scale > 0):
            raise ValueError(f"noise_scale = {noise_scale!r}: expected a finite number > 0")
        self.mocap = MotionCapture(sampling_rate=rate)
        m = self.mocap
        m.pos_density, m.vel_density = noise_scale * m.pos_density, noise_scale * m.vel_density
        m.att_density, m.rate_density = noise_scale * m.att_density, noise_scale * m.rate_density
        self._random_state = np.random.RandomState(seed).get_state()

    @property
    def noise_std(self) -> dict[str, np.ndarray]:
        """Per-sample standard deviation of the noise, per axis: ``x`` [m], ``v`` [m/s], ``q``
        (attitude, rad) and ``w`` [rad/s]."""
        m = self.mocap
        densities = {"x": m.pos_density, "v": m.vel_density, "q": m.att_density, "w": m.rate_density}
        return {k: m.rate_scale * np.abs(np.asarray(d, float)) for k, d in densities.items()}

    def measurement(self, state: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """RotorPy's noisy ``x``, ``v``, ``q``, ``w`` of ``state`` (the keys its controllers read)."""
        outer = np.random.get_state()
        np.random.set_state(self._random_state)
        try:
            measured = self.mocap.measurement(state, with_noise=True, with_artifacts=False)
            self._random_state = np.random.get_state()
        finally:
            np.random.set_state(outer)
        return measured


@dataclass
class Flight:
    """Time series of one flight (one row per RotorPy step, from t = 0)."""

    t: np.ndarray
    position: np.ndarray
    reference: np.ndarray
    yaw: np.ndarray
    reference_yaw: np.ndarray
    motor_speed_command: np.ndarray
    diverged_at: Optional[float] = None
    cause: Optional[str] = None
    wall_time: float = 0.0


def fly(
    quad_params: Mapping[str, Any],
    controller: Any,
    trajectory: Any,
    wind_profile: Any,
    t_final: float,
    rate: float = 1000.0,
    aero: bool = True,
    start_offset: Optional[np.ndarray] = None,
    start_velocity_offset: Optional[np.ndarray] = None,
    mocap_seed: Optional[int] = None,
    mocap_quantities: tuple[str, ...] = MOCAP_QUANTITIES,
    mocap_noise_scale: float = 1.0,
) -> Flight:
    """RotorPy's simulate loop (see the module doc), ``cmd_ctbm``, until t_final or divergence;
    the vehicle starts on the reference, displaced by ``start_offset`` [m] and
    ``start_velocity_offset`` [m/s] if given.

    The controller sees the true state, or with ``mocap_seed`` RotorPy's motion capture of it
    (:class:`SeededMocap` at ``rate``, seeded with it) in the ``mocap_quantities`` (some of
    ``x``, ``v``, ``q``, ``w``; the others true, to isolate one noise's effect), its noise
    densities times ``mocap_noise_scale``; the recorded positions are the true ones."""
    from rotorpy.vehicles.multirotor import Multirotor

    unknown = set(mocap_quantities) - set(MOCAP_QUANTITIES)
    if unknown or not mocap_quantities:
        raise ValueError(f"mocap_quantities {mocap_quantities!r}: expected some of {MOCAP_QUANTITIES}")
    if mocap_seed is None and tuple(mocap_quantities) != MOCAP_QUANTITIES:
        raise ValueError("mocap_quantities needs mocap_seed (without it the controller sees the true state)")
    if mocap_seed is None and mocap_noise_scale != 1.0:
        raise ValueError("mocap_noise_scale needs mocap_seed (without it the controller sees the true state)")
    dt = 1.0 / rate
    flat = trajectory.update(0.0)
    state = initial_state(quad_params, flat)
    if start_offset is not None:
        state["x"] = state["x"] + start_offset
    if start_velocity_offset is not None:
        state["v"] = state["v"] + start_velocity_offset
    # The controller's abstraction (HosmController's: rotor speeds when it compensates the motor
    # lag); SE3Control and the like, cmd_ctbm.
    abstraction = getattr(controller, "control_abstraction", "cmd_ctbm")
    vehicle = Multirotor(quad_params, initial_state=state, control_abstraction=abstraction, aero=aero)
    geometry = RotorGeometry(quad_params)
    sensor = None if mocap_seed is None else SeededMocap(rate, mocap_seed, mocap_noise_scale)
    steps = int(round(t_final * rate))
    rows: list[tuple] = []
    diverged_at, cause = None, None
    start = time.perf_counter()
    t = 0.0
    state["wind"] = wind_profile.update(0.0, state["x"])
    for k in range(steps + 1):
        try:
            measured = state
            if sensor is not None:
                noisy = sensor.measurement(state)
                measured = {**state, **{key: noisy[key] for key in mocap_quantities}}
            control = controller.update(t, measured, flat)
        except ControlError as e:
            diverged_at, cause = t, f"controller: {e}"
            break
        if abstraction == "cmd_motor_speeds":
            speeds = np.asarray(control["cmd_motor_speeds"], float)
        else:
            speeds = geometry.motor_speeds(
                geometry.rotor_thrusts(control["cmd_thrust"], control["cmd_moment"])
            )
        yaw = euler_zxy_from_quaternion(state["q"])[2]
        rows.append((t, state["x"].copy(), flat["x"].copy(), yaw, float(flat["yaw"]), speeds))
        error = np.linalg.norm(state["x"] - flat["x"])
        if not all(np.all(np.isfinite(state[key])) for key in ("x", "v", "q", "w")):
            diverged_at, cause = t, "non-finite state"
        elif np.any(np.abs(state["v"]) > MAX_SPEED) or np.any(np.abs(state["w"]) > MAX_BODY_RATE):
            diverged_at, cause = t, "RotorPy safety limit (speed > 20 m/s or body rate > 100 rad/s)"
        elif error > MAX_POSITION_ERROR:
            diverged_at, cause = t, f"position error > {MAX_POSITION_ERROR} m"
        if diverged_at is not None or k == steps:
            break
        t += dt  # accumulated, as RotorPy's simulate does (so the same bits)
        state["wind"] = wind_profile.update(t, state["x"])
        state = vehicle.step(state, control, dt)
        flat = trajectory.update(t)
    columns = list(zip(*rows)) if rows else [[] for _ in range(6)]
    return Flight(
        t=np.array(columns[0]),
        position=np.array(columns[1]).reshape(-1, 3),
        reference=np.array(columns[2]).reshape(-1, 3),
        yaw=np.array(columns[3]),
        reference_yaw=np.array(columns[4]),
        motor_speed_command=np.array(columns[5]).reshape(-1, 4),
        diverged_at=diverged_at,
        cause=cause,
        wall_time=time.perf_counter() - start,
    )


def metrics(flight: Flight, quad_params: Mapping[str, Any], settle: float) -> dict[str, Any]:
    """Errors after ``settle`` s: RMS and max per axis and of the norm [m], RMS and max yaw error
    [rad]; effort = integral of the squared commanded rotor thrusts (clipped to the rotor
    limits as RotorPy clips the speeds) [N^2 s]; fraction of samples with some commanded rotor
    speed at or beyond a limit; divergence time and cause."""
    geometry = RotorGeometry(quad_params)
    window = flight.t >= settle
    out: dict[str, Any] = {
        "diverged_at": flight.diverged_at,
        "cause": flight.cause,
        "duration": float(flight.t[-1]) if len(flight.t) else 0.0,
        "wall_time": flight.wall_time,
    }
    if flight.diverged_at is not None or not window.any():
        return out
    e = (flight.position - flight.reference)[window]
    yaw_error = np.array([wrap_angle(a) for a in flight.yaw[window] - flight.reference_yaw[window]])
    speeds = flight.motor_speed_command[window]
    clipped = np.clip(speeds, geometry.speed_min, geometry.speed_max)
    thrust = geometry.k_eta * clipped**2
    dt = float(np.median(np.diff(flight.t)))
    at_limit = np.any((speeds <= geometry.speed_min) | (speeds >= geometry.speed_max), axis=1)
    out.update(
        rms=np.sqrt((e**2).mean(axis=0)).tolist(),
        max=np.abs(e).max(axis=0).tolist(),
        rms_norm=float(np.sqrt((e**2).sum(axis=1).mean())),
        max_norm=float(np.linalg.norm(e, axis=1).max()),
        yaw_rms=float(np.sqrt((yaw_error**2).mean())),
        yaw_max=float(np.abs(yaw_error).max()),
        effort=float((thrust**2).sum() * dt),
        at_limit=float(at_limit.mean()),
    )
    return out


# ----------------------------------------------------------------------------------------------
# The study.
# ----------------------------------------------------------------------------------------------

#: Gain grid of the rule (x, y, z gain gamma; psi gets gamma / 5): x2 steps around the issue's 50.
GAIN_GRID = (12.5, 25.0, 50.0, 100.0, 200.0)
SAMPLE_TIME = 1e-3  # s, = RotorPy's step at 1 kHz: one controller sample per update
VARIANTS = {
    "FB model": ("feedback", "model"),
    "FF model": ("feedforward", "model"),
    "FB diff": ("feedback", "differentiator"),
    "FF diff": ("feedforward", "differentiator"),
}


def hosm_config(
    gain: float, linearization: str, source: str, yaw_gain: Optional[float] = None
) -> dict[str, Any]:
    """The ``[controller]`` table of a variant: gains (g, g, g, g/5), Ts = 1 ms, and with the
    differentiator L = 2 x the gain per channel (|x''''| <= |v*| + g, with |v*| < g here)."""
    yaw = gain / 5 if yaw_gain is None else yaw_gain
    config: dict[str, Any] = {
        "linearization": linearization,
        "sample_time": SAMPLE_TIME,
        "gains": [gain, gain, gain, yaw],
        "derivative_source": source,
    }
    if source == "differentiator":
        config["differentiator_lipschitz"] = [2 * gain, 2 * gain, 2 * gain, 2 * yaw]
    return config


@dataclass(frozen=True)
class Run:
    """One flight of the study (picklable: built again in the worker)."""

    group: str
    vehicle: str
    trajectory: str
    wind: str
    controller: str  # "SE3" or a key of VARIANTS
    gain: float = 0.0
    yaw_gain: Optional[float] = None
    aero: bool = True
    tau_m: Optional[float] = None  # motor time constant override [s]
    t_final: float = 5.0
    settle: float = 2.0
    label: str = ""


def execute(run: Run) -> dict[str, Any]:
    params = dict(vehicles()[run.vehicle])
    if run.tau_m is not None:
        params["tau_m"] = run.tau_m
    if run.controller == "SE3":
        from rotorpy.controllers.quadrotor_control import SE3Control

        controller: Any = SE3Control(params)
    else:
        linearization, source = VARIANTS[run.controller]
        controller = HosmController(params, hosm_config(run.gain, linearization, source, run.yaw_gain))
    flight = fly(params, controller, trajectory(run.trajectory), wind(run.wind), run.t_final, aero=run.aero)
    result = {"run": run.__dict__.copy(), **metrics(flight, params, run.settle)}
    if run.trajectory == "circle":
        step = 10  # 100 Hz traces for the figure
        result["trace"] = {
            "t": flight.t[::step].tolist(),
            "error": np.linalg.norm(flight.position - flight.reference, axis=1)[::step].tolist(),
        }
    return result


def sweep_runs(t_final: float, settle: float) -> list[Run]:
    return [
        Run("sweep", v, "circle", "none", "FB model", gain=g, t_final=t_final, settle=settle)
        for v in vehicles()
        for g in GAIN_GRID
    ]


def chosen_gains(results: list[dict[str, Any]]) -> dict[str, float]:
    """The rule: per vehicle, the grid gain with the smallest RMS position-error norm on the
    circle without wind (FB, model derivatives); a diverged run never wins."""
    best: dict[str, tuple[float, float]] = {}
    for r in results:
        if r["run"]["group"] != "sweep":
            continue
        v, score = r["run"]["vehicle"], r.get("rms_norm", math.inf)
        if v not in best or score < best[v][1]:
            best[v] = (r["run"]["gain"], score)
    return {v: g for v, (g, _) in best.items()}


def study_runs(gains: Mapping[str, float], t_final: float, settle: float) -> list[Run]:
    runs = []
    for v in vehicles():
        for traj in ("circle", "lissajous", "minsnap"):
            for w in ("none", "sinusoid"):
                runs.append(Run("main", v, traj, w, "SE3", t_final=t_final, settle=settle))
                for name in VARIANTS:
                    runs.append(Run("main", v, traj, w, name, gain=gains[v], t_final=t_final, settle=settle))
    # Causes, on the circle without wind, FB with model derivatives (runs equal to one above are
    # not flown twice: see run_all).
    for v in vehicles():
        g = gains[v]
        base = dict(
            group="causes", vehicle=v, trajectory="circle", wind="none", t_final=t_final, settle=settle
        )
        fb = dict(base, controller="FB model", gain=g)
        runs += [
            Run(**fb, label="as in the table"),
            Run(**fb, aero=False, label="drag off"),
            Run(**fb, yaw_gain=1.0, label="yaw gain γ4 = 1"),
            Run(**fb, aero=False, tau_m=1e-4, label="drag off, motors 0.1 ms"),
            Run(**fb, yaw_gain=1.0, aero=False, tau_m=1e-4, label="yaw gain γ4 = 1, drag off, motors 0.1 ms"),
            Run(**base, controller="SE3", label="SE3, as in the table"),
            Run(**base, controller="SE3", aero=False, tau_m=1e-4, label="SE3, drag off, motors 0.1 ms"),
            Run(**dict(base, controller="FB model", gain=800.0), yaw_gain=400.0, label="paper gains 800/400"),
        ]
        if v == "hummingbird":
            runs.append(Run(**fb, tau_m=1e-4, label="motors 0.1 ms"))
    return runs


def _physics(run: Run) -> tuple:
    """What determines a flight (not its group or label)."""
    return tuple(v for k, v in run.__dict__.items() if k not in ("group", "label"))


def run_all(runs: list[Run], jobs: int, done: Optional[list[dict[str, Any]]] = None) -> list[dict[str, Any]]:
    """Flies every run (in `jobs` processes), reusing the result of an identical flight among
    `done` or earlier in `runs`; results in the order of `runs`."""
    known = {_physics(Run(**r["run"])): r for r in done or []}
    todo = list({_physics(r): r for r in runs if _physics(r) not in known}.values())
    with ProcessPoolExecutor(max_workers=max(jobs, 1)) as pool:
        for i, result in enumerate(pool.map(execute, todo)):
            known[_physics(todo[i])] = result
            print(f"  {i + 1}/{len(todo)} {todo[i]}: {result['wall_time']:.0f} s", flush=True)
    out = []
    for r in runs:
        result = dict(known[_physics(r)])
        result["run"] = r.__dict__.copy()
        out.append(result)
    return out


# ----------------------------------------------------------------------------------------------
# Reporting.
# ----------------------------------------------------------------------------------------------


def _cell(
    r: dict[str, Any], key: str, index: Optional[int] = None, scale: float = 1.0, digits: int = 3
) -> str:
    if r.get("diverged_at") is not None:
        return f"div. {r['diverged_at']:.2f} s"
    value = r.get(key)
    if value is None:
        return "-"
    if index is not None:
        value = value[index]
    return f"{value * scale:.{digits}g}"


def main_table(results: list[dict[str, Any]]) -> str:
    lines = [
        "| vehicle | trajectory | wind | controller | RMS x, y, z [mm] | max ‖e‖ [mm] | RMS yaw [mrad] | ∫‖F‖² [N² s] | at limit | diverged |",  # noqa: E501
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        run = r["run"]
        if run["group"] != "main":
            continue
        name = run["controller"] + ("" if run["controller"] == "SE3" else f" γ={run['gain']:g}")
        if r.get("diverged_at") is not None:
            rms = maxe = yaw = effort = limit = "–"
            div = f"{r['diverged_at']:.2f} s ({r['cause']})"
        else:
            rms = ", ".join(f"{1000 * v:.3g}" for v in r["rms"])
            maxe, yaw = f"{1000 * r['max_norm']:.3g}", f"{1000 * r['yaw_rms']:.3g}"
            effort, limit, div = f"{r['effort']:.3g}", f"{100 * r['at_limit']:.1f} %", "no"
        lines.append(
            f"| {run['vehicle']} | {run['trajectory']} | {run['wind']} | {name} | {rms} | {maxe} | {yaw} | {effort} | {limit} | {div} |"  # noqa: E501
        )
    return "\n".join(lines)


def simple_table(
    results: list[dict[str, Any]],
    group: str,
    label: Callable[[dict[str, Any]], str],
    with_rms_norm: bool = False,
) -> str:
    """The Markdown table of one group of flights: per-axis RMS, (optionally) RMS of ‖e‖, max ‖e‖,
    time at a rotor limit and divergence."""
    columns = ["vehicle", "run", "RMS x, y, z [mm]"]
    columns += ["RMS ‖e‖ [mm]"] if with_rms_norm else []
    columns += ["max ‖e‖ [mm]", "at limit", "diverged"]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for r in results:
        run = r["run"]
        if run["group"] != group:
            continue
        if r.get("diverged_at") is not None:
            cells = ["–"] * (len(columns) - 3) + [f"{r['diverged_at']:.2f} s ({r['cause']})"]
        else:
            cells = [", ".join(f"{1000 * v:.3g}" for v in r["rms"])]
            cells += [f"{1000 * r['rms_norm']:.3g}"] if with_rms_norm else []
            cells += [f"{1000 * r['max_norm']:.3g}", f"{100 * r['at_limit']:.1f} %", "no"]
        lines.append("| " + " | ".join([run["vehicle"], label(run), *cells]) + " |")
    return "\n".join(lines)


def figure(results: list[dict[str, Any]], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(vehicles())
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 6.5), sharex=True, squeeze=False)
    for i, v in enumerate(names):
        for j, w in enumerate(("none", "sinusoid")):
            ax = axes[i][j]
            for r in results:
                run = r["run"]
                if run["group"] != "main" or run["vehicle"] != v or run["wind"] != w or "trace" not in r:
                    continue
                label = run["controller"] + ("" if run["controller"] == "SE3" else f" γ={run['gain']:g}")
                if r.get("diverged_at") is not None:
                    label += f" (diverged {r['diverged_at']:.2f} s)"
                ax.semilogy(r["trace"]["t"], np.maximum(r["trace"]["error"], 1e-5), label=label, lw=1)
            ax.set_title(f"{v}, circle, wind: {w}", fontsize=9)
            ax.set_ylabel("‖position error‖ [m]")
            ax.grid(True, which="both", lw=0.3)
            if i == len(names) - 1:
                ax.set_xlabel("t [s]")
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def replace_block(text: str, name: str, body: str) -> str:
    pattern = re.compile(
        rf"(<!-- BEGIN {re.escape(name)} -->\n).*?(<!-- END {re.escape(name)} -->)", re.DOTALL
    )
    if not pattern.search(text):
        raise SystemExit(f"marker block {name!r} not found in the document")
    return pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadflat.studies.rotorpy", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", default="docs/rotorpy", help="directory for results.json and errors.png")
    parser.add_argument(
        "--doc", default="docs/ROTORPY.md", help="document whose marked tables are rewritten ('' to skip)"
    )
    parser.add_argument("--duration", type=float, default=5.0, help="flight time [s]")
    parser.add_argument("--settle", type=float, default=2.0, help="start of the metrics window [s]")
    parser.add_argument("--jobs", type=int, default=3, help="worker processes")
    args = parser.parse_args(argv)
    if not 0 <= args.settle < args.duration:
        parser.error("--settle must be in [0, --duration)")
    os.makedirs(args.out, exist_ok=True)
    started = time.time()
    print("gain sweep", flush=True)
    sweep = run_all(sweep_runs(args.duration, args.settle), args.jobs)
    gains = chosen_gains(sweep)
    print(f"chosen gains {gains}; the study", flush=True)
    results = sweep + run_all(study_runs(gains, args.duration, args.settle), args.jobs, done=sweep)
    import rotorpy

    summary = {
        "command": "python -m quadflat.studies.rotorpy "
        + " ".join(argv if argv is not None else sys.argv[1:]),
        "rotorpy": getattr(rotorpy, "__version__", "3.0.0"),
        "python": platform.python_version(),
        "chosen_gains": gains,
        "elapsed_s": time.time() - started,
        "runs": results,
    }
    tmp = os.path.join(args.out, "results.json.partial")
    figure(results, os.path.join(args.out, "errors.png"))
    for r in results:
        r.pop("trace", None)  # in the figure only
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, os.path.join(args.out, "results.json"))
    if args.doc:
        with open(args.doc) as f:
            text = f.read()
        text = replace_block(text, "rotorpy:main", main_table(results))
        text = replace_block(
            text,
            "rotorpy:sweep",
            simple_table(results, "sweep", lambda run: f"γ = {run['gain']:g}, γ4 = {run['gain'] / 5:g}"),
        )
        text = replace_block(
            text, "rotorpy:causes", simple_table(results, "causes", lambda run: run["label"])
        )
        text = replace_block(
            text, "rotorpy:gains", ", ".join(f"{v}: γ = {g:g} (γ4 = {g / 5:g})" for v, g in gains.items())
        )
        with open(args.doc, "w") as f:
            f.write(text)
    print(f"{len(results)} runs in {time.time() - started:.0f} s; gains {gains}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
