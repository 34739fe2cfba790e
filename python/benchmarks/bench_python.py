"""Benchmarks of the Python package (BENCHMARKS.md, "Python package").

    python3 python/benchmarks/bench_python.py [--repeats 5]

1. The batch API: each map on N = 1, 10^3, 10^6 points (the 64 reference points of
   generated/reference_vectors.json cycled, as bench/benches/batch_loop.rs does in Rust), inputs
   already numpy arrays; the minimum over repeats of the time per call, per point and points/s.
2. One ``HosmController.update`` against one ``SE3Control.update`` in the same process: each
   controller flies the study's Hummingbird circle (docs/ROTORPY.md) for 1 s at 1 kHz, its
   update calls timed one by one; minimum over repeats of the mean per call.

Extra load only ever adds time: the minimum is the least disturbed measurement.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import quadflat

ROOT = Path(__file__).resolve().parents[2]
MAPS = {
    "flat_to_state": (quadflat.flat_to_state, ["jet", "params"]),
    "flat_to_input": (quadflat.flat_to_input, ["jet", "params"]),
    "state_to_flat": (quadflat.state_to_flat, ["chi", "xi", "xi_dot", "params"]),
    "linearizing_law": (quadflat.linearizing_law, ["z", "v", "params"]),
}


def batch_inputs(cases: list[dict], names: list[str], n: int) -> dict[str, np.ndarray]:
    points = [cases[i % 64]["inputs"] for i in range(n)]
    return {name: np.ascontiguousarray([p[name] for p in points], dtype=np.float64) for name in names}


def best(call, repeats: int, inner: int) -> float:
    """Minimum over repeats of the mean time of `inner` calls [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            call()
        times.append((time.perf_counter() - start) / inner)
    return min(times)


def maps_table(repeats: int) -> str:
    with open(ROOT / "generated" / "reference_vectors.json") as f:
        vectors = json.load(f)["functions"]
    lines = [
        "| map | N = 1: per call [µs] | N = 10³: per point [ns] | N = 10⁶: per point [ns] | N = 10⁶: points/s |",  # noqa: E501
        "|---|---:|---:|---:|---:|",
    ]
    for name, (function, ports) in MAPS.items():
        cases = vectors[name]
        single = {port: np.asarray(cases[0]["inputs"][port], dtype=np.float64) for port in ports}
        t1 = best(lambda f=function, a=single: f(**a), repeats, 20_000)
        mid = batch_inputs(cases, ports, 1_000)
        t3 = best(lambda f=function, a=mid: f(**a), repeats, 2_000)
        big = batch_inputs(cases, ports, 1_000_000)
        t6 = best(lambda f=function, a=big: f(**a), repeats, 3)
        lines.append(
            f"| {name} | {t1 * 1e6:.2f} | {t3 / 1e3 * 1e9:.1f} | {t6 / 1e6 * 1e9:.1f} | {1e6 / t6:.3g} |"
        )
    return "\n".join(lines)


def update_table(repeats: int) -> str:
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.vehicles.hummingbird_params import quad_params
    from rotorpy.wind.default_winds import NoWind

    from quadflat.rotorpy import HosmController
    from quadflat.studies.rotorpy import fly, hosm_config, trajectory

    class Timed:
        """Times the wrapped controller's update calls inside a closed-loop flight."""

        def __init__(self, inner) -> None:
            self.inner, self.calls, self.total = inner, 0, 0.0

        def update(self, t, state, flat):
            start = time.perf_counter()
            out = self.inner.update(t, state, flat)
            self.total += time.perf_counter() - start
            self.calls += 1
            return out

    def per_call(make) -> float:
        best_mean = float("inf")
        for _ in range(repeats):
            timed = Timed(make())
            fly(quad_params, timed, trajectory("circle"), NoWind(), 1.0)
            best_mean = min(best_mean, timed.total / timed.calls)
        return best_mean

    rows = {
        "SE3Control.update (RotorPy)": lambda: SE3Control(quad_params),
        "HosmController.update, FB model, γ = 12.5": lambda: HosmController(
            quad_params, hosm_config(12.5, "feedback", "model")
        ),
        "HosmController.update, FF differentiator, γ = 12.5": lambda: HosmController(
            quad_params, hosm_config(12.5, "feedforward", "differentiator")
        ),
    }
    lines = ["| call (closed loop, Hummingbird circle, 1 s at 1 kHz) | per call [µs] |", "|---|---:|"]
    for label, make in rows.items():
        lines.append(f"| {label} | {per_call(make) * 1e6:.1f} |")
    controller = quadflat.Controller(
        hosm_config(12.5, "feedback", "model"), [0.5, 9.81, 3.65e-3, 3.68e-3, 7.03e-3]
    )
    jet = np.zeros(18)
    jet[10] = 1.0
    chi = quadflat.flat_to_state(jet, controller.params)["chi"]
    controller.reset(0.0, chi, jet)
    step = best(lambda: controller.step(0.0, chi, jet), repeats, 20_000)
    lines.append(f"| of which quadflat.Controller.step (binding + Rust), at hover | {step * 1e6:.2f} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    import os

    print(f"load average at start: {os.getloadavg()}")
    print(maps_table(args.repeats))
    print()
    print(update_table(args.repeats))
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
