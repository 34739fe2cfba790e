"""Issue 8: causes of our controller's error on RotorPy's plants, each isolated by a flight, and
the remedies, each a row; then the default design against ``SE3Control`` on every flight.

``python -m quadflat.studies.design --out docs/design --doc docs/ROTORPY.md`` regenerates the
numbers of docs/ROTORPY.md's issue-8 section: ``results.json`` (every flight, every metric),
``errors_<vehicle>.png``/``.svg`` (error traces, ours against SE3) and the marked tables.

The flight loop, trajectories, winds and metrics are the comparison study's
(:mod:`quadflat.studies.rotorpy`); a cause is isolated by changing one thing of the *plant's
parameters* for that flight only (``aero`` off, ``k_d = 0``, ``tau_m``), never in the rows that
compare against SE3, where the plant is RotorPy's as shipped.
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

from ..design import design_config
from ..rotorpy import HosmController
from .rotorpy import (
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
RATE_LABEL = "default (rule + quasi-continuous), reference-rate feedforward"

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


def options(**kw: Any) -> tuple:
    return tuple(sorted(kw.items()))


def rule_eq10(**kw: Any) -> tuple:
    """The design rule's options with Eq. (10)'s feedforward v* = x*⁗ (``feedforward =
    "reference"``): the rule's default until the reference-rate feedforward became it, after these
    rows were flown; kept so that they fly again as stored."""
    return options(feedforward="reference", **kw)


def execute(run: Run) -> dict[str, Any]:
    quad_params = dict(vehicles()[run.vehicle])
    plant = dict(quad_params, **dict(run.plant))
    if run.options is None:
        from rotorpy.controllers.quadrotor_control import SE3Control

        controller: Any = SE3Control(quad_params)
    else:
        # The controller is built from the vehicle as shipped: it never sees the overrides.
        controller = HosmController(quad_params, **dict(run.options))
    flight = fly(
        plant,
        controller,
        trajectory(run.trajectory),
        wind(run.wind),
        run.t_final,
        rate=run.rate,
        aero=run.aero,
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
        rule = design_config(vehicles()[v])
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
            Run(label="rule + differentiator + quasi-continuous (the default)", options=rule_eq10(), **c),
        ]
    return runs


def goal_runs(t_final: float, settle: float) -> list[Run]:
    runs = []
    for v in vehicles():
        for traj in ("circle", "lissajous", "minsnap"):
            for w in ("none", "sinusoid"):
                base = dict(group="goal", vehicle=v, trajectory=traj, wind=w, t_final=t_final, settle=settle)
                runs.append(Run(label="SE3", options=None, **base))
                runs.append(Run(label="default (rule + quasi-continuous)", options=rule_eq10(), **base))
                runs.append(Run(label="rule + nested", options=rule_eq10(position_law="nested"), **base))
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
            Run(
                label="default (rule + quasi-continuous), 500 Hz", options=rule_eq10(sample_time=2e-3), **base
            )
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
                runs.append(Run(label="default (rule + quasi-continuous), 10 s", options=rule_eq10(), **base))
                runs.append(
                    Run(
                        label=f"{RATE_LABEL}, 10 s",
                        options=options(feedforward="reference_rate"),
                        **base,
                    )
                )
                if (v, traj) == ("crazyflie", "circle"):
                    runs.append(
                        Run(label="rule + nested, 10 s", options=rule_eq10(position_law="nested"), **base)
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
                            label=f"default, feedforward = {source}, snap_bound = {bound}, 10 s",
                            options=options(feedforward=source, snap_bound=bound),
                            **base,
                        )
                    )
    return runs


def goal_table(results: list[dict[str, Any]]) -> str:
    lines = [
        "| vehicle | trajectory | wind | ours | SE3 RMS ‖e‖ [mm] | ours RMS ‖e‖ [mm] | ratio "
        "| ours at limit | goal (≤ 0.2, ≤ 1 %) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    se3 = {
        (
            r["run"]["vehicle"],
            r["run"]["trajectory"],
            r["run"]["wind"],
            r["run"]["rate"],
            r["run"]["t_final"],
        ): r
        for r in results
        if r["run"]["group"] == "goal" and r["run"]["label"].startswith("SE3")
    }
    trajectories, winds = ("circle", "lissajous", "minsnap"), ("none", "sinusoid")
    order = list(vehicles())

    def key(r: dict[str, Any]) -> tuple:
        run = r["run"]
        return (
            run["t_final"],
            run["rate"] != 1000.0,
            order.index(run["vehicle"]),
            trajectories.index(run["trajectory"]),
            winds.index(run["wind"]),
            run["label"],
        )

    for r in sorted(results, key=key):
        run = r["run"]
        if run["group"] != "goal" or run["label"].startswith("SE3"):
            continue
        ref = se3.get((run["vehicle"], run["trajectory"], run["wind"], run["rate"], run["t_final"]))
        if ref is None:
            continue  # its SE3 flight is not stored (yet)
        theirs = "–" if ref.get("diverged_at") is not None else f"{1000 * ref['rms_norm']:.3g}"
        if r.get("diverged_at") is not None:
            ours, ratio, limit, goal = f"diverged {r['diverged_at']:.2f} s", "–", "–", "missed"
        else:
            ours = f"{1000 * r['rms_norm']:.3g}"
            q = r["rms_norm"] / ref["rms_norm"] if ref.get("rms_norm") else float("nan")
            ratio, limit = f"{q:.3g}", f"{100 * r['at_limit']:.1f} %"
            goal = "met" if q <= 0.2 and r["at_limit"] <= 0.01 else "missed"
        lines.append(
            f"| {run['vehicle']} | {run['trajectory']} | {run['wind']} | {run['label']} | {theirs} "
            f"| {ours} | {ratio} | {limit} | {goal} |"
        )
    return "\n".join(lines)


def figures(results: list[dict[str, Any]], out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    # SVG element ids from a fixed salt, not a random one: the same results, the same bytes.
    matplotlib.rcParams["svg.hashsalt"] = "quadflat"
    import matplotlib.pyplot as plt

    # One colour and one legend position per controller across every panel: SE3Control in black,
    # ours in the colour cycle by label.
    labels = sorted({r["run"]["label"] for r in results if r["run"]["group"] == "goal"} - {"SE3"})

    def style(label: str) -> tuple[int, str]:
        if label == "SE3":
            return (-1, "black")
        return (labels.index(label), f"C{labels.index(label) % 10}")

    goal = [r for r in results if r["run"]["group"] == "goal"]
    ordered = sorted(goal, key=lambda r: style(r["run"]["label"])[0])
    for v in vehicles():
        fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True, squeeze=False)
        for i, traj in enumerate(("circle", "lissajous", "minsnap")):
            for j, w in enumerate(("none", "sinusoid")):
                ax = axes[i][j]
                for r in ordered:
                    run = r["run"]
                    if run["group"] != "goal" or (run["vehicle"], run["trajectory"], run["wind"]) != (
                        v,
                        traj,
                        w,
                    ):
                        continue
                    if run["rate"] != 1000.0 or run["label"].endswith(", 10 s"):
                        continue
                    label = "SE3Control" if run["label"] == "SE3" else f"ours ({run['label']})"
                    if r.get("diverged_at") is not None:
                        label += f" (diverged {r['diverged_at']:.2f} s)"
                    if "trace" not in r:
                        continue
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
    parser.add_argument("--groups", default="causes,remedies,goal")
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
    order = list(vehicles())
    results = sorted(stored_results(out), key=lambda r: order.index(r["run"]["vehicle"]))
    if any(r["run"]["group"] == "goal" for r in results):
        figures(results, out)
    with open(doc) as f:
        text = f.read()
    for g in ("causes", "remedies", "goal"):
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
