"""Sentences of docs/VEHICLES.md and docs/ROTORPY_DESIGN.md that state an outcome, each checked
against the table it summarizes (the tables themselves are checked against the stored flights:
test_vehicles.py, and the studies' --tables-only commands write them).

A claim is the sentence's words as the document writes them, the marked table, the row (cells
that identify it), the column and the start of the cell the words quote (its numbers are in the
words): the test fails when the document's words are gone or when the table's cell no longer says
what the words say."""

from __future__ import annotations

import os
import re

import pytest

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs")


def _read(doc: str) -> str:
    with open(os.path.join(DOCS, doc)) as f:
        return f.read()


def table(doc: str, marker: str) -> list[dict[str, str]]:
    """The rows of the marked table ``marker`` of ``doc`` as {header: cell}."""
    block = re.search(rf"<!-- BEGIN {re.escape(marker)} -->\n(.*?)\n<!-- END", _read(doc), re.DOTALL)
    assert block is not None, marker
    lines = block.group(1).splitlines()

    def split(line: str) -> list[str]:
        return [c.strip() for c in line.strip().strip("|").split(" | ")]

    header = split(lines[0])
    return [dict(zip(header, split(line))) for line in lines[2:]]


def cell(doc: str, marker: str, row: dict[str, str], column: str) -> str:
    rows = [r for r in table(doc, marker) if all(r.get(k) == v for k, v in row.items())]
    assert len(rows) == 1, (marker, row, len(rows))
    return rows[0][column]


DESIGN = "ROTORPY_DESIGN.md"
LAG = "rule + differentiator + QC, reference-rate feedforward, lag compensation"
DEFAULT = "**rule + differentiator + QC, reference-rate feedforward** (default)"

#: (document, the document's words, marked table, row, column, the part of the cell quoted).
CLAIMS: list[tuple[str, str, str, dict[str, str], str, str]] = [
    (
        DESIGN,
        "12/12 noise-free",
        "design:summary",
        {"configuration": LAG},
        "noise-free: met, diverged, worst ratio",
        "12/12",
    ),
    (
        DESIGN,
        "12/12 held-out",
        "design:summary",
        {"configuration": LAG},
        "held-out: met, diverged, worst ratio",
        "12/12",
    ),
    (
        DESIGN,
        "but 11/12 at 500 Hz",
        "design:summary",
        {"configuration": LAG},
        "500 Hz: met, diverged, worst ratio",
        "11/12",
    ),
    (
        DESIGN,
        "where the default has 12/12",
        "design:summary",
        {"configuration": DEFAULT},
        "500 Hz: met, diverged, worst ratio",
        "12/12",
    ),
    (
        DESIGN,
        "6.03 mm against SE3Control's 24.4, ratio 0.247",
        "design:goal",
        {"vehicle": "crazyflie", "trajectory": "circle", "wind": "none", "ours": f"{LAG}, 500 Hz, 10 s"},
        "ours RMS ‖e‖ [mm]",
        "6.03",
    ),
    (
        DESIGN,
        "ratio 0.247",
        "design:goal",
        {"vehicle": "crazyflie", "trajectory": "circle", "wind": "none", "ours": f"{LAG}, 500 Hz, 10 s"},
        "ratio",
        "0.247",
    ),
    (
        DESIGN,
        "the default 2.7 mm",
        "design:goal",
        {
            "vehicle": "crazyflie",
            "trajectory": "circle",
            "wind": "none",
            "ours": "rule + differentiator + QC, reference-rate feedforward, 500 Hz, 10 s",
        },
        "ours RMS ‖e‖ [mm]",
        "2.7",
    ),
]


VEHICLES = "VEHICLES.md"
STEP = {"vehicle": "crazyflie", "reference": "step 1 s"}
OFF = "without the lag compensation (the default)"
ON = "with the lag compensation"
RMS, MAX, DIVERGED = "RMS ‖e‖ [mm]", "max ‖e‖ [mm]", "diverged"
CIRCLE_120 = {"vehicle": "crazyflie", "reference": "circle 2 m, 0.2 Hz"}
CIRCLE_04 = {"vehicle": "crazyflie", "reference": "circle 1 m, 0.4 Hz"}
CIRCLE_025 = {"vehicle": "crazyflie", "reference": "circle 1 m, 0.25 Hz"}
HUMMINGBIRD_STEP = {"vehicle": "hummingbird", "reference": "step 1 s"}
RULE_5MS = "the rule (5 ms: nothing to compensate)"
SWEEP_RMS, SWEEP_SE3, SWEEP_MAX = "ours RMS ‖e‖ [mm]", "SE3 RMS ‖e‖ [mm]", "ours max ‖e‖ [mm]"
SUMMARY_MET = "goal met"

CLAIMS += [
    (
        VEHICLES,
        "it refuses the 1-s step before flying",
        "vehicles:causes",
        {**STEP, "run": OFF},
        RMS,
        "refused: reference at t = ",
    ),
    (
        VEHICLES,
        'row "…, not refused", it diverges at 2.36 s',
        "vehicles:causes",
        {**STEP, "run": "without the lag compensation, not refused"},
        DIVERGED,
        "2.36 s",
    ),
    (
        VEHICLES,
        '(row "…, snap_bound 400": diverges at 2.35 s)',
        "vehicles:causes",
        {**STEP, "run": "without the compensation, snap_bound 400"},
        DIVERGED,
        "2.35 s",
    ),
    (
        VEHICLES,
        "the model-based sliding variables neither (2.71 s)",
        "vehicles:causes",
        {**STEP, "run": "model-based sliding variables (rotor-drag model), without the compensation"},
        DIVERGED,
        "2.71 s",
    ),
    (VEHICLES, "circle swings 335 mm off", "vehicles:causes", {**CIRCLE_120, "run": OFF}, MAX, "335"),
    (VEHICLES, "(240 mm RMS against", "vehicles:causes", {**CIRCLE_120, "run": OFF}, RMS, "240"),
    (
        VEHICLES,
        "against SE3Control's 24.3 mm",
        "vehicles:causes",
        {**CIRCLE_120, "run": "SE3Control"},
        RMS,
        "24.3",
    ),
    (VEHICLES, "with the compensation, 2.66 mm", "vehicles:causes", {**CIRCLE_120, "run": ON}, RMS, "2.66"),
    (VEHICLES, "the 0.4 Hz one swings 168 mm off", "vehicles:causes", {**CIRCLE_04, "run": OFF}, MAX, "168"),
    (VEHICLES, "43.2 mm RMS against", "vehicles:causes", {**CIRCLE_04, "run": OFF}, RMS, "43.2"),
    (VEHICLES, "SE3Control's 308 mm", "vehicles:causes", {**CIRCLE_04, "run": "SE3Control"}, RMS, "308"),
    (VEHICLES, "1.82 mm with the compensation", "vehicles:causes", {**CIRCLE_04, "run": ON}, RMS, "1.82"),
    (VEHICLES, "the 0.25 Hz one 2.39 mm", "vehicles:causes", {**CIRCLE_025, "run": OFF}, RMS, "2.39"),
    (VEHICLES, "but 38.5 mm at the start", "vehicles:causes", {**CIRCLE_025, "run": OFF}, MAX, "38.5"),
    (
        VEHICLES,
        "(75.5 mm max with the unadapted L",
        "vehicles:causes",
        {**HUMMINGBIRD_STEP, "run": f"{RULE_5MS}, not refused"},
        MAX,
        "75.5",
    ),
    (
        VEHICLES,
        "like SE3Control's 73.8 mm",
        "vehicles:causes",
        {**HUMMINGBIRD_STEP, "run": "SE3Control"},
        MAX,
        "73.8",
    ),
    (
        VEHICLES,
        "L costs more: 140 mm",
        "vehicles:causes",
        {**HUMMINGBIRD_STEP, "run": "snap_bound raised so that L covers |x*⁗| + A (1.1 × 311 m/s⁴ + 236)"},
        MAX,
        "140",
    ),
    (
        VEHICLES,
        'row "plant motors 0.5 ms", 1.40 s',
        "vehicles:causes",
        {**HUMMINGBIRD_STEP, "run": "the rule, plant motors 0.5 ms"},
        DIVERGED,
        "1.40 s",
    ),
    (
        VEHICLES,
        "The 1.5-s step is at 1.29 mm",
        "vehicles:causes",
        {"vehicle": "hummingbird", "reference": "step 1.5 s", "run": RULE_5MS},
        RMS,
        "1.29",
    ),
    (
        VEHICLES,
        "against SE3Control's 19.8 mm",
        "vehicles:causes",
        {"vehicle": "hummingbird", "reference": "step 1.5 s", "run": "SE3Control"},
        RMS,
        "19.8",
    ),
    (VEHICLES, "10.6 mm RMS both", "vehicles:causes", {**STEP, "run": ON}, RMS, "10.6"),
    (
        VEHICLES,
        "10.6 mm RMS both",
        "vehicles:causes",
        {**STEP, "run": "with the lag compensation, measured rotor speeds"},
        RMS,
        "10.6",
    ),
    (
        VEHICLES,
        "37.2 mm max, where without",
        "vehicles:causes",
        {**STEP, "run": "model-based sliding variables (rotor-drag model)"},
        MAX,
        "37.2",
    ),
    # The sweep.
    (
        VEHICLES,
        "on all 5 flights flown, worst ratio 0.0594",
        "vehicles:summary",
        {"vehicle": "crazyflie", "group": "sweep"},
        "worst ratio to SE3",
        "0.0594",
    ),
    (
        VEHICLES,
        "on all 5 flights flown",
        "vehicles:summary",
        {"vehicle": "crazyflie", "group": "sweep"},
        SUMMARY_MET,
        "5/5",
    ),
    (
        VEHICLES,
        "worst ratio 0.0594 (the 2-s step at 150 ms)",
        "vehicles:sweep",
        {"vehicle": "crazyflie", "tau_m [ms]": "150", "reference": "step 2 s"},
        "ratio",
        "0.0594",
    ),
    (
        VEHICLES,
        "On the Hummingbird it meets it on all 3 flights flown",
        "vehicles:summary",
        {"vehicle": "hummingbird", "group": "sweep"},
        SUMMARY_MET,
        "3/3",
    ),
    (
        VEHICLES,
        "worst ratio 0.143 (the 0.5 m circle at 0.5 Hz at 20 ms)",
        "vehicles:sweep",
        {"vehicle": "hummingbird", "tau_m [ms]": "20", "reference": "circle 0.5 m, 0.5 Hz"},
        "ratio",
        "0.143",
    ),
    (
        VEHICLES,
        "worst ratio 0.143",
        "vehicles:summary",
        {"vehicle": "hummingbird", "group": "sweep"},
        "worst ratio to SE3",
        "0.143",
    ),
    (
        VEHICLES,
        "against SE3Control's 32.7 mm",
        "vehicles:sweep",
        {"vehicle": "hummingbird", "tau_m [ms]": "20", "reference": "step 1 s"},
        SWEEP_SE3,
        "32.7",
    ),
    (
        VEHICLES,
        "where SE3Control diverged at 3.03 s",
        "vehicles:sweep",
        {"vehicle": "hummingbird", "tau_m [ms]": "150", "reference": "circle 0.5 m, 0.5 Hz"},
        SWEEP_SE3,
        "diverged 3.03 s",
    ),
    (
        VEHICLES,
        "(check 4: the lag leaves 0.795 rad/s² of ψ̈ to the yaw law",
        "vehicles:sweep",
        {"vehicle": "hummingbird", "tau_m [ms]": "150", "reference": "circle 0.5 m, 0.5 Hz"},
        SWEEP_RMS,
        "refused",
    ),
    (
        VEHICLES,
        "5 of the Hummingbird",
        "vehicles:summary",
        {"vehicle": "hummingbird", "group": "sweep"},
        "refused",
        "5",
    ),
    (
        VEHICLES,
        "3 flights of the Crazyflie are refused",
        "vehicles:summary",
        {"vehicle": "crazyflie", "group": "sweep"},
        "refused",
        "3",
    ),
    # Convergence.
    (
        VEHICLES,
        "the goal is met on all 24 flights flown",
        "vehicles:summary",
        {"vehicle": "crazyflie", "group": "convergence"},
        SUMMARY_MET,
        "24/24",
    ),
    (
        VEHICLES,
        "Hummingbird it is met on 8 of 20, none diverges, and 6 are refused",
        "vehicles:summary",
        {"vehicle": "hummingbird", "group": "convergence"},
        SUMMARY_MET,
        "8/20",
    ),
    (
        VEHICLES,
        "none diverges, and 6 are refused",
        "vehicles:summary",
        {"vehicle": "hummingbird", "group": "convergence"},
        "refused",
        "6",
    ),
    # Cause 5 and the default's grid.
    (
        VEHICLES,
        'rows "the default" and "the default, not refused": diverged at 1.40 s',
        "vehicles:causes",
        {"vehicle": "hummingbird", "reference": "circle 2 m, 0.5 Hz", "run": "the default, not refused"},
        DIVERGED,
        "1.40 s",
    ),
    (
        VEHICLES,
        "where SE3Control stays bounded at 208 mm",
        "vehicles:causes",
        {"vehicle": "hummingbird", "reference": "circle 2 m, 0.5 Hz", "run": "SE3Control"},
        MAX,
        "208",
    ),
    (
        VEHICLES,
        "the Crazyflie's 2 m circle at 0.25 Hz (236 mm max",
        "vehicles:default",
        {"vehicle": "crazyflie", "reference": "circle 2 m, 0.25 Hz"},
        "max ‖e‖ [mm]",
        "236",
    ),
    (
        VEHICLES,
        "below 5 cm from 2.93 s on",
        "vehicles:default",
        {"vehicle": "crazyflie", "reference": "circle 2 m, 0.25 Hz"},
        "below 5 cm from [s]",
        "2.93",
    ),
    (
        VEHICLES,
        "with the compensation, A = 506 m/s⁴, it is 20.4 mm",
        "vehicles:convergence",
        {"vehicle": "crazyflie", "trajectory": "circle 2 m, 0.25 Hz", "start": "on the reference"},
        "ours: max ‖e‖ [mm], below 5 cm from [s]",
        "20.4",
    ),
]


def test_the_default_never_diverges_on_its_grid():
    """ "On the grid the default never diverges: of its 26 flights 18 track, 7 are refused before
    flying, and 1 is bounded but slower", each refusal naming its bound."""
    text = " ".join(_read(VEHICLES).split())
    assert (
        "**On the grid the default never diverges: of its 26 flights 18 track, 7 are refused before"
        " flying, and 1 is bounded but slower**, the Crazyflie's 2 m circle at 0.25 Hz"
    ) in text
    with open(os.path.join(DOCS, "..", "README.md")) as f:
        readme = " ".join(f.read().split())
    assert (
        "the default never diverges: 18 of 26 flights track, 7 are refused, 1 is bounded but slower" in readme
    )
    rows = table(VEHICLES, "vehicles:default")
    verdicts = [r["the default"] for r in rows]
    assert len(rows) == 26 and "diverged" not in verdicts and "not flown" not in verdicts
    assert (verdicts.count("tracks"), verdicts.count("refused")) == (18, 7)
    slower = [(r["vehicle"], r["reference"]) for r in rows if r["the default"].startswith("bounded")]
    assert slower == [("crazyflie", "circle 2 m, 0.25 Hz")]
    assert all(
        r["why refused"].startswith("reference at t = ") for r in rows if r["the default"] == "refused"
    )
    # The refusals the text names, with their bound.
    why = {(r["vehicle"], r["reference"]): r["why refused"] for r in rows if r["the default"] == "refused"}
    yaw_torque = "reference torque about body z with the sliding term's reserve at the reference's attitude"
    for ref in ("circle 1 m, 0.5 Hz", "circle 2 m, 0.5 Hz", "step 1 s"):
        assert yaw_torque in why["hummingbird", ref]
    for ref in ("step 1 s", "step 1.5 s"):
        assert "the motor lag and the sample" in why["crazyflie", ref] and "x⁗" in why["crazyflie", ref]
    assert "ψ̈" in why["crazyflie", "circle 1 m, 0.5 Hz"]
    assert "reference thrust" in why["crazyflie", "circle 2 m, 0.5 Hz"]
    # The numbers the text quotes from the refusals.
    for words, quoted in (
        ("0.194 N m of the 0.269 N m", ("1.9425e-01", "2.6910e-01")),
        ("(0.392 N m)", ("3.9201e-01",)),
        ("= 2.34 rad/s²", ("2.341 rad/s²",)),
        ("amplitude is γ4 = 1.93 rad/s²", ("1.929 rad/s²",)),
        ("546 m/s⁴ on the 1-s step, 72 m/s⁴ on the 1.5-s one", ("546.4 m/s⁴", "72.19 m/s⁴")),
    ):
        assert words in text, words
        assert all(any(q in w for w in why.values()) for q in quoted), quoted


def _sweep_refusals(vehicle: str) -> set[tuple[str, str]]:
    return {
        (r["tau_m [ms]"], r["reference"])
        for r in table(VEHICLES, "vehicles:sweep")
        if r["vehicle"] == vehicle and r["goal (≤ 0.2)"] == "refused"
    }


def test_the_sweeps_refusals_are_the_ones_named():
    """ "the 1-Hz circle at both τ_m …, and the 1-s step at 150 ms"."""
    named = {("20", "circle 0.5 m, 1 Hz"), ("150", "circle 0.5 m, 1 Hz"), ("150", "step 1 s")}
    assert _sweep_refusals("crazyflie") == named
    # "5 of the Hummingbird: the same three, …, the 1-s step at 20 ms … and the 0.5-Hz circle at 150 ms".
    assert _sweep_refusals("hummingbird") == named | {("20", "step 1 s"), ("150", "circle 0.5 m, 0.5 Hz")}


def _convergence(vehicle: str, start: str) -> list[tuple[str, str, str]]:
    """(trajectory, ours' cell, goal) per row."""
    return [
        (r["trajectory"], r["ours: max ‖e‖ [mm], below 5 cm from [s]"], r["goal (ours)"])
        for r in table(VEHICLES, "vehicles:convergence")
        if r["vehicle"] == vehicle and r["start"] == start
    ]


def test_the_convergence_sentences_are_the_table():
    text = " ".join(_read(VEHICLES).split())
    # Crazyflie: "below 5 cm from 1.63–1.68 s on", the 2 m circle at 0.5 Hz refused from both starts.
    assert "below 5 cm from 1.63–1.68 s on" in text
    times = [
        float(c.split(", ")[1]) for _, c, g in _convergence("crazyflie", "0.5 m, 1 m/s off") if g != "refused"
    ]
    assert (min(times), max(times)) == (1.63, 1.68), times
    assert all(g == "refused" for t, _, g in _convergence("crazyflie", "on") if t == "circle 2 m, 0.5 Hz")
    # Hummingbird: none diverges; refused from both starts on the three named 0.5-Hz references.
    assert (
        cell(VEHICLES, "vehicles:summary", {"vehicle": "hummingbird", "group": "convergence"}, "diverged")
        == "0"
    )
    refused = {t for t, _, g in _convergence("hummingbird", "on the reference") if g == "refused"}
    assert refused == {"circle 1 m, 0.5 Hz", "circle 2 m, 0.5 Hz", "ellipse 1 × 0.5 m, 0.5 Hz"}
    assert refused == {t for t, _, g in _convergence("hummingbird", "0.5 m, 1 m/s off") if g == "refused"}
    # Offset: within 1.5 x 0.5 m; below 5 cm only from 2 s or later on 9 of its 10 flights (up to 2.91 s).
    assert "below 5 cm only from 2 s or later on 9 of its 10 flights (up to 2.91 s)" in text
    offset = [(t, c) for t, c, g in _convergence("hummingbird", "0.5 m, 1 m/s off") if g != "refused"]
    assert len(offset) == 10 and all(float(c.split(", ")[0]) <= 750 for _, c in offset)
    late = [
        c.split(", ")[1] for _, c in offset if c.split(", ")[1] == "never" or float(c.split(", ")[1]) >= 2.0
    ]
    assert len(late) == 9 and "never" not in late and max(map(float, late)) == 2.91, late
    # On the reference: past 7.5 cm on exactly the named ones (95.6–155 mm).
    assert (
        "grows past 7.5 cm on the 0.5 m circle at 0.5 Hz, the 2 m circle at 0.25 Hz and the 1 × 0.5 m"
        " figure-eight (95.6–155 mm)"
    ) in text
    on = [(t, c) for t, c, g in _convergence("hummingbird", "on the reference") if g != "refused"]
    past = {t: float(c.split(", ")[0]) for t, c in on if float(c.split(", ")[0]) > 75.0}
    assert set(past) == {"circle 0.5 m, 0.5 Hz", "circle 2 m, 0.25 Hz", "figure-eight 1 × 0.5 m, 0.25 Hz"}, (
        past
    )
    assert (min(past.values()), max(past.values())) == (95.6, 155.0)


@pytest.mark.parametrize("doc, words, marker, row, column, quoted", CLAIMS, ids=[c[1][:50] for c in CLAIMS])
def test_the_documents_words_are_its_tables(doc, words, marker, row, column, quoted):
    assert words in " ".join(_read(doc).split()), words
    # Every number of the quoted cell is in the words (the words may spell "3/5" "3 of 5").
    assert all(n in words for n in re.findall(r"\d+(?:\.\d+)?(?:e[+-]\d+)?", quoted)), (quoted, words)
    assert cell(doc, marker, row, column).startswith(quoted), (cell(doc, marker, row, column), quoted)
