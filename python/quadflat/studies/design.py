"""Issue 8: causes of our controller's error on RotorPy's plants, each isolated by a flight, and
the remedies, each a row; then the default design against ``SE3Control`` on every flight.

``python -m quadflat.studies.design --out docs/design --doc docs/ROTORPY.md`` regenerates the
numbers of docs/ROTORPY.md's issue-8 section: ``results.json`` (every flight, every metric),
``errors_<vehicle>.png``/``.svg`` (error traces, ours against SE3) and the marked tables.

The flight loop, trajectories, winds and metrics are the comparison study's
(:mod:`quadflat.studies.rotorpy`); a cause is isolated by changing one thing of the *plant's
parameters* for that flight only (``aero`` off, ``k_d = 0``, ``tau_m``), never in the rows that
compare against SE3, where the plant is RotorPy's as shipped.

Besides issue 7's two vehicles (on which the rule's constants were chosen), the goal flights fly
RotorPy's two other vehicles, held out (:func:`held_out_vehicles`), with the rule unchanged; and
the two with RotorPy's motion-capture noise fed to both controllers (``fly(..., mocap_seed)``),
each noise alone in the ``noise`` group.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..design import design_config, rotor_drag
from ..rotorpy import HosmController
from .rotorpy import (
    MOCAP_QUANTITIES,
    fly,
    hosm_config,
    metrics,
    replace_block,
    simple_table,
    trajectory,
    vehicles,
    wind,
)

#: The default with ``feedforward = "reference_rate"`` (quad_controller::FeedforwardSource).
RATE_LABEL = "rule + differentiator + QC, reference-rate feedforward"
#: Issue 20's option: the same with the motor-lag compensation (docs/VEHICLES.md). Flown as the
#: candidate default; it missed the goal on one 500-Hz flight the default meets (Crazyflie
#: circle), so ``lag_compensation`` stays off by default.
LAG_LABEL = f"{RATE_LABEL}, lag compensation"
#: The design rule's default (``HosmController(quad_params)``), as its goal rows are labelled.
DEFAULT_LABEL = RATE_LABEL
#: The option's rule spelled out, so that its rows fly again as stored.
LAG_DEFAULT = {
    "derivative_source": "differentiator",
    "model": "rigid_body",
    "feedforward": "reference_rate",
    "lag_compensation": True,
}

#: The seed of every noisy flight: ours and SE3Control see the same noise sequence.
MOCAP_SEED = 8


def held_out_vehicles() -> dict[str, dict[str, Any]]:
    """RotorPy's vehicles the rule's constants were *not* chosen on (issue 8's real test)."""
    from rotorpy.vehicles.crazyfliebrushless_params import quad_params as crazyflie_brushless
    from rotorpy.vehicles.px4_sihsim_quadx_params import quad_params as px4_sihsim_quadx

    return {"crazyflie_brushless": crazyflie_brushless, "px4_sihsim_quadx": px4_sihsim_quadx}


def design_vehicles() -> dict[str, dict[str, Any]]:
    """Issue 7's vehicles, then the held-out ones (the order of the tables and figures)."""
    return {**vehicles(), **held_out_vehicles()}


#: The issue's "new user" configuration (issue 7): FB, model derivatives, γ = 50, γ4 = 10.
PLAIN = {"config": hosm_config(50.0, "feedback", "model")}


@dataclass(frozen=True)
class Run:
    """One flight (picklable: rebuilt in the worker). ``options`` are HosmController's keyword
    options (``{"config": table}`` for an explicit table), or None for SE3Control."""

    group: str
    label: str
    vehicle: str
    options: tuple | None = None  # sorted items of the options dict (hashable)
    trajectory: str = "circle"
    wind: str = "none"
    plant: tuple = ()  # overrides of quad_params for the plant only (cause isolation)
    aero: bool = True
    rate: float = 1000.0
    t_final: float = 6.0
    settle: float = 2.0
    mocap_seed: int | None = None  # the controllers see RotorPy's mocap, seeded (else the state)
    mocap_quantities: tuple = MOCAP_QUANTITIES  # the measured ones; the others true
    mocap_noise_scale: float = 1.0  # times RotorPy's noise densities
    snap_zero_after_end: bool = False  # the MinSnap reference's snap set to 0 after its end


def options(**kw: Any) -> tuple:
    return tuple(sorted(kw.items()))


#: The rule's choices of the default before the mocap-noise study (differentiators on the
#: measured positions, model (1)): the rows flown with it keep them, so they fly again as stored.
#: Pinned without the motor-lag compensation of issue 20 (``lag_compensation = False``), the
#: rule as these rows were flown.
DIFFERENTIATOR = {"derivative_source": "differentiator", "model": "rigid_body", "lag_compensation": False}


def rule_differentiator(**kw: Any) -> tuple:
    """The design rule's options with :data:`DIFFERENTIATOR` unless ``kw`` sets them."""
    return options(**{**DIFFERENTIATOR, **kw})


def rule_eq10(**kw: Any) -> tuple:
    """:func:`rule_differentiator` with Eq. (10)'s feedforward v* = x*⁗ (``feedforward =
    "reference"``): the rule's default until the reference-rate feedforward became it, after these
    rows were flown; kept so that they fly again as stored."""
    return rule_differentiator(feedforward="reference", **kw)


class SnapZeroAfterEnd:
    """A RotorPy ``MinSnap`` whose snap is 0 after its last keyframe, where RotorPy reports the
    last segment's end snap (x, ẋ, ẍ, x⃛ = 0 there, snap unconstrained) forever: a cause
    isolation of the reference's end (``minsnap_end`` group), not a trajectory of the study."""

    def __init__(self, minsnap: Any):
        self.minsnap = minsnap
        self.t_end = float(minsnap.t_keyframes[-1])

    def update(self, t: float) -> dict[str, Any]:
        flat = self.minsnap.update(t)
        return dict(flat, x_ddddot=np.zeros(3)) if t >= self.t_end else flat


def execute(run: Run) -> dict[str, Any]:
    quad_params = dict(design_vehicles()[run.vehicle])
    plant = dict(quad_params, **dict(run.plant))
    if run.options is None:
        from rotorpy.controllers.quadrotor_control import SE3Control

        controller: Any = SE3Control(quad_params)
    else:
        # The controller is built from the vehicle as shipped: it never sees the overrides.
        controller = HosmController(quad_params, **dict(run.options))
    reference = trajectory(run.trajectory)
    if run.snap_zero_after_end:
        if run.trajectory != "minsnap":
            raise ValueError(f"snap_zero_after_end is for the minsnap trajectory, not {run.trajectory!r}")
        reference = SnapZeroAfterEnd(reference)
    flight = fly(
        plant,
        controller,
        reference,
        wind(run.wind),
        run.t_final,
        rate=run.rate,
        aero=run.aero,
        mocap_seed=run.mocap_seed,
        mocap_quantities=run.mocap_quantities,
        mocap_noise_scale=run.mocap_noise_scale,
    )
    result = {"run": {**run.__dict__, "options": dict(run.options or ()), "plant": dict(run.plant)}}
    result.update(metrics(flight, plant, run.settle))
    if run.group == "goal":
        step = max(1, int(run.rate // 100))
        result["trace"] = {
            "t": flight.t[::step].tolist(),
            "error": np.linalg.norm(flight.position - flight.reference, axis=1)[::step].tolist(),
        }
    return result


def run_all(runs: list[Run], jobs: int) -> list[dict[str, Any]]:
    # Short flights first (the pool hands them out in order).
    if jobs <= 1:
        return [execute(r) for r in runs]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(execute, runs))


def cause_runs() -> list[Run]:
    """Each cause isolated on the circle without wind, the plain design (issue 7's)."""
    runs = []
    plain = options(**PLAIN)
    for v in vehicles():
        c = dict(group="causes", vehicle=v, options=plain)
        runs += [
            Run(label="plain, RotorPy as shipped", **c),
            Run(label="aero off", aero=False, **c),
            Run(label="rotor drag off (k_d = k_z = 0)", plant=(("k_d", 0.0), ("k_z", 0.0)), **c),
            Run(
                label="body drag and lift off (c_D = k_h = 0)",
                plant=(("c_Dx", 0.0), ("c_Dy", 0.0), ("c_Dz", 0.0), ("k_h", 0.0)),
                **c,
            ),
            Run(label="motors tau_m = 1 ms", plant=(("tau_m", 1e-3),), **c),
            Run(label="aero off, tau_m = 1 ms", aero=False, plant=(("tau_m", 1e-3),), **c),
            Run(
                label="paper gains 800/400, aero off, tau_m = 1 ms",
                aero=False,
                plant=(("tau_m", 1e-3),),
                group="causes",
                vehicle=v,
                options=options(config=hosm_config(800.0, "feedback", "model", 400.0)),
            ),
            Run(
                label="yaw gain γ4 = 400 (γ = 50)",
                group="causes",
                vehicle=v,
                options=options(config=hosm_config(50.0, "feedback", "model", 400.0)),
            ),
            Run(
                label="sample time 2 ms (500 Hz)",
                rate=500.0,
                group="causes",
                vehicle=v,
                options=options(config=dict(hosm_config(50.0, "feedback", "model"), sample_time=2e-3)),
            ),
            Run(
                label="yaw gain γ4 = 1",
                group="causes",
                vehicle=v,
                options=options(config=hosm_config(50.0, "feedback", "model", 1.0)),
            ),
            Run(
                label="yaw gain γ4 = 1, aero off",
                aero=False,
                group="causes",
                vehicle=v,
                options=options(config=hosm_config(50.0, "feedback", "model", 1.0)),
            ),
        ]
    return runs


def remedy_runs() -> list[Run]:
    """Each remedy alone on top of the plain design, then the default (all of them by the rule)."""
    runs = []
    for v in vehicles():
        c = dict(group="remedies", vehicle=v)
        rule = design_config(vehicles()[v], lag_compensation=False)
        runs += [
            Run(label="plain", options=options(**PLAIN), **c),
            Run(
                label="+ differentiator (L = 2γ)",
                options=options(config=hosm_config(50.0, "feedback", "differentiator")),
                **c,
            ),
            Run(
                label="+ quasi-continuous law",
                options=options(
                    config=dict(hosm_config(50.0, "feedback", "model"), position_law="quasi_continuous")
                ),
                **c,
            ),
            Run(
                label="+ yaw gain by the rule",
                options=options(
                    config=dict(
                        hosm_config(50.0, "feedback", "model"), gains=[50.0, 50.0, 50.0, rule["gains"][3]]
                    )
                ),
                **c,
            ),
            Run(
                label="rule (γ, λ, γ4), model derivatives, nested",
                options=rule_eq10(derivative_source="model", position_law="nested"),
                **c,
            ),
            Run(label="rule + differentiator, nested", options=rule_eq10(position_law="nested"), **c),
            Run(label="rule + differentiator + quasi-continuous", options=rule_eq10(), **c),
            Run(
                label="+ rotor-drag model (drag_* maps)",
                options=options(config=dict(PLAIN["config"], rotor_drag=list(rotor_drag(vehicles()[v])))),
                **c,
            ),
            Run(
                label="rule, model derivatives + rotor-drag model",
                options=rule_eq10(derivative_source="model", model="rotor_drag"),
                **c,
            ),
            Run(
                label="rule + differentiator + quasi-continuous + rotor-drag model",
                options=rule_eq10(model="rotor_drag"),
                **c,
            ),
        ]
    return runs


def goal_runs(t_final: float, settle: float) -> list[Run]:
    runs = []
    for v in vehicles():
        for traj in ("circle", "lissajous", "minsnap"):
            for w in ("none", "sinusoid"):
                base = dict(group="goal", vehicle=v, trajectory=traj, wind=w, t_final=t_final, settle=settle)
                runs.append(Run(label="SE3", options=None, **base))
                runs.append(Run(label="rule + differentiator + QC", options=rule_eq10(), **base))
                runs.append(Run(label="rule + nested", options=rule_eq10(position_law="nested"), **base))
                runs.append(
                    Run(
                        label="rule + differentiator + QC + rotor-drag model",
                        options=rule_eq10(model="rotor_drag"),
                        **base,
                    )
                )
                runs.append(Run(label=DRAG_MODEL_LABEL, options=options(**DRAG_MODEL), **base))
    # 500 Hz (RotorPy's step and the controller's sample time 2 ms), circle, no wind.
    for v in vehicles():
        base = dict(
            group="goal",
            vehicle=v,
            trajectory="circle",
            wind="none",
            t_final=t_final,
            settle=settle,
            rate=500.0,
        )
        runs.append(Run(label="SE3, 500 Hz", options=None, **base))
        runs.append(
            Run(label="rule + differentiator + QC, 500 Hz", options=rule_eq10(sample_time=2e-3), **base)
        )
        runs.append(
            Run(
                label="rule + nested, 500 Hz",
                options=rule_eq10(sample_time=2e-3, position_law="nested"),
                **base,
            )
        )
    # Issue 7's flight length, 10 s with the window 3-10 s: every case against SE3, the default
    # with the reference-rate feedforward (v* from the rate of x⃛*, ψ̇*: RotorPy's MinSnap reports
    # a constant x*⁗ ≠ 0 with x⃛* = 0 after its end), and the nested law on the Crazyflie's circle
    # (the 5-s misses).
    for v in vehicles():
        for traj in ("circle", "lissajous", "minsnap"):
            for w in ("none", "sinusoid"):
                base = {
                    "group": "goal",
                    "vehicle": v,
                    "trajectory": traj,
                    "wind": w,
                    "t_final": 10.0,
                    "settle": 3.0,
                }
                runs.append(Run(label="SE3, 10 s", options=None, **base))
                runs.append(Run(label="rule + differentiator + QC, 10 s", options=rule_eq10(), **base))
                runs.append(
                    Run(
                        label=f"{RATE_LABEL}, 10 s",
                        options=rule_differentiator(feedforward="reference_rate"),
                        **base,
                    )
                )
                if (v, traj) == ("crazyflie", "circle"):
                    runs.append(
                        Run(label="rule + nested, 10 s", options=rule_eq10(position_law="nested"), **base)
                    )
    # The same 10-s grid with RotorPy's mocap noise fed to both controllers, and on the held-out
    # vehicles (no noise, the rule unchanged).
    for vehicle_set, condition, extra in (
        (vehicles(), "mocap noise", {"mocap_seed": MOCAP_SEED}),
        (held_out_vehicles(), "held-out", {}),
    ):
        for v in vehicle_set:
            for traj in ("circle", "lissajous", "minsnap"):
                for w in ("none", "sinusoid"):
                    base = dict(
                        group="goal", vehicle=v, trajectory=traj, wind=w, t_final=10.0, settle=3.0, **extra
                    )
                    runs.append(Run(label=f"SE3, {condition}, 10 s", options=None, **base))
                    runs.append(
                        Run(
                            label=f"rule + differentiator + QC, {condition}, 10 s",
                            options=rule_eq10(),
                            **base,
                        )
                    )
                    runs.append(
                        Run(
                            label=f"{RATE_LABEL}, {condition}, 10 s",
                            options=rule_differentiator(feedforward="reference_rate"),
                            **base,
                        )
                    )
    runs += drag_model_goal_runs()
    runs += lag_default_goal_runs()
    # The default's 10-s grid at 500 Hz (RotorPy's step and the controller's sample time 2 ms).
    for v in vehicles():
        for traj in ("circle", "lissajous", "minsnap"):
            for w in ("none", "sinusoid"):
                base = dict(
                    group="goal", vehicle=v, trajectory=traj, wind=w, t_final=10.0, settle=3.0, rate=500.0
                )
                runs.append(Run(label="SE3, 500 Hz, 10 s", options=None, **base))
                runs.append(
                    Run(
                        label=f"{RATE_LABEL}, 500 Hz, 10 s",
                        options=rule_differentiator(feedforward="reference_rate", sample_time=2e-3),
                        **base,
                    )
                )
    return runs


#: The configuration for measured (noisy) positions: the rule with model-based sliding variables
#: through the rotor-drag flat maps (no differentiator on the noisy positions), quasi-continuous
#: law, reference-rate feedforward (its options spelled out, so its rows fly again as stored).
DRAG_MODEL_LABEL = "rule + model derivatives + rotor-drag model"
DRAG_MODEL = {
    "derivative_source": "model",
    "model": "rotor_drag",
    "feedforward": "reference_rate",
    "lag_compensation": False,
}


def drag_model_goal_runs() -> list[Run]:
    """The default on the three 10-s grids (noise-free, mocap noise, held-out vehicles)."""
    runs = []
    for vehicle_set, condition, extra in (
        (vehicles(), "", {}),
        (vehicles(), "mocap noise, ", {"mocap_seed": MOCAP_SEED}),
        (held_out_vehicles(), "held-out, ", {}),
    ):
        for v in vehicle_set:
            for traj in ("circle", "lissajous", "minsnap"):
                for w in ("none", "sinusoid"):
                    base = dict(
                        group="goal", vehicle=v, trajectory=traj, wind=w, t_final=10.0, settle=3.0, **extra
                    )
                    runs.append(
                        Run(
                            label=f"{DRAG_MODEL_LABEL}, {condition}10 s",
                            options=options(**DRAG_MODEL),
                            **base,
                        )
                    )
    return runs


def lag_default_goal_runs() -> list[Run]:
    """Issue 20's motor-lag compensation, the candidate default, on the 10-s grids the default
    must keep: noise-free, held-out vehicles, 500 Hz."""
    runs = []
    for vehicle_set, condition, extra in (
        (vehicles(), "", {}),
        (held_out_vehicles(), "held-out, ", {}),
        (vehicles(), "500 Hz, ", {"rate": 500.0}),
    ):
        for v in vehicle_set:
            for traj in ("circle", "lissajous", "minsnap"):
                for w in ("none", "sinusoid"):
                    base = dict(
                        group="goal", vehicle=v, trajectory=traj, wind=w, t_final=10.0, settle=3.0, **extra
                    )
                    sample = {"sample_time": 2e-3} if extra.get("rate") == 500.0 else {}
                    runs.append(
                        Run(
                            label=f"{LAG_LABEL}, {condition}10 s",
                            options=options(**LAG_DEFAULT, **sample),
                            **base,
                        )
                    )
    return runs


def sensitivity_runs() -> list[Run]:
    """The Hummingbird's 10-s goal flights with ``snap_bound`` moved by ±5e-5 (relative: L moves
    by about 2e-6, no physical effect), with both feedforward sources: how much the RMS error
    moves on its own, to judge the sub-millimetre differences between the sources."""
    runs = []
    for traj in ("circle", "lissajous", "minsnap"):
        for w in ("none", "sinusoid"):
            base = dict(
                group="sensitivity", vehicle="hummingbird", trajectory=traj, wind=w, t_final=10.0, settle=3.0
            )
            for source in ("reference", "reference_rate"):
                for bound in (20.001, 19.999):
                    runs.append(
                        Run(
                            label=(
                                f"rule + differentiator, feedforward = {source}, snap_bound = {bound}, 10 s"
                            ),
                            options=rule_differentiator(feedforward=source, snap_bound=bound),
                            **base,
                        )
                    )
    return runs


def noise_runs() -> list[Run]:
    """The default under mocap noise on one measured quantity at a time (the others true), and
    the rule with model-based derivatives with and without the noise, on the circle without wind,
    10 s: which noise costs what, and through what."""
    names = {"x": "position", "v": "velocity", "q": "attitude", "w": "body rates"}
    runs = []
    for v in vehicles():
        base = dict(
            group="noise", vehicle=v, options=rule_eq10(), t_final=10.0, settle=3.0, mocap_seed=MOCAP_SEED
        )
        runs.append(Run(label="rule + differentiator, mocap noise on x, v, q, w", **base))
        for quantity, name in names.items():
            runs.append(
                Run(
                    label=f"rule + differentiator, mocap noise on {name} only",
                    mocap_quantities=(quantity,),
                    **base,
                )
            )
        # Without the differentiator (model-based sliding variables, drag-biased): is the
        # differentiator on the noisy positions what the noise breaks?
        model = dict(base, options=rule_eq10(derivative_source="model"))
        runs.append(Run(label="rule + model derivatives, mocap noise on x, v, q, w", **model))
        runs.append(Run(label="rule + model derivatives, no noise", **dict(model, mocap_seed=None)))
        # Tried for the noise and dropped: the differentiator told the law's v as the known x⁗
        # (L bounds |x⁗ − v| only), and the model-based rule plus a disturbance observer (ω = 30 rad/s)
        # for the wind it cannot see, each with and without the noise.
        aided = dict(base, options=rule_differentiator(differentiator_input="model", unmodelled_snap=20.0))
        label = "rule + model-aided differentiator (L = 20)"
        runs.append(Run(label=f"{label}, mocap noise on x, v, q, w", **aided))
        runs.append(Run(label=f"{label}, no noise", **dict(aided, mocap_seed=None)))
        observed = dict(base, wind="sinusoid", options=options(**DRAG_MODEL, disturbance_bandwidth=30.0))
        label = f"{DRAG_MODEL_LABEL} + disturbance observer (ω = 30 rad/s), wind sinusoid"
        runs.append(Run(label=f"{label}, mocap noise on x, v, q, w", **observed))
        runs.append(Run(label=f"{label}, no noise", **dict(observed, mocap_seed=None)))
    return runs


#: The model-aided differentiator (told the law's v as the known x⁗; L bounds |x⁗ − v|).
AIDED_LABEL = "rule + model-aided differentiator (L = 20) + QC, reference-rate feedforward"
AIDED = {"differentiator_input": "model", "unmodelled_snap": 20.0}

#: Fractions of RotorPy's default mocap noise densities the ``noise_scale`` group flies.
NOISE_SCALES = (0.01, 0.03, 0.1, 0.3)


def noise_scale_runs() -> list[Run]:
    """The default, the rule with the differentiator (plain and model-aided) and SE3Control
    under RotorPy's mocap noise scaled down (all four densities by the same factor), circle
    without wind, 10 s: how much noise each holds."""
    runs = []
    for v in vehicles():
        for scale in NOISE_SCALES:
            base = dict(
                group="noise_scale",
                vehicle=v,
                t_final=10.0,
                settle=3.0,
                mocap_seed=MOCAP_SEED,
                mocap_noise_scale=scale,
            )
            runs.append(
                Run(
                    label=f"{RATE_LABEL}, mocap noise × {scale}",
                    options=rule_differentiator(feedforward="reference_rate"),
                    **base,
                )
            )
            runs.append(
                Run(label=f"{DRAG_MODEL_LABEL}, mocap noise × {scale}", options=options(**DRAG_MODEL), **base)
            )
            runs.append(
                Run(
                    label=f"{AIDED_LABEL}, mocap noise × {scale}",
                    options=rule_differentiator(feedforward="reference_rate", **AIDED),
                    **base,
                )
            )
            runs.append(Run(label=f"SE3, mocap noise × {scale}", options=None, **base))
    return runs


def minsnap_end_runs() -> list[Run]:
    """The minimum-snap goal flights that miss, once more with the reference's snap 0 after the
    path's end (one thing changed: the reference's x*⁗ for t ≥ 6.32 s), SE3 and ours."""
    runs = []
    for v in ("crazyflie", "px4_sihsim_quadx"):
        for w in ("none", "sinusoid"):
            base = dict(
                group="minsnap_end",
                vehicle=v,
                trajectory="minsnap",
                wind=w,
                t_final=10.0,
                settle=3.0,
                snap_zero_after_end=True,
            )
            runs.append(Run(label=f"SE3, wind {w}, snap 0 after the end", options=None, **base))
            runs.append(
                Run(
                    label=f"rule + differentiator, wind {w}, snap 0 after the end",
                    options=rule_eq10(),
                    **base,
                )
            )
    return runs


#: The parts of a goal row's label that name the flight's conditions, not the controller.
CONDITION_LABELS = (", 10 s", ", 500 Hz", ", mocap noise", ", held-out")


def configuration(label: str) -> str:
    """The controller of a goal row's label, without the flight's conditions."""
    for part in CONDITION_LABELS:
        label = label.replace(part, "")
    return label


def grid(run: dict[str, Any]) -> str | None:
    """The 10-s grid a goal flight belongs to (1 kHz unless "500 Hz"), or None."""
    if run["group"] != "goal" or run["t_final"] != 10.0 or run["rate"] not in (500.0, 1000.0):
        return None
    if run["rate"] == 500.0:
        return "500 Hz"
    if run["vehicle"] in held_out_vehicles():
        return "held-out"
    return "mocap noise" if run.get("mocap_seed") is not None else "noise-free"


def summary_table(results: list[dict[str, Any]]) -> str:
    """Per configuration and 10-s grid: goal met / flights flown, divergences, worst ratio."""
    verdicts = goal_verdicts(results)
    grids = ("noise-free", "mocap noise", "held-out", "500 Hz")
    cells: dict[str, dict[str, list]] = {}
    for r, _, ratio, met in verdicts:
        g = grid(r["run"])
        if g is None:
            continue
        cell = cells.setdefault(configuration(r["run"]["label"]), {}).setdefault(g, [0, 0, 0, 0.0])
        cell[0] += met
        cell[1] += 1
        cell[2] += r.get("diverged_at") is not None
        cell[3] = max(cell[3], ratio)
    lines = [
        "| configuration | " + " | ".join(f"{g}: met, diverged, worst ratio" for g in grids) + " |",
        "|---|" + "---|" * len(grids),
    ]
    for name in sorted(cells, key=lambda n: (n != DEFAULT_LABEL, -sum(c[0] for c in cells[n].values()), n)):
        row = [f"**{name}** (default)" if name == DEFAULT_LABEL else name]
        for g in grids:
            c = cells[name].get(g)
            row.append("–" if c is None else f"{c[0]}/{c[1]}, {c[2]}, {c[3]:.3g}")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def verdict_cells(result: dict[str, Any], ratio: float) -> tuple[str, str, str]:
    """A goal verdict's cells: our RMS ‖e‖ [mm], its ratio to SE3Control's, the share of the
    time at a rotor limit; the divergence (and dashes) for a flight that diverged."""
    if result.get("diverged_at") is not None:
        return f"diverged {result['diverged_at']:.2f} s", "–", "–"
    return f"{1000 * result['rms_norm']:.3g}", f"{ratio:.3g}", f"{100 * result['at_limit']:.1f} %"


def goal_verdicts(results: list[dict[str, Any]]) -> list[tuple[dict[str, Any], dict[str, Any], float, bool]]:
    """Every goal flight of ours with a stored SE3Control flight of the same conditions: the
    flight, that SE3Control flight, the ratio of their RMS ‖e‖ (inf if ours diverged) and
    whether the goal (ratio ≤ 0.2, ≤ 1 % of the time at a rotor limit) is met."""

    def conditions(run: dict[str, Any]) -> tuple:
        keys = ("vehicle", "trajectory", "wind", "rate", "t_final")
        return tuple(run[k] for k in keys) + (run.get("mocap_seed"),)

    se3 = {
        conditions(r["run"]): r
        for r in results
        if r["run"]["group"] == "goal" and r["run"]["label"].startswith("SE3")
    }
    verdicts = []
    for r in results:
        run = r["run"]
        if run["group"] != "goal" or run["label"].startswith("SE3"):
            continue
        ref = se3.get(conditions(run))
        if ref is None or not ref.get("rms_norm"):
            continue
        if r.get("diverged_at") is not None:
            verdicts.append((r, ref, float("inf"), False))
        else:
            q = r["rms_norm"] / ref["rms_norm"]
            verdicts.append((r, ref, q, q <= 0.2 and r["at_limit"] <= 0.01))
    return verdicts


def goal_table(results: list[dict[str, Any]]) -> str:
    """Every goal flight of ours against its SE3Control flight (:func:`goal_verdicts`)."""
    lines = [
        "| vehicle | trajectory | wind | ours | SE3 RMS ‖e‖ [mm] | ours RMS ‖e‖ [mm] | ratio "
        "| ours at limit | goal (≤ 0.2, ≤ 1 %) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    trajectories, winds = ("circle", "lissajous", "minsnap"), ("none", "sinusoid")
    order = list(design_vehicles())

    def key(verdict: tuple) -> tuple:
        run = verdict[0]["run"]
        return (
            run["t_final"],
            run["rate"] != 1000.0,
            run.get("mocap_seed") is not None,
            order.index(run["vehicle"]),
            trajectories.index(run["trajectory"]),
            winds.index(run["wind"]),
            run["label"],
        )

    for r, ref, q, met in sorted(goal_verdicts(results), key=key):
        run = r["run"]
        theirs = f"{1000 * ref['rms_norm']:.3g}"
        ours, ratio, limit = verdict_cells(r, q)
        lines.append(
            f"| {run['vehicle']} | {run['trajectory']} | {run['wind']} | {run['label']} | {theirs} "
            f"| {ours} | {ratio} | {limit} | {'met' if met else 'missed'} |"
        )
    return "\n".join(lines)


def figures(results: list[dict[str, Any]], out: str) -> None:
    """``errors_<vehicle>.png``/``.svg`` per vehicle: ‖e‖ of its noise-free 10-s, 1-kHz goal
    flights, SE3Control, the default (the rule with the differentiator) and the model-based rule
    with the rotor-drag model, one panel per trajectory and wind."""
    import matplotlib

    matplotlib.use("Agg")
    # SVG element ids from a fixed salt, not a random one: the same results, the same bytes.
    matplotlib.rcParams["svg.hashsalt"] = "quadflat"
    import matplotlib.pyplot as plt

    family = configuration
    drawn = [
        r
        for r in results
        if grid(r["run"]) in ("noise-free", "held-out")
        and family(r["run"]["label"]) in ("SE3", DRAG_MODEL_LABEL, DEFAULT_LABEL)
        and "trace" in r
    ]
    # One colour and one legend position per controller across every panel and vehicle:
    # SE3Control in black, ours in the colour cycle by controller.
    families = sorted({family(r["run"]["label"]) for r in drawn} - {"SE3"})

    def style(label: str) -> tuple[int, str]:
        if family(label) == "SE3":
            return (-1, "black")
        i = families.index(family(label))
        return (i, f"C{i % 10}")

    ordered = sorted(drawn, key=lambda r: style(r["run"]["label"])[0])
    for v in design_vehicles():
        mine = [r for r in ordered if r["run"]["vehicle"] == v]
        if not mine:
            continue
        fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True, squeeze=False)
        for i, traj in enumerate(("circle", "lissajous", "minsnap")):
            for j, w in enumerate(("none", "sinusoid")):
                ax = axes[i][j]
                for r in mine:
                    run = r["run"]
                    if (run["trajectory"], run["wind"], run["t_final"]) != (traj, w, 10.0):
                        continue
                    label = "SE3Control" if family(run["label"]) == "SE3" else f"ours ({run['label']})"
                    if r.get("diverged_at") is not None:
                        label += f" (diverged {r['diverged_at']:.2f} s)"
                    ax.semilogy(
                        r["trace"]["t"],
                        np.maximum(r["trace"]["error"], 1e-5),
                        label=label,
                        lw=1,
                        color=style(run["label"])[1],
                    )
                ax.set_title(f"{v}, {traj}, wind: {w}", fontsize=9)
                ax.set_ylabel("‖e‖ [m]")
                ax.grid(True, which="both", lw=0.3)
                ax.legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("t [s]")
        fig.tight_layout()
        for ext in ("png", "svg"):
            fig.savefig(
                os.path.join(out, f"errors_{v}.{ext}"),
                dpi=100,
                metadata={"Software": None} if ext == "png" else {"Date": None},
            )
        plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadflat.studies.design", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", default="docs/design")
    parser.add_argument(
        "--doc", default="docs/ROTORPY.md", help="document whose marked tables are rewritten ('' to skip)"
    )
    parser.add_argument("--groups", default="causes,remedies,noise,noise_scale,minsnap_end,goal")
    parser.add_argument("--duration", type=float, default=10.0, help="goal flights' time [s]")
    parser.add_argument("--settle", type=float, default=3.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--winds", default="none,sinusoid", help="winds of the goal flights")
    parser.add_argument(
        "--only", default="", help="fly only the runs whose label contains one of these |-separated texts"
    )
    parser.add_argument(
        "--skip-stored", action="store_true", help="fly only what no results_*.json in --out holds"
    )
    parser.add_argument(
        "--tables-only",
        action="store_true",
        help="rewrite the document's tables from the results_*.json in --out, fly nothing",
    )
    args = parser.parse_args(argv)
    groups = args.groups.split(",")
    if args.tables_only:
        return write_tables(args.out, args.doc)
    os.makedirs(args.out, exist_ok=True)
    started = time.time()
    runs: list[Run] = []
    if "causes" in groups:
        runs += cause_runs()
    if "yaw" in groups:  # the yaw rows of the causes alone (added after a first causes run)
        runs += [r for r in cause_runs() if r.label.startswith("yaw gain γ4 = 1")]
    if "remedies" in groups:
        runs += remedy_runs()
    if "noise" in groups:
        runs += noise_runs()
    if "noise_scale" in groups:
        runs += noise_scale_runs()
    if "minsnap_end" in groups:
        runs += minsnap_end_runs()
    if "goal" in groups:
        runs += [r for r in goal_runs(args.duration, args.settle) if r.wind in args.winds.split(",")]
    if "sensitivity" in groups:
        runs += sensitivity_runs()
    runs = [r for r in runs if any(part in r.label for part in args.only.split("|"))]
    if args.skip_stored:
        stored = {flight_key(r["run"]) for r in stored_results(args.out)}
        runs = [r for r in runs if flight_key(r.__dict__) not in stored]
    results = run_all(runs, args.jobs)
    summary = {
        "command": "python -m quadflat.studies.design "
        + " ".join(argv if argv is not None else sys.argv[1:]),
        "python": platform.python_version(),
        "elapsed_s": time.time() - started,
        "runs": results,
    }
    tag = "_".join(groups) + ("_" + args.winds.replace(",", "_") if "goal" in groups else "")
    tag += "_" + re.sub(r"[^A-Za-z0-9]+", "_", args.only).strip("_") if args.only else ""
    path = os.path.join(args.out, f"results_{tag}.json")
    with open(path + ".partial", "w") as f:
        json.dump(summary, f, indent=1, default=float)
    os.replace(path + ".partial", path)
    print(f"{len(results)} runs in {time.time() - started:.0f} s; wrote {path}")
    return write_tables(args.out, args.doc) if args.doc else 0


def flight_key(run: dict[str, Any]) -> tuple:
    return (run["group"], run["label"], run["vehicle"], run["trajectory"], run["wind"], run["rate"])


def stored_results(out: str) -> list[dict[str, Any]]:
    """Every flight of the ``results_*.json`` in ``out`` (sorted by file name; a later file's
    flight replaces an earlier one with the same key)."""
    flights: dict[tuple, dict[str, Any]] = {}
    if os.path.isdir(out):
        for name in sorted(os.listdir(out)):
            if name.startswith("results_") and name.endswith(".json"):
                with open(os.path.join(out, name)) as f:
                    for r in json.load(f)["runs"]:
                        flights[flight_key(r["run"])] = r
    return list(flights.values())


def write_tables(out: str, doc: str) -> int:
    """Rewrites the marked tables of ``doc`` from every ``results_*.json`` in ``out`` (sorted by
    name; a later file's flight replaces an earlier one with the same group and label), and
    draws the goal flights' error traces (``errors_<vehicle>.png``/``.svg``)."""
    order = list(design_vehicles())
    results = sorted(stored_results(out), key=lambda r: order.index(r["run"]["vehicle"]))
    if any(r["run"]["group"] == "goal" for r in results):
        figures(results, out)
    with open(doc) as f:
        text = f.read()
    if any(r["run"]["group"] == "goal" for r in results):
        text = replace_block(text, "design:summary", summary_table(results))
        default_rows = [
            r
            for r in results
            if grid(r["run"]) and configuration(r["run"]["label"]) in (DEFAULT_LABEL, "SE3")
        ]
        text = replace_block(text, "design:default", goal_table(default_rows))
    for g in ("causes", "remedies", "noise", "noise_scale", "minsnap_end", "goal"):
        if any(r["run"]["group"] == g for r in results):
            text = replace_block(
                text,
                f"design:{g}",
                goal_table(results)
                if g == "goal"
                else simple_table(results, g, lambda run: run["label"], with_rms_norm=True),
            )
    with open(doc, "w") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
