"""Issue 20: vehicles the rule was not tuned on — slow motors, aggressive references, initial
errors — our default against RotorPy's ``SE3Control`` on RotorPy's plants (docs/VEHICLES.md).

``python -m quadflat.studies.vehicles --out docs/vehicles --doc docs/VEHICLES.md`` flies what no
stored file holds yet and rewrites the document's tables and figures from every stored flight;
``--tables-only`` flies nothing. Every flight is appended, as soon as it lands, to
``<out>/flights_<group>.jsonl`` (one JSON object per line) under its **key**: the JSON of its
full options (:class:`Flight`, every field), so a stored flight is found again only by a flight
of identical options, and an interrupted run keeps what it flew (a partial last line is
ignored). Groups (``--groups``, default all):

- ``sweep``: RotorPy's Hummingbird and Crazyflie with ``tau_m`` at the ends of issue 20's range
  (:data:`TAUS`: 20 and 150 ms), against references of growing aggressiveness
  (:data:`SWEEP_REFERENCES`: rest-to-rest steps of 0.5 m in x and z in 2 s and 1 s; circles of
  0.5 m at 0.5 and 1 Hz), ours and SE3Control, the vehicle starting on the reference;
- ``convergence``: both vehicles as shipped, the trajectories of :data:`CONVERGENCE_REFERENCES`
  (circles 0.5-2 m at 0.1-0.5 Hz, ellipses, figure-eights), started on the reference or 0.5 m
  and 1 m/s off it (:data:`OFFSET`), ours and SE3Control;
- ``default``: the default design itself (no option) on both vehicles as shipped, the circles
  and steps of :data:`DEFAULT_REFERENCES`, started on the reference: tracks, or refused before
  flying (:func:`default_verdict`); ours only;
- ``causes``: issue 20's failures, one change each (:func:`cause_flights`).

A stored flight of ours that today's checks before flying decide differently (refused where it
flew, or the reverse: :func:`stale`) is flown again when the study flies.

"Ours" is issue 20's design: the design rule for the vehicle flown (``tau_m`` included) with the
motor-lag compensation (``lag_compensation=True``, :data:`LAG`: an option, off by default since
it missed a goal flight of docs/ROTORPY_DESIGN.md at 500 Hz), built by
``HosmController.for_reference``, which refuses a reference beyond the vehicle's authority
before flying (``quadflat.rotorpy.ReferenceInfeasible``; a refused flight is stored as such and
SE3Control is not flown against it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any, Optional

import numpy as np

from ..rotorpy import HosmController, ReferenceInfeasible
from .rotorpy import fly, replace_block, vehicles, wind

#: The design options of "ours" in the sweep and convergence groups: the rule with issue 20's
#: motor-lag compensation (an option; the default is without it).
LAG = (("lag_compensation", True),)

#: Motor time constants of the sweep [s]: the ends of issue 20's 0.02-0.15 s only (the grid
#: 0.02, 0.05, 0.1, 0.15 with nine references, 144 flights, did not fit the time this study was
#: flown in; the shrunk grid is what the tables show, nothing is interpolated).
TAUS = (0.02, 0.15)

#: Start of a step and the rest after it [s].
STEP_START, STEP_HOLD = 0.5, 2.0
#: The steps' displacement [m] (issue 20: 0.5 m in x and z).
STEP = (0.5, 0.0, 0.5)


@dataclass(frozen=True)
class Reference:
    """A reference by name and numbers (rebuilt in the worker): ``kind`` "step" (``duration``
    [s]), "circle" (``radius`` [m], ``frequency`` [Hz]), "ellipse" (``radius``, ``radius_y``,
    ``frequency``) or "figure8" (RotorPy's ``TwoDLissajous``: x = r sin(w t), y = r_y sin(2 w t),
    w = 2 pi ``frequency``)."""

    kind: str
    duration: float = 0.0
    radius: float = 0.0
    radius_y: float = 0.0
    frequency: float = 0.0
    #: z amplitude [m] of a circle (RotorPy's ThreeDCircularTraj with a z radius: its z jerk has
    #: the wrong sign, docs/VEHICLES.md).
    radius_z: float = 0.0

    def label(self) -> str:
        if self.kind == "step":
            return f"step {self.duration:g} s"
        if self.kind == "circle":
            z = f", z {self.radius_z:g} m" if self.radius_z else ""
            return f"circle {self.radius:g} m{z}, {self.frequency:g} Hz"
        if self.kind == "ellipse":
            return f"ellipse {self.radius:g} × {self.radius_y:g} m, {self.frequency:g} Hz"
        return f"figure-eight {self.radius:g} × {self.radius_y:g} m, {self.frequency:g} Hz"

    def build(self) -> Any:
        if self.kind == "step":
            return SmoothStep(np.zeros(3), np.array(STEP), STEP_START, self.duration)
        if self.kind in ("circle", "ellipse"):
            from rotorpy.trajectories.circular_traj import ThreeDCircularTraj

            ry = self.radius if self.kind == "circle" else self.radius_y
            fz = self.frequency if self.radius_z else 0.0
            return ThreeDCircularTraj(
                center=np.zeros(3),
                radius=np.array([self.radius, ry, self.radius_z]),
                freq=np.array([self.frequency, self.frequency, fz]),
            )
        if self.kind == "figure8":
            from rotorpy.trajectories.lissajous_traj import TwoDLissajous

            w = 2 * math.pi * self.frequency
            return TwoDLissajous(A=self.radius, B=self.radius_y, a=w, b=2 * w, height=0.0)
        raise ValueError(f"unknown reference kind {self.kind!r}")

    def t_final(self) -> float:
        return STEP_START + self.duration + STEP_HOLD if self.kind == "step" else 5.0

    def settle(self) -> float:
        """Start of the RMS window: the whole step (it starts at rest on the reference), else
        2 s (the start on the reference at full speed, as the design study)."""
        return 0.0 if self.kind == "step" else 2.0


class SmoothStep:
    """A rest-to-rest move from ``start`` to ``target`` [m] along the degree-9 polynomial with
    zero velocity, acceleration, jerk and snap at both ends (quadsim's ``smooth_step``
    reference: ``D (126 s⁵ − 420 s⁶ + 540 s⁷ − 315 s⁸ + 70 s⁹)``), from ``t0`` over
    ``duration`` [s]; yaw 0. RotorPy's trajectory interface (``update(t)``)."""

    COEFFICIENTS = np.array([0, 0, 0, 0, 0, 126, -420, 540, -315, 70], float)

    def __init__(self, start: np.ndarray, target: np.ndarray, t0: float, duration: float):
        self.start, self.delta = np.asarray(start, float), np.asarray(target, float) - start
        self.t0, self.duration = t0, duration

    def update(self, t: float) -> dict[str, Any]:
        from numpy.polynomial import polynomial

        s = min(max((t - self.t0) / self.duration, 0.0), 1.0)
        moving = self.t0 < t < self.t0 + self.duration
        out: dict[str, Any] = {}
        for order, key in enumerate(("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot")):
            c = polynomial.polyder(self.COEFFICIENTS, order) if order else self.COEFFICIENTS
            value = polynomial.polyval(s, c) / self.duration**order if (order == 0 or moving) else 0.0
            out[key] = (self.start if order == 0 else 0.0) + self.delta * value
        out.update(yaw=0.0, yaw_dot=0.0, yaw_ddot=0.0)
        return out


#: The sweep's references, least aggressive first within each kind: steps of 2 s and of the
#: goal's 1 s, circles of 0.5 m at 0.5 and 1 Hz (shrunk from steps of 3-0.5 s and circles of
#: 0.25-1 Hz for the same reason as :data:`TAUS`).
SWEEP_REFERENCES = tuple(Reference("step", duration=d) for d in (2.0, 1.0)) + tuple(
    Reference("circle", radius=0.5, frequency=f) for f in (0.5, 1.0)
)

#: The convergence table's trajectories.
CONVERGENCE_REFERENCES = tuple(
    Reference("circle", radius=r, frequency=f) for r in (0.5, 1.0, 2.0) for f in (0.1, 0.25, 0.5)
) + (
    Reference("ellipse", radius=2.0, radius_y=1.0, frequency=0.25),
    Reference("ellipse", radius=1.0, radius_y=0.5, frequency=0.5),
    Reference("figure8", radius=1.0, radius_y=1.0, frequency=1 / (2 * math.pi)),
    Reference("figure8", radius=1.0, radius_y=0.5, frequency=0.25),
)

#: The convergence table's offset start: position and velocity offsets from the reference's
#: start state (0.5 m and 1 m/s, in fixed oblique directions).
OFFSET = (
    tuple((0.5 / math.sqrt(3)) * np.array([1.0, 1.0, 1.0])),
    tuple((1.0 / math.sqrt(2)) * np.array([1.0, -1.0, 0.0])),
)

#: The convergence goal (issue 20): the error below this within :data:`CONVERGED_WITHIN`, and
#: never past :data:`GROWTH` times the start's size (for a start on the reference, the size is
#: taken as :data:`CONVERGED`, so the bound is 7.5 cm; for the offset start 0.5 m, the size of the
#: position offset, the velocity offset counted in it).
CONVERGED, CONVERGED_WITHIN, GROWTH = 0.05, 2.0, 1.5


@dataclass(frozen=True)
class Flight:
    """One flight, every option that determines it (its key)."""

    group: str
    vehicle: str
    controller: str  # "ours" (the default rule for the vehicle flown) or "SE3"
    reference: Reference
    tau_m: Optional[float] = None  # the vehicle's motor time constant [s]; None: as shipped
    start: str = "on"  # "on" the reference or "offset" (OFFSET)
    #: Cause isolation only: the design options of ours (sorted items; none: the default) and
    #: the plant's own tau_m [s] (the controller designed for the vehicle as shipped).
    options: tuple = ()
    plant_tau_m: Optional[float] = None
    rotor_speed_feedback: bool = False
    #: False: ours built by ``HosmController(quad_params, **options)``, the reference neither
    #: checked nor its snap bound adapted (cause isolation only).
    for_reference: bool = True
    #: False: built by ``for_reference`` (the snap bound adapted) but not refused, to fly a
    #: reference the checks refuse and see why (cause isolation only).
    check: bool = True
    label: str = ""

    def key(self) -> str:
        """Every option that determines the flight (not its label)."""
        options = asdict(self)
        options.pop("label")
        return json.dumps(options, sort_keys=True)


def quad_params(flight: Flight) -> dict[str, Any]:
    params = dict(vehicles()[flight.vehicle])
    if flight.tau_m is not None:
        params["tau_m"] = flight.tau_m
    return params


def execute(flight: Flight) -> dict[str, Any]:
    """Flies ``flight`` (a refused one is a result too) and returns its record."""
    params = quad_params(flight)
    plant = dict(params) if flight.plant_tau_m is None else dict(params, tau_m=flight.plant_tau_m)
    ref = flight.reference
    t_final = ref.t_final()
    record: dict[str, Any] = {"key": flight.key(), "flight": asdict(flight)}
    if flight.controller == "SE3":
        from rotorpy.controllers.quadrotor_control import SE3Control

        controller: Any = SE3Control(params)
    else:
        try:
            if flight.for_reference:
                controller = HosmController.for_reference(
                    params,
                    ref.build(),
                    t_final,
                    rotor_speed_feedback=flight.rotor_speed_feedback,
                    check=flight.check,
                    **dict(flight.options),
                )
            else:
                controller = HosmController(
                    params, rotor_speed_feedback=flight.rotor_speed_feedback, **dict(flight.options)
                )
        except ReferenceInfeasible as e:
            return {**record, "refused": str(e)}
        record["motor_lag"] = controller.motor_lag
    offset, velocity = (None, None) if flight.start == "on" else (np.array(OFFSET[0]), np.array(OFFSET[1]))
    f = fly(
        plant,
        controller,
        ref.build(),
        wind("none"),
        t_final,
        start_offset=offset,
        start_velocity_offset=velocity,
    )
    e = np.linalg.norm(f.position - f.reference, axis=1)
    window = f.t >= ref.settle()
    record.update(
        diverged_at=f.diverged_at,
        cause=f.cause,
        wall_time=f.wall_time,
        at_limit=getattr(controller, "saturated_samples", None),
        samples=len(f.t),
    )
    if f.diverged_at is None:
        above = np.nonzero(e >= CONVERGED)[0]
        if not len(above):
            since: Optional[float] = 0.0
        elif above[-1] + 1 < len(f.t):
            since = float(f.t[above[-1] + 1])
        else:
            since = None
        record.update(
            rms_norm=float(np.sqrt((e[window] ** 2).mean())),
            max_norm=float(e.max()),
            initial_error=float(e[0]),
            # The first time from which the error stays below CONVERGED (None: it does not).
            converged_at=since,
        )
        step = 10
        record["trace"] = {"t": f.t[::step].round(4).tolist(), "error": e[::step].tolist()}
    return record


def sweep_flights() -> list[Flight]:
    return [
        Flight("sweep", v, c, ref, tau_m=tau, options=LAG if c == "ours" else ())
        for v in vehicles()
        for tau in TAUS
        for ref in SWEEP_REFERENCES
        for c in ("ours", "SE3")
    ]


def convergence_flights() -> list[Flight]:
    return [
        Flight("convergence", v, c, ref, start=start, options=LAG if c == "ours" else ())
        for v in vehicles()
        for ref in CONVERGENCE_REFERENCES
        for start in ("on", "offset")
        for c in ("ours", "SE3")
    ]


def cause_flights() -> list[Flight]:
    """Issue 20's failures, each cause isolated by one change (docs/VEHICLES.md, "Causes")."""
    step = Reference("step", duration=1.0)
    study_circle = Reference("circle", radius=2.0, frequency=0.2)
    off = (("lag_compensation", False),)
    rows = []
    for v, ref, tau in (
        ("crazyflie", step, None),
        ("crazyflie", study_circle, 0.12),
        ("crazyflie", Reference("circle", radius=1.0, frequency=0.4), None),
        ("crazyflie", Reference("circle", radius=1.0, frequency=0.25), None),
    ):
        c = dict(group="causes", vehicle=v, reference=ref, tau_m=tau)
        rows += [
            Flight(controller="SE3", label="SE3Control", **c),
            Flight(controller="ours", options=LAG, label="with the lag compensation", **c),
            Flight(controller="ours", options=off, label="without the lag compensation (the default)", **c),
        ]
    # The rows below fly references the checks refuse (check=False), to show why they must.
    c = dict(group="causes", vehicle="crazyflie", reference=step, controller="ours", check=False)
    rows += [
        Flight(options=off, label="without the lag compensation, not refused", **c),
        Flight(options=off, plant_tau_m=1e-3, label="without the compensation, plant motors 1 ms", **c),
        Flight(
            options=off,
            plant_tau_m=1e-3,
            for_reference=False,
            label="without the compensation, plant motors 1 ms, snap_bound 20 (not adapted)",
            **dict(c, check=True),
        ),
        Flight(
            options=off + (("snap_bound", 400.0),),
            plant_tau_m=1e-3,
            label="without the compensation, plant motors 1 ms, snap_bound 400",
            **c,
        ),
        Flight(options=off + (("snap_bound", 400.0),), label="without the compensation, snap_bound 400", **c),
        Flight(
            options=LAG,
            rotor_speed_feedback=True,
            label="with the lag compensation, measured rotor speeds",
            **dict(c, check=True),
        ),
        Flight(
            options=(("derivative_source", "model"), ("lag_compensation", True), ("model", "rotor_drag")),
            label="model-based sliding variables (rotor-drag model)",
            **dict(c, check=True),
        ),
        Flight(
            options=off + (("derivative_source", "model"), ("model", "rotor_drag")),
            label="model-based sliding variables (rotor-drag model), without the compensation",
            **c,
        ),
        Flight(
            group="causes",
            vehicle="crazyflie",
            reference=Reference("circle", radius=1.0, radius_z=1.0, frequency=0.25),
            controller="ours",
            options=LAG,
            label="RotorPy's circle with a 1 m z radius",
        ),
    ]
    c = dict(group="causes", vehicle="hummingbird", reference=step)
    rows += [
        Flight(controller="SE3", label="SE3Control", **c),
        Flight(controller="ours", options=LAG, label="the rule (5 ms: nothing to compensate)", **c),
        Flight(
            controller="ours",
            options=LAG,
            check=False,
            label="the rule (5 ms: nothing to compensate), not refused",
            **c,
        ),
        Flight(
            controller="ours",
            options=LAG + (("snap_bound", 106.0),),
            check=False,
            label="snap_bound raised so that L covers |x*⁗| + A (1.1 × 311 m/s⁴ + 236)",
            **c,
        ),
        Flight(
            controller="ours",
            options=LAG,
            plant_tau_m=5e-4,
            check=False,
            label="the rule, plant motors 0.5 ms",
            **c,
        ),
        Flight(
            controller="SE3",
            reference=Reference("step", duration=1.5),
            label="SE3Control",
            group="causes",
            vehicle="hummingbird",
        ),
        Flight(
            controller="ours",
            options=LAG,
            reference=Reference("step", duration=1.5),
            label="the rule (5 ms: nothing to compensate)",
            group="causes",
            vehicle="hummingbird",
        ),
    ]
    # The Hummingbird's 2 m circle at 0.5 Hz: within its thrust and tilt (2.25 g, 63.6°), not
    # within the yaw torque the sliding term needs at that tilt.
    c = dict(group="causes", vehicle="hummingbird", reference=Reference("circle", radius=2.0, frequency=0.5))
    rows += [
        Flight(controller="SE3", label="SE3Control", **c),
        Flight(controller="ours", label="the default", **c),
        Flight(controller="ours", check=False, label="the default, not refused", **c),
    ]
    return rows


#: The default's grid (issue 20's first goal sentence): both vehicles as shipped, circles of
#: 0.5-2 m at 0.1-0.5 Hz and the rest-to-rest steps of 1-3 s, the default design
#: (``HosmController.for_reference(quad_params, trajectory, t_final)``, no option), started on
#: the reference.
DEFAULT_REFERENCES = tuple(
    Reference("circle", radius=r, frequency=f) for r in (0.5, 1.0, 2.0) for f in (0.1, 0.25, 0.5)
) + tuple(Reference("step", duration=d) for d in (1.0, 1.5, 2.0, 3.0))


def default_flights() -> list[Flight]:
    return [Flight("default", v, "ours", ref) for v in vehicles() for ref in DEFAULT_REFERENCES]


GROUPS = {
    "causes": cause_flights,
    "sweep": sweep_flights,
    "convergence": convergence_flights,
    "default": default_flights,
}


def flight_of(record: dict[str, Any]) -> Flight:
    """The :class:`Flight` a stored record was flown with (its options; a field added since takes
    its default, which is what the flight was)."""
    options = dict(record["flight"])
    options["reference"] = Reference(**options["reference"])
    options["options"] = tuple(tuple(item) for item in options.get("options", ()))
    return Flight(**options)


def stored(out: str) -> dict[str, dict[str, Any]]:
    """Every stored flight of ``out`` by the key of its options (:func:`flight_of`; a later line
    replaces an earlier one; a line that does not parse, e.g. the partial last line of an
    interrupted run, is skipped)."""
    flights: dict[str, dict[str, Any]] = {}
    if not os.path.isdir(out):
        return flights
    for name in sorted(os.listdir(out)):
        if name.startswith("flights_") and name.endswith(".jsonl"):
            with open(os.path.join(out, name)) as f:
                for line in f:
                    try:
                        record = json.loads(line)
                    except json.JSONDecodeError:
                        continue
                    flights[flight_of(record).key()] = record
    return flights


def _order(flights: list[Flight]) -> list[Flight]:
    """Ours before SE3Control (SE3Control is skipped against a refused flight of ours)."""
    return sorted(flights, key=lambda f: f.controller != "ours")


def refusal(flight: Flight) -> Optional[str]:
    """What today's checks say of a flight of ours before flying: the refusal, or None."""
    if flight.controller != "ours" or not (flight.for_reference and flight.check):
        return None
    ref = flight.reference
    try:
        HosmController.for_reference(
            quad_params(flight),
            ref.build(),
            ref.t_final(),
            rotor_speed_feedback=flight.rotor_speed_feedback,
            **dict(flight.options),
        )
    except ReferenceInfeasible as e:
        return str(e)
    return None


def stale(done: dict[str, dict[str, Any]], flights: list[Flight]) -> list[Flight]:
    """The stored flights of ours that today's checks decide differently (refused where the
    stored record flew, or flown where it was refused): flown again, the new record replacing
    the old (:func:`stored`)."""
    out = []
    for f in flights:
        record = done.get(f.key())
        if record is not None and f.controller == "ours":
            if (refusal(f) is None) != (record.get("refused") is None):
                out.append(f)
    return out


def fly_missing(out: str, groups: list[str], jobs: int) -> None:
    done = stored(out)
    wanted = [f for g in groups for f in _order(GROUPS[g]())]
    again = {f.key() for f in stale(done, wanted)}
    for key in again:
        print(f"  checks changed, flown again: {key}", flush=True)
        done.pop(key)
    todo = [f for f in wanted if f.key() not in done]

    def against(record: dict[str, Any]) -> str:
        """The key of SE3Control's flight against a flight of ours (its table pair, :func:`_pair`;
        none for a cause row, whose SE3Control row is its own)."""
        f = flight_of(record)
        if f.group == "causes":
            return ""
        return Flight(f.group, f.vehicle, "SE3", f.reference, f.tau_m, f.start).key()

    refused = {against(r) for r in done.values() if r.get("refused")}
    ours = [f for f in todo if f.controller == "ours"]
    theirs = [f for f in todo if f.controller == "SE3"]
    os.makedirs(out, exist_ok=True)
    started = time.time()
    count = 0

    def store(record: dict[str, Any]) -> None:
        nonlocal count
        count += 1
        path = os.path.join(out, f"flights_{record['flight']['group']}.jsonl")
        with open(path, "a") as f:
            f.write(json.dumps(record, default=float) + "\n")
        if record.get("refused"):
            refused.add(against(record))
        print(f"  {count}/{len(todo)} {time.time() - started:.0f} s: {record['key']}", flush=True)

    with ProcessPoolExecutor(max_workers=max(jobs, 1)) as pool:
        for record in pool.map(execute, ours):
            store(record)
        for record in pool.map(execute, [f for f in theirs if f.key() not in refused]):
            store(record)


# ----------------------------------------------------------------------------------------------
# Tables and figures.
# ----------------------------------------------------------------------------------------------


def _pair(flights: dict[str, dict[str, Any]], flight: Flight) -> tuple[Optional[dict], Optional[dict]]:
    se3 = Flight(flight.group, flight.vehicle, "SE3", flight.reference, flight.tau_m, flight.start)
    return flights.get(flight.key()), flights.get(se3.key())


def _not_flying(record: Optional[dict]) -> Optional[str]:
    """The cell of a flight that has no error to show (not flown, refused, diverged), else None."""
    if record is None:
        return "not flown"
    if record.get("refused"):
        return "refused"
    if record.get("diverged_at") is not None:
        return f"diverged {record['diverged_at']:.2f} s"
    return None


def _ours(record: Optional[dict]) -> str:
    return _not_flying(record) or f"{1000 * record['rms_norm']:.3g}"


def ratio(ours: Optional[dict], se3: Optional[dict]) -> Optional[float]:
    """Ours' RMS ‖e‖ over SE3Control's (inf if ours diverged), or None (not comparable)."""
    if ours is None or se3 is None or ours.get("refused") or se3.get("rms_norm") is None:
        return None
    if ours.get("diverged_at") is not None:
        return math.inf
    return ours["rms_norm"] / se3["rms_norm"]


def sweep_table(flights: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| vehicle | tau_m [ms] | reference | ours RMS ‖e‖ [mm] | SE3 RMS ‖e‖ [mm] | ratio | ours max ‖e‖ [mm] | goal (≤ 0.2) |",  # noqa: E501
        "|---|---|---|---|---|---|---|---|",
    ]
    for f in sweep_flights():
        if f.controller != "ours":
            continue
        ours, se3 = _pair(flights, f)
        q = ratio(ours, se3)
        theirs = "–" if se3 is None or se3.get("rms_norm") is None else f"{1000 * se3['rms_norm']:.3g}"
        if se3 is not None and se3.get("diverged_at") is not None:
            theirs = f"diverged {se3['diverged_at']:.2f} s"
        worst = "–" if ours is None or ours.get("max_norm") is None else f"{1000 * ours['max_norm']:.3g}"
        verdict = (
            "refused"
            if ours and ours.get("refused")
            else ("–" if q is None else ("met" if q <= 0.2 else "missed"))
        )
        lines.append(
            f"| {f.vehicle} | {1000 * f.tau_m:g} | {f.reference.label()} | {_ours(ours)} | {theirs} "
            f"| {'–' if q is None else f'{q:.3g}'} | {worst} | {verdict} |"
        )
    return "\n".join(lines)


def converged(record: Optional[dict], start: str) -> Optional[bool]:
    """The convergence goal (module doc) of one flight, or None when not flown or refused."""
    if record is None or record.get("refused"):
        return None
    if record.get("diverged_at") is not None:
        return False
    size = max(record["initial_error"], CONVERGED) if start == "offset" else CONVERGED
    within = record["converged_at"] is not None and record["converged_at"] <= CONVERGED_WITHIN
    return within and record["max_norm"] <= GROWTH * size


def convergence_table(flights: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| vehicle | trajectory | start | ours: max ‖e‖ [mm], below 5 cm from [s] | SE3: max ‖e‖ [mm], below 5 cm from [s] | ours RMS t ≥ 2 s / SE3's | goal (ours) |",  # noqa: E501
        "|---|---|---|---|---|---|---|",
    ]

    def cell(r: Optional[dict]) -> str:
        status = _not_flying(r)
        if status is not None:
            return status
        at = "never" if r["converged_at"] is None else f"{r['converged_at']:.2f}"
        return f"{1000 * r['max_norm']:.3g}, {at}"

    for f in convergence_flights():
        if f.controller != "ours":
            continue
        ours, se3 = _pair(flights, f)
        q = ratio(ours, se3)
        verdict = converged(ours, f.start)
        lines.append(
            f"| {f.vehicle} | {f.reference.label()} | {'on the reference' if f.start == 'on' else '0.5 m, 1 m/s off'} "  # noqa: E501
            f"| {cell(ours)} | {cell(se3)} | {'–' if q is None else f'{q:.3g}'} "
            f"| {'refused' if ours and ours.get('refused') else {True: 'met', False: 'missed', None: '–'}[verdict]} |"  # noqa: E501
        )
    return "\n".join(lines)


def causes_table(flights: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| vehicle | reference | tau_m [ms] | run | RMS ‖e‖ [mm] | max ‖e‖ [mm] | rotor speed at a limit | diverged |",  # noqa: E501
        "|---|---|---|---|---|---|---|---|",
    ]
    for f in cause_flights():
        r = flights.get(f.key())
        tau = 1000 * (f.tau_m if f.tau_m is not None else vehicles()[f.vehicle]["tau_m"])
        head = f"| {f.vehicle} | {f.reference.label()} | {tau:g} | {f.label} |"
        if r is None:
            lines.append(head + " not flown | | | |")
        elif r.get("refused"):
            lines.append(head + f" refused: {r['refused']} | – | – | – |")
        elif r.get("diverged_at") is not None:
            lines.append(head + f" – | – | – | {r['diverged_at']:.2f} s ({r['cause']}) |")
        else:
            limit = "–" if r.get("at_limit") is None else f"{100 * r['at_limit'] / r['samples']:.1f} %"
            lines.append(head + f" {1000 * r['rms_norm']:.3g} | {1000 * r['max_norm']:.3g} | {limit} | no |")
    return "\n".join(lines)


def summary_table(flights: dict[str, dict[str, Any]]) -> str:
    """Per vehicle and group: flights of ours, refused, diverged, goal met."""
    lines = [
        "| vehicle | group | ours flown | refused | diverged | goal met | worst ratio to SE3 |",
        "|---|---|---|---|---|---|---|",
    ]
    for v in vehicles():
        for group, make in (("sweep", sweep_flights), ("convergence", convergence_flights)):
            mine = [f for f in make() if f.controller == "ours" and f.vehicle == v]
            records = [_pair(flights, f) for f in mine]
            flown = [(f, o, s) for f, (o, s) in zip(mine, records) if o is not None and not o.get("refused")]
            refused = sum(1 for o, _ in records if o is not None and o.get("refused"))
            diverged = sum(1 for _, o, _ in flown if o.get("diverged_at") is not None)
            if group == "sweep":
                ratios = [ratio(o, s) for _, o, s in flown]
                met = sum(1 for q in ratios if q is not None and q <= 0.2)
            else:
                ratios = [ratio(o, s) for _, o, s in flown]
                met = sum(1 for f, o, _ in flown if converged(o, f.start))
            known = [q for q in ratios if q is not None]
            worst = f"{max(known):.3g}" if known else "–"
            lines.append(
                f"| {v} | {group} | {len(flown)} | {refused} | {diverged} | {met}/{len(flown)} | {worst} |"
            )
    return "\n".join(lines)


def figure(flights: dict[str, dict[str, Any]], path: str) -> None:
    """Where ours tracks better than SE3Control: log10(ratio) per vehicle over motor lag ×
    reference; refused (R), diverged (X), not flown (blank)."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "quadflat"
    import matplotlib.pyplot as plt

    names = list(vehicles())
    fig, axes = plt.subplots(1, len(names), figsize=(13, 4.2), squeeze=False)
    image = None
    for ax, v in zip(axes[0], names):
        grid = np.full((len(TAUS), len(SWEEP_REFERENCES)), np.nan)
        for i, tau in enumerate(TAUS):
            for j, ref in enumerate(SWEEP_REFERENCES):
                ours, se3 = _pair(flights, Flight("sweep", v, "ours", ref, tau_m=tau, options=LAG))
                q = ratio(ours, se3)
                mark = None
                if ours is not None and ours.get("refused"):
                    mark = "R"
                elif q is not None and math.isinf(q):
                    mark = "X"
                elif q is not None:
                    grid[i, j] = math.log10(q)
                if mark:
                    ax.text(j, i, mark, ha="center", va="center", fontsize=11, weight="bold")
                elif q is not None:
                    ax.text(j, i, f"{q:.2g}", ha="center", va="center", fontsize=7)
        image = ax.imshow(grid, cmap="RdYlGn_r", vmin=-2, vmax=1, aspect="auto", origin="lower")
        ax.set_xticks(range(len(SWEEP_REFERENCES)))
        ax.set_xticklabels([r.label() for r in SWEEP_REFERENCES], rotation=45, ha="right", fontsize=7)
        ax.set_yticks(range(len(TAUS)))
        ax.set_yticklabels([f"{1000 * t:g} ms" for t in TAUS])
        ax.set_title(f"{v}: ours / SE3Control RMS ‖e‖ (R refused, X diverged)", fontsize=9)
        ax.set_ylabel("motor time constant tau_m")
    if image is not None:
        fig.colorbar(image, ax=list(axes[0]), label="log10(ours / SE3Control)", shrink=0.8)
    for ext in ("png", "svg"):
        fig.savefig(
            f"{path}.{ext}",
            dpi=100,
            bbox_inches="tight",
            metadata={"Software": None} if ext == "png" else {"Date": None},
        )
    plt.close(fig)


def default_verdict(record: Optional[dict]) -> str:
    """The first goal sentence on one flight of the default's grid: "refused" (before flying),
    "diverged", "tracks" (the error below :data:`CONVERGED` from :data:`CONVERGED_WITHIN` s at
    the latest to the end), "bounded, not within 5 cm in 2 s", or "not flown"."""
    if record is None:
        return "not flown"
    if record.get("refused"):
        return "refused"
    if record.get("diverged_at") is not None:
        return "diverged"
    since = record["converged_at"]
    return "tracks" if since is not None and since <= CONVERGED_WITHIN else "bounded, not within 5 cm in 2 s"


def default_table(flights: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| vehicle | reference | the default | max ‖e‖ [mm] | below 5 cm from [s] | why refused |",
        "|---|---|---|---|---|---|",
    ]
    for f in default_flights():
        r = flights.get(f.key())
        verdict = default_verdict(r)
        worst = since = why = "–"
        if r is not None and r.get("refused"):
            why = r["refused"]
        elif r is not None and r.get("diverged_at") is not None:
            since = f"diverged {r['diverged_at']:.2f} s"
        elif r is not None:
            worst = f"{1000 * r['max_norm']:.3g}"
            since = "never" if r["converged_at"] is None else f"{r['converged_at']:.2f}"
        lines.append(f"| {f.vehicle} | {f.reference.label()} | {verdict} | {worst} | {since} | {why} |")
    return "\n".join(lines)


def write_tables(out: str, doc: str) -> None:
    flights = stored(out)
    figure(flights, os.path.join(out, "sweep"))
    with open(doc) as f:
        text = f.read()
    text = replace_block(text, "vehicles:causes", causes_table(flights))
    text = replace_block(text, "vehicles:summary", summary_table(flights))
    text = replace_block(text, "vehicles:sweep", sweep_table(flights))
    text = replace_block(text, "vehicles:convergence", convergence_table(flights))
    text = replace_block(text, "vehicles:default", default_table(flights))
    with open(doc, "w") as f:
        f.write(text)


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m quadflat.studies.vehicles", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", default="docs/vehicles")
    parser.add_argument(
        "--doc", default="docs/VEHICLES.md", help="document whose marked tables are rewritten ('' to skip)"
    )
    parser.add_argument("--groups", default=",".join(GROUPS))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--tables-only", action="store_true", help="fly nothing: tables and figure from the stored flights"
    )
    args = parser.parse_args(argv)
    groups = args.groups.split(",")
    unknown = set(groups) - set(GROUPS)
    if unknown:
        parser.error(f"unknown group(s) {sorted(unknown)}; expected some of {list(GROUPS)}")
    if not args.tables_only:
        fly_missing(args.out, groups, args.jobs)
    if args.doc:
        write_tables(args.out, args.doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
