"""quadflat.studies.estimator: the table of docs/ESTIMATOR.md is the one its stored results give,
and the table's arithmetic (ratios, divergences, the summary's worst ratios) on made-up runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

from quadflat.studies.estimator import CONTROLLERS, table

ROOT = Path(__file__).resolve().parents[2]


def test_the_documents_table_is_the_stored_results():
    text = (ROOT / "docs" / "ESTIMATOR.md").read_text()
    block = re.search(r"<!-- BEGIN estimator:comparison -->\n(.*?)\n<!-- END", text, re.DOTALL)
    assert block is not None
    runs = json.loads((ROOT / "docs" / "estimator" / "results.json").read_text())["runs"]
    assert block.group(1) == table(runs)
    # Every flight has every controller, each keyed by its full options.
    rows = {(r["vehicle"], r["trajectory"], r["wind"]) for r in runs}
    assert len(runs) == len(rows) * len(CONTROLLERS)
    assert all(r["path"] == "Environment.run(use_mocap=True)" and r["rate"] == 1000.0 for r in runs)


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
