"""The estimator option (issue 16) on RotorPy's motion-capture path, against the default and
SE3Control; why it missed on the Crazyflie, one thing at a time; and on the design study's grids.

``python -m quadflat.studies.estimator --out docs/estimator --doc docs/ESTIMATOR.md`` flies every
run, writes ``results.json`` (the comparison and the causes: every run keyed by its full options,
every metric) and ``results_grid.json`` (the grids), and rewrites the marked tables of the
document from them; ``--groups`` flies some of ``comparison``, ``causes``, ``grid`` (the others
stay as stored); ``--tables-only`` rewrites the tables from the stored results without flying.

Each flight of the comparison and the causes is RotorPy's own measured-state path,
``Environment(...).run(use_mocap=True)`` at 1 kHz with the Environment's default motion capture
and IMU (no artifacts), numpy's global generator seeded with the run's seed right before it (so
every controller of a row sees the same noise draws where it draws the same numbers), the vehicle
starting on the reference. The controllers: ``HosmController(quad_params)`` (the design rule's
default), the same with ``derivative_source="estimator"``, that with RotorPy's accelerometer fused
through :class:`quadflat.rotorpy.ImuFeed` (``estimator={"accelerometer_noise_density": 0.038**2}``,
RotorPy's ``Imu`` default as it writes it), and RotorPy's ``SE3Control`` on the same measurements.
The metric is the RMS of the true position's distance from the reference over t >= ``settle``;
a controller error or RotorPy's safety exit before the end is a divergence (its time and cause).

The causes (:func:`cause_rows`) change one thing of the comparison's Crazyflie circle at a time
(:data:`ISOLATION_DEFAULTS`: the plant, the motion capture's noise or rate, the state fed, the
estimator's keys), each with SE3Control on the same conditions. The grids (:func:`grid_runs`) are
the design study's own flights (:func:`quadflat.studies.design.execute`, the true state).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Optional

import numpy as np

from ..rotorpy import HosmController, ImuFeed
from .rotorpy import initial_state, replace_block, trajectory, vehicles, wind

#: The controllers of a row, in the table's column order.
CONTROLLERS = ("default", "estimator", "estimator_imu", "se3")

#: RotorPy's ``Imu`` accelerometer noise density, as its default ``accelerometer_params`` writes it.
IMU_NOISE_DENSITY = 0.038**2

#: The flights: vehicle, trajectory, wind (names of ``quadflat.studies.rotorpy``).
FLIGHTS = (
    ("hummingbird", "circle", "none"),
    ("hummingbird", "circle", "sinusoid"),
    ("crazyflie", "circle", "none"),
    ("crazyflie", "circle", "sinusoid"),
)


def make_controller(
    name: str, quad_params: Mapping[str, Any], estimator: Optional[Mapping[str, Any]] = None
) -> tuple[Any, Optional[ImuFeed]]:
    """The controller ``name`` of :data:`CONTROLLERS` and its RotorPy estimator hook (or None);
    ``estimator``: keys of ``[controller.estimator]`` added to the estimator controllers'."""
    keys = dict(estimator or {})
    if name == "default":
        return HosmController(quad_params), None
    if name == "estimator":
        if keys:
            return HosmController(quad_params, derivative_source="estimator", estimator=keys), None
        return HosmController(quad_params, derivative_source="estimator"), None
    if name == "estimator_imu":
        c = HosmController(
            quad_params,
            derivative_source="estimator",
            estimator={"accelerometer_noise_density": IMU_NOISE_DENSITY, **keys},
        )
        return c, ImuFeed(c)
    if name == "se3":
        from rotorpy.controllers.quadrotor_control import SE3Control

        return SE3Control(quad_params), None
    raise ValueError(f"unknown controller {name!r}")


#: RotorPy's ``Environment`` default motion capture: its noise densities per measured quantity
#: (position [m/√Hz], velocity [m/s/√Hz], attitude [rad/√Hz], body rates [rad/s/√Hz]).
ENVIRONMENT_MOCAP = {"x": 5e-4, "v": 1e-3, "q": 5e-4, "w": 5e-4}

#: ``MotionCapture``'s ``mocap_params`` key of each quantity.
MOCAP_KEYS = {
    "x": "pos_noise_density",
    "v": "vel_noise_density",
    "q": "att_noise_density",
    "w": "rate_noise_density",
}

#: The options of a run beyond the comparison's, at the values of the comparison's flights:
#: ``plant`` overrides RotorPy's vehicle for the plant only (the controller is built from the
#: vehicle as shipped), ``design`` for the plant and the controller; ``estimator`` keys of
#: ``[controller.estimator]`` for the estimator controllers; ``mocap`` the motion capture's
#: noise densities and ``mocap_rate`` its sample rate [Hz] (None: every step; else a sample held
#: until the next, RotorPy's noise density at that rate); ``use_mocap`` False: the controllers
#: see the true state (RotorPy's ``use_mocap=False``).
ISOLATION_DEFAULTS: dict[str, Any] = {
    "plant": {},
    "design": {},
    "estimator": {},
    "mocap": ENVIRONMENT_MOCAP,
    "mocap_rate": None,
    "use_mocap": True,
}


class HeldMocap:
    """RotorPy's ``MotionCapture`` sampled at ``rate`` [Hz] (its noise for that rate) inside a
    simulation stepping at ``sim_rate``: a fresh measurement every ``sim_rate / rate`` calls
    (RotorPy's loop calls it once per step, from t = 0), the last one held in between."""

    def __init__(self, rate: float, sim_rate: float, mocap_params: Mapping[str, Any]):
        from rotorpy.sensors.external_mocap import MotionCapture

        ratio = sim_rate / rate
        if not (ratio >= 1 and abs(ratio - round(ratio)) <= 1e-9 * ratio):
            raise ValueError(f"mocap rate {rate} Hz: expected sim_rate / n ({sim_rate} Hz)")
        self.period = int(round(ratio))
        self.mocap = MotionCapture(sampling_rate=rate, mocap_params=dict(mocap_params), with_artifacts=False)
        self.with_artifacts = False
        self._calls = 0
        self._held: Optional[dict[str, Any]] = None

    def measurement(
        self, state: Mapping[str, Any], with_noise: bool = False, with_artifacts: bool = False
    ) -> Any:
        if self._calls % self.period == 0 or self._held is None:
            self._held = self.mocap.measurement(state, with_noise=with_noise, with_artifacts=with_artifacts)
        self._calls += 1
        return {k: np.array(v, copy=True) for k, v in self._held.items()}


def motion_capture(run: Mapping[str, Any]) -> Any:
    """The run's motion capture, or None for the ``Environment``'s own default."""
    if run["mocap"] == ENVIRONMENT_MOCAP and run["mocap_rate"] is None:
        return None
    from rotorpy.sensors.external_mocap import MotionCapture

    params: dict[str, Any] = {MOCAP_KEYS[k]: d * np.ones(3) for k, d in run["mocap"].items()}
    # The Environment's artifact parameters (not drawn: no artifacts, as its default).
    params.update(vel_artifact_max=5, vel_artifact_prob=0.001, rate_artifact_max=1, rate_artifact_prob=0.0002)
    if run["mocap_rate"] is None:
        return MotionCapture(sampling_rate=run["rate"], mocap_params=params, with_artifacts=False)
    return HeldMocap(run["mocap_rate"], run["rate"], params)


def execute(run: Mapping[str, Any]) -> dict[str, Any]:
    """One flight of ``run`` (its options: vehicle, trajectory, wind, controller, seed, duration,
    settle, rate and those of :data:`ISOLATION_DEFAULTS`): the options and its metrics."""
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor

    run = {**ISOLATION_DEFAULTS, **run}
    shipped = vehicles()[run["vehicle"]]
    quad_params = {**shipped, **run["design"]}
    plant = {**quad_params, **run["plant"]}
    traj = trajectory(run["trajectory"])
    start = initial_state(plant, traj.update(0.0))
    vehicle = Multirotor(plant, initial_state=start, control_abstraction="cmd_ctbm")
    controller, estimator = make_controller(run["controller"], quad_params, run["estimator"])
    env = Environment(
        vehicle,
        controller,
        traj,
        wind_profile=wind(run["wind"]),
        sim_rate=run["rate"],
        estimator=estimator,
        mocap=motion_capture(run),
    )
    np.random.seed(run["seed"])
    out: dict[str, Any] = dict(run)
    try:
        result = env.run(
            t_final=run["duration"],
            terminate=False,
            use_mocap=run["use_mocap"],
            plot=False,
            animate_bool=False,
            verbose=False,
        )
    except Exception as e:  # the controller's refusal (ControlError) ends the flight
        out.update(diverged=True, cause=f"{type(e).__name__}: {e}", rms=None)
        return out
    t = result["time"]
    error = np.linalg.norm(result["state"]["x"] - result["flat"]["x"], axis=1)
    if t[-1] < run["duration"] - 0.5 / run["rate"]:
        out.update(diverged=True, cause=f"{result['exit'].value} (t = {t[-1]:.3f} s)", rms=None)
        return out
    window = t >= run["settle"]
    out.update(
        diverged=False,
        cause=None,
        rms=float(np.sqrt(np.mean(error[window] ** 2))),
        max_error=float(error[window].max()),
    )
    return out


def base_run(seed: int, duration: float, settle: float, **kw: Any) -> dict[str, Any]:
    """A run's full options: those of the comparison's flights, with ``kw`` in place."""
    run = {
        "group": "comparison",
        "label": "",
        "seed": seed,
        "duration": duration,
        "settle": settle,
        "rate": 1000.0,
        **ISOLATION_DEFAULTS,
        **kw,
    }
    run["path"] = f"Environment.run(use_mocap={run['use_mocap']})"
    return run


def runs(seed: int, duration: float, settle: float) -> list[dict[str, Any]]:
    return [
        base_run(seed, duration, settle, vehicle=v, trajectory=tr, wind=w, controller=c)
        for v, tr, w in FLIGHTS
        for c in CONTROLLERS
    ]


#: The flight on which the causes are isolated: the comparison's Crazyflie circle without wind.
CAUSE_FLIGHT = {"vehicle": "crazyflie", "trajectory": "circle", "wind": "none"}

#: The estimator without the reset's disturbance prior (σ_d0 = 0: the disturbance's block of P
#: at the reset is P∞'s alone).
NO_PRIOR = {"initial_disturbance": 0.0}


#: Labels of the cause rows the summary sentence reads (:func:`cause_sentence`).
TRUE_NO_DRAG = "true state, plant's rotor drag off"
LONG = "10-s flight, window t ≥ 5 s"
FIXED = "σ_d0 = g (the default now)"
FIXED_TRUE = "σ_d0 = g, true state"
FIXED_LONG = "σ_d0 = g, 10-s flight, window t ≥ 5 s"


def cause_rows() -> list[tuple[str, dict[str, Any], bool]]:
    """Each isolation (one thing changed from the first row) as (label, options of
    :func:`base_run`, fixed): the estimator without the prior (:data:`NO_PRIOR`, its ``estimator`` keys
    added to it) unless ``fixed`` (σ_d0 = g, the default: its ``estimator`` keys alone)."""
    zero = {q: 0.0 for q in ENVIRONMENT_MOCAP}
    names = {"x": "position", "v": "velocity", "q": "attitude", "w": "body rates"}
    no_drag = {"k_d": 0.0, "k_z": 0.0}
    varied: list[tuple[str, dict[str, Any]]] = [
        (
            "estimator without the motor lag (motor_time_constant = 0)",
            {"estimator": {"motor_time_constant": 0.0}},
        ),
        ("U = 2 m/s⁴ (disturbance_snap)", {"estimator": {"disturbance_snap": 2.0}}),
        ("U = 200 m/s⁴ (disturbance_snap)", {"estimator": {"disturbance_snap": 200.0}}),
        (
            "mocap at 100 Hz, held (measurement_rate = 100)",
            {"mocap_rate": 100.0, "estimator": {"measurement_rate": 100.0}},
        ),
    ]
    rows: list[tuple[str, dict[str, Any]]] = [
        ("as in the comparison (RotorPy's mocap)", {}),
        ("true state (use_mocap=False)", {"use_mocap": False}),
        ("mocap noise off (every density 0)", {"mocap": zero}),
    ]
    rows += [
        (f"mocap noise on the {name} only", {"mocap": {**zero, q: ENVIRONMENT_MOCAP[q]}})
        for q, name in names.items()
    ]
    rows += [
        ("plant's motors tau_m = 1 ms (controller for 72 ms)", {"plant": {"tau_m": 1e-3}}),
        ("vehicle's motors tau_m = 1 ms (plant and controller)", {"design": {"tau_m": 1e-3}}),
        ("plant's rotor drag off (k_d = k_z = 0)", {"plant": no_drag}),
        (TRUE_NO_DRAG, {"use_mocap": False, "plant": no_drag}),
        *varied,
        (LONG, {"duration": 10.0, "settle": 5.0}),
    ]
    fixed: list[tuple[str, dict[str, Any]]] = [
        (FIXED, {}),
        (FIXED_TRUE, {"use_mocap": False}),
        (FIXED_LONG, {"duration": 10.0, "settle": 5.0}),
    ]
    fixed += [(f"σ_d0 = g, {label}", kw) for label, kw in varied]
    return [(label, kw, False) for label, kw in rows] + [(label, kw, True) for label, kw in fixed]


def cause_runs(seed: int, duration: float, settle: float) -> list[dict[str, Any]]:
    """The estimator option's flights of :func:`cause_rows` and SE3Control's on the same
    conditions (plant, motion capture, state fed, length), once per condition."""
    out, conditions = [], set()
    for label, kw, fixed in cause_rows():
        estimator = {**({} if fixed else NO_PRIOR), **kw.get("estimator", {})}
        run = base_run(
            seed, duration, settle, group="causes", label=label, controller="estimator", **CAUSE_FLIGHT
        )
        run.update(kw, estimator=estimator)
        run["path"] = f"Environment.run(use_mocap={run['use_mocap']})"
        out.append(run)
        se3 = dict(run, controller="se3", label="SE3Control", estimator={}, design={})
        key = _condition(se3)
        if key not in conditions:
            conditions.add(key)
            out.append(se3)
    return out


def options_key(run: Mapping[str, Any]) -> str:
    """A run's full options (a stored result's, without its metrics) as one string."""
    return json.dumps({k: run[k] for k in OPTION_KEYS if k in run}, sort_keys=True)


#: The options of a comparison or cause run (:func:`base_run`).
OPTION_KEYS = (
    "group",
    "label",
    "vehicle",
    "trajectory",
    "wind",
    "controller",
    "seed",
    "duration",
    "settle",
    "rate",
    "path",
    *ISOLATION_DEFAULTS,
)


def _condition(run: Mapping[str, Any]) -> str:
    """What SE3Control's flight of a cause row shares with it (not the estimator's options)."""
    keys = (
        "vehicle",
        "trajectory",
        "wind",
        "seed",
        "duration",
        "settle",
        "rate",
        "plant",
        "mocap",
        "mocap_rate",
        "use_mocap",
    )
    return json.dumps({k: run[k] for k in keys}, sort_keys=True)


def cause_table(results: list[Mapping[str, Any]]) -> str:
    """The isolations (:func:`cause_rows`) on the Crazyflie's circle: RMS, its ratio to the first
    row's and to SE3Control's on the same conditions."""
    causes = [r for r in results if r.get("group") == "causes"]
    se3 = {_condition(r): r for r in causes if r["controller"] == "se3"}
    ours = {r["label"]: r for r in causes if r["controller"] == "estimator"}
    base = ours.get(cause_rows()[0][0])
    lines = [
        "| isolation (one thing changed) | estimator option RMS | ÷ first row | SE3Control RMS "
        "| ratio to SE3Control |",
        "|---|---|---|---|---|",
    ]
    for label, _, _ in cause_rows():
        r = ours.get(label)
        if r is None:
            continue
        ref = se3.get(_condition(r))
        if r["diverged"]:
            lines.append(f"| {label} | diverged: {r['cause'].split(': ', 1)[-1]} | – | – | – |")
            continue
        relative = "–" if base is None or base["diverged"] else f"{r['rms'] / base['rms']:.3f}"
        if ref is None or ref["diverged"]:
            theirs, ratio = ("diverged" if ref else "–"), "–"
        else:
            theirs, ratio = f"{1e3 * ref['rms']:.2f} mm", f"{r['rms'] / ref['rms']:.3f} ×"
        lines.append(f"| {label} | {1e3 * r['rms']:.2f} mm | {relative} | {theirs} | {ratio} |")
    return "\n".join(lines) + "\n\n" + cause_sentence(ours, se3)


def cause_sentence(ours: Mapping[str, Mapping[str, Any]], se3: Mapping[str, Mapping[str, Any]]) -> str:
    """The numbers the causes' reading rests on, from the rows of ``ours`` (by label)."""

    def rms(label: str) -> str:
        r = ours.get(label)
        return "–" if r is None or r["diverged"] else f"{1e3 * r['rms']:.2f} mm"

    def ratio(label: str) -> str:
        r = ours.get(label)
        ref = None if r is None else se3.get(_condition(r))
        if r is None or ref is None or r["diverged"] or ref["diverged"]:
            return "–"
        return f"{r['rms'] / ref['rms']:.3f} ×"

    first, true = cause_rows()[0][0], cause_rows()[1][0]
    return (
        f"Without the reset's prior (σ_d0 = 0) the estimator option's RMS on this flight is {rms(first)} "
        f"({ratio(first)} SE3Control's), on the true state {rms(true)}, on the true state without "
        f"the plant's rotor drag {rms(TRUE_NO_DRAG)}; over t ≥ 5 s of a 10-s flight {rms(LONG)}. "
        f"With σ_d0 = g: {rms(FIXED)} ({ratio(FIXED)}), on the true state {rms(FIXED_TRUE)}, over "
        f"t ≥ 5 s of a 10-s flight {rms(FIXED_LONG)} ({ratio(FIXED_LONG)})."
    )


def _row_key(run: Mapping[str, Any]) -> tuple:
    return (run["vehicle"], run["trajectory"], run["wind"], run["seed"], run["duration"], run["settle"])


def _cell(run: Mapping[str, Any], se3: Optional[float]) -> tuple[str, Optional[float]]:
    """A table cell of ``run`` and its ratio to SE3Control's RMS ``se3`` (None: no ratio)."""
    if run["diverged"]:
        return f"diverged: {run['cause'].split(': ', 1)[-1]}", None
    if se3 is None:
        return f"{1e3 * run['rms']:.2f} mm", None
    ratio = run["rms"] / se3
    return f"{1e3 * run['rms']:.2f} mm ({ratio:.3f} ×)", ratio


def table(results: list[Mapping[str, Any]]) -> str:
    """The Markdown table of the stored results (one row per flight, RMS [mm] and ratio to
    SE3Control per controller) and the sentence that summarises it, both from ``results`` alone."""
    rows: dict[tuple, dict[str, Mapping[str, Any]]] = {}
    for r in results:
        if r.get("group", "comparison") == "comparison":
            rows.setdefault(_row_key(r), {})[r["controller"]] = r
    header = (
        "| vehicle | trajectory | wind | default | estimator | estimator + IMU | SE3Control |\n"
        "|---|---|---|---|---|---|---|"
    )
    lines = [header]
    worst = {"estimator": 0.0, "estimator_imu": 0.0}
    failed = {c: 0 for c in CONTROLLERS}
    for key, by in rows.items():
        se3 = by["se3"].get("rms")
        cells = []
        for name in CONTROLLERS:
            text, ratio = _cell(by[name], None if name == "se3" else se3)
            failed[name] += by[name]["diverged"]
            if name in worst and ratio is not None:
                worst[name] = max(worst[name], ratio)
            cells.append(text)
        lines.append(f"| {key[0]} | {key[1]} | {key[2]} | " + " | ".join(cells) + " |")
    n = len(rows)
    sentence = (
        f"On these {n} flights the default diverges on {failed['default']}, the estimator option on "
        f"{failed['estimator']} (with the accelerometer: {failed['estimator_imu']}), SE3Control on "
        f"{failed['se3']}; where both fly, the estimator option's RMS is at most "
        f"{worst['estimator']:.3f} × SE3Control's (the issue's goal: 0.2) and with the accelerometer "
        f"{worst['estimator_imu']:.3f} × (goal on wind flights: 0.1)."
    )
    return "\n".join(lines) + "\n\n" + sentence


#: The estimator option's label in the design study's grids (its rule, ``derivative_source``
#: set: ``HosmController(quad_params, derivative_source="estimator")``).
GRID_LABEL = "rule + estimator"


def grid_runs() -> list[Any]:
    """The design study's 10-s true-state grid (docs/ROTORPY_DESIGN.md: Hummingbird, Crazyflie)
    and held-out grid (its two held-out vehicles) × circle, Lissajous, minimum snap × no wind,
    sinusoid, with SE3Control and the estimator option, flown by the design study's own
    :func:`quadflat.studies.design.execute` (the true state, RotorPy as shipped)."""
    from . import design

    runs = []
    for vehicle_set, condition in ((design.vehicles(), ""), (design.held_out_vehicles(), "held-out, ")):
        for v in vehicle_set:
            for traj in ("circle", "lissajous", "minsnap"):
                for w in ("none", "sinusoid"):
                    base = dict(group="goal", vehicle=v, trajectory=traj, wind=w, t_final=10.0, settle=3.0)
                    runs.append(design.Run(label=f"SE3, {condition}10 s", options=None, **base))
                    runs.append(
                        design.Run(
                            label=f"{GRID_LABEL}, {condition}10 s",
                            options=design.options(derivative_source="estimator"),
                            **base,
                        )
                    )
    return runs


def grid_table(results: list[dict[str, Any]], default_results: list[dict[str, Any]]) -> str:
    """The estimator option against SE3Control on every flight of the two grids (the design
    study's verdicts: ratio ≤ 0.2 and ≤ 1 % at a rotor limit), with the default's ratio on the
    same flight from the design study's stored results ``default_results``, and the sentence
    that counts them."""
    from . import design

    def flight(run: Mapping[str, Any]) -> tuple:
        return (run["vehicle"], run["trajectory"], run["wind"])

    default = {
        flight(r["run"]): (q, met)
        for r, _, q, met in design.goal_verdicts(default_results)
        if design.grid(r["run"]) in ("noise-free", "held-out")
        and design.configuration(r["run"]["label"]) == design.DEFAULT_LABEL
    }
    lines = [
        "| grid | vehicle | trajectory | wind | SE3 RMS ‖e‖ [mm] | estimator option RMS ‖e‖ [mm] | ratio "
        "| at limit | goal (≤ 0.2, ≤ 1 %) | default's ratio |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    count = {g: [0, 0, 0, 0] for g in ("noise-free", "held-out")}  # met, flown, default met, with default
    for r, ref, q, met in design.goal_verdicts(results):
        g = design.grid(r["run"])
        if g not in count:
            continue
        run = r["run"]
        d = default.get(flight(run))
        count[g][0] += met
        count[g][1] += 1
        if d is not None:
            count[g][2] += d[1]
            count[g][3] += 1
        ours, ratio, limit = design.verdict_cells(r, q)
        lines.append(
            f"| {g} | {run['vehicle']} | {run['trajectory']} | {run['wind']} | {1000 * ref['rms_norm']:.3g} "
            f"| {ours} | {ratio} | {limit} | {'met' if met else 'missed'} "
            f"| {'–' if d is None else f'{d[0]:.3g}'} |"
        )
    (a, n, da, dn), (b, m, db, dm) = count["noise-free"], count["held-out"]
    sentence = (
        f"The estimator option meets the goal on {a}/{n} flights of the true-state grid and {b}/{m} of "
        f"the held-out grid; the default (the design study's stored flights) on {da}/{dn} and {db}/{dm}."
    )
    return "\n".join(lines) + "\n\n" + sentence


GROUPS = ("comparison", "causes", "grid")


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadflat.studies.estimator", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", default="docs/estimator", help="directory for results.json")
    parser.add_argument(
        "--doc", default="docs/ESTIMATOR.md", help="document whose marked tables are rewritten"
    )
    parser.add_argument(
        "--design-out", default="docs/design", help="the design study's stored results (the default's rows)"
    )
    parser.add_argument("--groups", default=",".join(GROUPS), help="groups to fly (the others stay stored)")
    parser.add_argument("--seed", type=int, default=11, help="numpy's global seed before each flight")
    parser.add_argument("--duration", type=float, default=5.0, help="flight time [s]")
    parser.add_argument("--settle", type=float, default=2.0, help="start of the metrics window [s]")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument(
        "--tables-only", action="store_true", help="rewrite the tables from the stored results"
    )
    parser.add_argument(
        "--skip-stored",
        action="store_true",
        help="fly only the comparison and cause runs whose full options no stored run has",
    )
    args = parser.parse_args(argv)
    groups = args.groups.split(",")
    if set(groups) - set(GROUPS):
        parser.error(f"--groups: expected some of {GROUPS}")
    path = os.path.join(args.out, "results.json")
    grid_path = os.path.join(args.out, "results_grid.json")
    stored = load(path) if os.path.exists(path) else []
    grid_stored = load(grid_path) if os.path.exists(grid_path) else []
    if not args.tables_only:
        if not 0 <= args.settle < args.duration:
            parser.error("--settle must be in [0, --duration)")
        os.makedirs(args.out, exist_ok=True)
        command = "python -m quadflat.studies.estimator " + " ".join(
            argv if argv is not None else sys.argv[1:]
        )
        flights = []
        if "comparison" in groups:
            flights += runs(args.seed, args.duration, args.settle)
        if "causes" in groups:
            flights += cause_runs(args.seed, args.duration, args.settle)
        if flights:
            wanted = {options_key(f) for f in flights}
            have = {options_key(r): r for r in stored if options_key(r) in wanted}
            todo = [f for f in flights if not (args.skip_stored and options_key(f) in have)]
            flown = {options_key(r): r for r in fly_all(execute, todo, args.jobs)}
            keep = [r for r in stored if r.get("group", "comparison") not in groups]
            stored = keep + [flown.get(options_key(f)) or have[options_key(f)] for f in flights]
            save(path, command, stored)
        if "grid" in groups:
            from . import design

            grid_stored = fly_all(design.execute, grid_runs(), args.jobs)
            save(grid_path, command, grid_stored)
    with open(args.doc) as f:
        text = f.read()
    text = replace_block(text, "estimator:comparison", table(stored))
    if any(r.get("group") == "causes" for r in stored):
        text = replace_block(text, "estimator:causes", cause_table(stored))
    if grid_stored:
        from . import design

        text = replace_block(
            text, "estimator:grid", grid_table(grid_stored, design.stored_results(args.design_out))
        )
    with open(args.doc, "w") as f:
        f.write(text)
    print(f"{len(stored) + len(grid_stored)} runs; wrote {args.doc}")
    return 0


def fly_all(function: Any, flights: list[Any], jobs: int) -> list[dict[str, Any]]:
    if jobs <= 1:
        return [function(f) for f in flights]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(function, flights))


def load(path: str) -> list[dict[str, Any]]:
    with open(path) as f:
        return json.load(f)["runs"]


def save(path: str, command: str, results: list[dict[str, Any]]) -> None:
    """``results`` with the command, versions, into ``path`` (through a temporary file)."""
    import rotorpy

    summary = {
        "command": command,
        "rotorpy": getattr(rotorpy, "__version__", "3.0.0"),
        "python": platform.python_version(),
        "runs": results,
    }
    tmp = path + ".partial"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=1, default=float)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
