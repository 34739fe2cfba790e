"""quadflat.studies.estimator: the tables of docs/ESTIMATOR.md are the ones its stored results
give, and the tables' arithmetic (ratios, divergences, the summaries) on made-up runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

from quadflat.studies import design
from quadflat.studies.estimator import (
    CONTROLLERS,
    NO_PRIOR,
    cause_rows,
    cause_runs,
    cause_table,
    grid_runs,
    grid_table,
    table,
)

ROOT = Path(__file__).resolve().parents[2]


def block(name: str) -> str:
    text = (ROOT / "docs" / "ESTIMATOR.md").read_text()
    found = re.search(rf"<!-- BEGIN {name} -->\n(.*?)\n<!-- END", text, re.DOTALL)
    assert found is not None
    return found.group(1)


def stored(name: str) -> list:
    return json.loads((ROOT / "docs" / "estimator" / name).read_text())["runs"]


def test_the_documents_table_is_the_stored_results():
    runs = stored("results.json")
    assert block("estimator:comparison") == table(runs)
    # Every flight has every controller, each keyed by its full options.
    comparison = [r for r in runs if r["group"] == "comparison"]
    rows = {(r["vehicle"], r["trajectory"], r["wind"]) for r in comparison}
    assert len(comparison) == len(rows) * len(CONTROLLERS)
    assert all(r["path"] == "Environment.run(use_mocap=True)" and r["rate"] == 1000.0 for r in comparison)


def test_the_causes_table_is_the_stored_results_of_every_row():
    runs = stored("results.json")
    assert block("estimator:causes") == cause_table(runs)
    causes = [r for r in runs if r["group"] == "causes"]
    # The stored flights are the ones cause_runs gives (options, not metrics), every row flown.
    options = set(cause_runs(11, 5.0, 2.0)[0])
    flown = sorted(json.dumps({k: r[k] for k in options}, sort_keys=True) for r in causes)
    wanted = sorted(json.dumps(r, sort_keys=True) for r in cause_runs(11, 5.0, 2.0))
    assert flown == wanted
    assert len(block("estimator:causes").split("\n\n")[0].splitlines()) == 2 + len(cause_rows())


def test_the_grid_table_is_the_stored_results():
    runs = stored("results_grid.json")
    assert block("estimator:grid") == grid_table(runs, design.stored_results(str(ROOT / "docs" / "design")))
    assert sorted(
        r["run"]["label"] + r["run"]["vehicle"] + r["run"]["trajectory"] + r["run"]["wind"] for r in runs
    ) == sorted(r.label + r.vehicle + r.trajectory + r.wind for r in grid_runs())


def test_each_cause_row_differs_from_its_first_only_in_what_it_names():
    runs = [r for r in cause_runs(11, 5.0, 2.0) if r["controller"] == "estimator"]
    rows = cause_rows()
    firsts = {False: runs[0], True: next(r for r, row in zip(runs, rows) if row[2])}
    assert firsts[False]["estimator"] == NO_PRIOR and firsts[True]["estimator"] == {}
    assert all(first["use_mocap"] and first["plant"] == {} for first in firsts.values())
    for r, (label, named, fixed) in zip(runs, rows):
        first = firsts[fixed]
        changed = {k for k in first if r[k] != first[k]} - {"label", "path"}
        assert r["label"] == label and changed == {k for k in named if first[k] != named[k]} - {
            "estimator"
        } | ({"estimator"} if "estimator" in named else set())
        assert r["estimator"] == {**({} if fixed else NO_PRIOR), **named.get("estimator", {})}


def test_the_causes_ratios_are_to_the_first_row_and_to_se3_on_the_same_conditions():
    runs = cause_runs(11, 5.0, 2.0)
    for r in runs:
        r.update(diverged=False, cause=None, rms=0.1 if r["controller"] == "se3" else 0.01)
    ours = [r for r in runs if r["controller"] == "estimator"]
    ours[1]["rms"] = 0.05
    ours[2].update(diverged=True, cause="ControlError: t = 1.000000 s: State Pitch", rms=None)
    out = cause_table(runs).splitlines()
    assert out[2] == f"| {ours[0]['label']} | 10.00 mm | 1.000 | 100.00 mm | 0.100 × |"
    assert out[3] == f"| {ours[1]['label']} | 50.00 mm | 5.000 | 100.00 mm | 0.500 × |"
    assert out[4].startswith(f"| {ours[2]['label']} | diverged: t = 1.000000 s: State Pitch |")


def test_ratios_and_divergences_are_counted_per_row():
    def run(controller, rms, wind="none"):
        return {
            "vehicle": "v",
            "trajectory": "t",
            "wind": wind,
            "seed": 1,
            "duration": 5.0,
            "settle": 2.0,
            "controller": controller,
            "diverged": rms is None,
            "cause": "ControlError: t = 1.000000 s: State Pitch" if rms is None else None,
            "rms": rms,
        }

    runs = [run("default", None), run("estimator", 0.002), run("estimator_imu", 0.001), run("se3", 0.1)]
    runs += [run("default", 0.05, "w"), run("estimator", 0.03, "w"), run("estimator_imu", 0.004, "w")]
    runs += [run("se3", 0.1, "w")]
    out = table(runs)
    assert "| v | t | none | diverged: t = 1.000000 s: State Pitch | 2.00 mm (0.020 ×) |" in out
    assert "at most 0.300 × SE3Control's" in out and "accelerometer 0.040 ×" in out
    assert "the default diverges on 1, the estimator option on 0" in out


def test_the_causes_reading_holds_on_the_stored_rows():
    """Each claim of docs/ESTIMATOR.md's "How the rows read" against the stored cause rows."""
    runs = stored("results.json")
    rms = {r["label"]: r["rms"] for r in runs if r["group"] == "causes" and r["controller"] == "estimator"}
    first = rms["as in the comparison (RotorPy's mocap)"]
    true = rms["true state (use_mocap=False)"]
    # Not the noise in the first place: two thirds of it on the true state, a start transient.
    assert 0.3 * first < true < 0.7 * first and rms["mocap noise off (every density 0)"] == true
    assert rms["10-s flight, window t ≥ 5 s"] < 0.1 * first
    # The rotor drag present at the start; made large by the slow motors; not the lag model.
    assert rms["true state, plant's rotor drag off"] < 2e-3
    assert rms["vehicle's motors tau_m = 1 ms (plant and controller)"] < 2e-3
    assert rms["plant's motors tau_m = 1 ms (controller for 72 ms)"] < 0.5 * first
    assert abs(rms["estimator without the motor lag (motor_time_constant = 0)"] / first - 1) < 0.1
    # The velocity noise alone gives the first row's RMS.
    assert abs(rms["mocap noise on the velocity only"] / first - 1) < 0.05
    # U moves the transient both ways: U = 200 removes about two thirds of it, U = 2 about a
    # quarter; a held 100-Hz motion capture makes it about a quarter larger.
    assert 0.25 < rms["U = 200 m/s⁴ (disturbance_snap)"] / first < 0.45
    assert 0.6 < rms["U = 2 m/s⁴ (disturbance_snap)"] / first < 0.9
    assert 1.1 < rms["mocap at 100 Hz, held (measurement_rate = 100)"] / first < 1.4
    # The fix: the first row about ten times smaller, the true state about a millimetre; what is
    # left, the steady state, just above 0.2 x.
    assert rms["σ_d0 = g (the default now)"] < 0.15 * first and rms["σ_d0 = g, true state"] < 2e-3
    se3 = {
        r["duration"]: r["rms"]
        for r in runs
        if r["group"] == "causes"
        and r["label"] == "SE3Control"
        and r["use_mocap"]
        and r["plant"] == {}
        and r["mocap_rate"] is None
        and r["mocap"]["v"] > 0
    }
    assert 0.2 < rms["σ_d0 = g, 10-s flight, window t ≥ 5 s"] / se3[10.0] < 0.3


def test_the_grid_reading_holds():
    """docs/ESTIMATOR.md's reading of the grids: the option does not regress on the true state."""
    assert "meets the goal on 12/12 flights of the true-state grid and 12/12 of the held-out grid" in block(
        "estimator:grid"
    )
