"""The estimator option (issue 16) on RotorPy's motion-capture path, against the default and
SE3Control.

``python -m quadflat.studies.estimator --out docs/estimator --doc docs/ESTIMATOR.md`` flies every
run, writes ``results.json`` (every run keyed by its full options, every metric) and rewrites the
marked table of the document from it; ``--tables-only`` rewrites the table from the stored
``results.json`` without flying.

Each flight is RotorPy's own measured-state path, ``Environment(...).run(use_mocap=True)`` at
1 kHz with the Environment's default motion capture and IMU (no artifacts), numpy's global
generator seeded with the run's seed right before it (so every controller of a row sees the same
noise draws where it draws the same numbers), the vehicle starting on the reference. The
controllers: ``HosmController(quad_params)`` (the design rule's default), the same with
``derivative_source="estimator"``, that with RotorPy's accelerometer fused through
:class:`quadflat.rotorpy.ImuFeed` (``estimator={"accelerometer_noise_density": 0.038**2}``,
RotorPy's ``Imu`` default as it writes it), and RotorPy's ``SE3Control`` on the same measurements.
The metric is the RMS of the true position's distance from the reference over t >= ``settle``;
a controller error or RotorPy's safety exit before the end is a divergence (its time and cause).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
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


def make_controller(name: str, quad_params: Mapping[str, Any]) -> tuple[Any, Optional[ImuFeed]]:
    """The controller ``name`` of :data:`CONTROLLERS` and its RotorPy estimator hook (or None)."""
    if name == "default":
        return HosmController(quad_params), None
    if name == "estimator":
        return HosmController(quad_params, derivative_source="estimator"), None
    if name == "estimator_imu":
        c = HosmController(
            quad_params,
            derivative_source="estimator",
            estimator={"accelerometer_noise_density": IMU_NOISE_DENSITY},
        )
        return c, ImuFeed(c)
    if name == "se3":
        from rotorpy.controllers.quadrotor_control import SE3Control

        return SE3Control(quad_params), None
    raise ValueError(f"unknown controller {name!r}")


def execute(run: Mapping[str, Any]) -> dict[str, Any]:
    """One flight of ``run`` (its options: vehicle, trajectory, wind, controller, seed, duration,
    settle, rate): the options and its metrics."""
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor

    quad_params = vehicles()[run["vehicle"]]
    traj = trajectory(run["trajectory"])
    start = initial_state(quad_params, traj.update(0.0))
    vehicle = Multirotor(quad_params, initial_state=start, control_abstraction="cmd_ctbm")
    controller, estimator = make_controller(run["controller"], quad_params)
    env = Environment(
        vehicle,
        controller,
        traj,
        wind_profile=wind(run["wind"]),
        sim_rate=run["rate"],
        estimator=estimator,
    )
    np.random.seed(run["seed"])
    out: dict[str, Any] = dict(run)
    try:
        result = env.run(
            t_final=run["duration"],
            terminate=False,
            use_mocap=True,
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


def runs(seed: int, duration: float, settle: float) -> list[dict[str, Any]]:
    return [
        {
            "vehicle": v,
            "trajectory": tr,
            "wind": w,
            "controller": c,
            "seed": seed,
            "duration": duration,
            "settle": settle,
            "rate": 1000.0,
            "path": "Environment.run(use_mocap=True)",
        }
        for v, tr, w in FLIGHTS
        for c in CONTROLLERS
    ]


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


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadflat.studies.estimator", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", default="docs/estimator", help="directory for results.json")
    parser.add_argument("--doc", default="docs/ESTIMATOR.md", help="document whose marked table is rewritten")
    parser.add_argument("--seed", type=int, default=11, help="numpy's global seed before each flight")
    parser.add_argument("--duration", type=float, default=5.0, help="flight time [s]")
    parser.add_argument("--settle", type=float, default=2.0, help="start of the metrics window [s]")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument(
        "--tables-only", action="store_true", help="rewrite the table from the stored results"
    )
    args = parser.parse_args(argv)
    path = os.path.join(args.out, "results.json")
    if args.tables_only:
        with open(path) as f:
            results = json.load(f)["runs"]
    else:
        if not 0 <= args.settle < args.duration:
            parser.error("--settle must be in [0, --duration)")
        os.makedirs(args.out, exist_ok=True)
        started = time.time()
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            results = list(pool.map(execute, runs(args.seed, args.duration, args.settle)))
        import rotorpy

        summary = {
            "command": "python -m quadflat.studies.estimator "
            + " ".join(argv if argv is not None else sys.argv[1:]),
            "rotorpy": getattr(rotorpy, "__version__", "3.0.0"),
            "python": platform.python_version(),
            "elapsed_s": time.time() - started,
            "runs": results,
        }
        tmp = path + ".partial"
        with open(tmp, "w") as f:
            json.dump(summary, f, indent=1)
        os.replace(tmp, path)
    with open(args.doc) as f:
        text = f.read()
    with open(args.doc, "w") as f:
        f.write(replace_block(text, "estimator:comparison", table(results)))
    print(f"{len(results)} runs; wrote {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
