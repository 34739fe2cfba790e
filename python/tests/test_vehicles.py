"""Issue 20: the actuator stage of quadflat.rotorpy (rotor speeds within the limits through the
thrust curve, the motor-lag compensation, saturation reported), the reference checks before
flying, and the aggressive step that diverged."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
from rotorpy.vehicles.multirotor import Multirotor

import quadflat
from quadflat.rotorpy import (
    HosmController,
    ReferenceInfeasible,
    RotorGeometry,
    check_reference,
    sample_reference,
    vehicle_from_rotorpy,
)
from quadflat.studies.rotorpy import fly, initial_state, wind
from quadflat.studies.vehicles import Reference, SmoothStep


def test_speed_commands_invert_rotorpys_thrust_curve_within_its_limits():
    v = vehicle_from_rotorpy(crazyflie)
    g = RotorGeometry(crazyflie)
    inside = np.array([0.0, 0.05, 0.0736, 0.14375])
    speeds, saturated = v.rotor_speed_commands(inside.tolist())
    # RotorPy's own sqrt(F / k_eta), bit for bit.
    assert np.array_equal(speeds, np.sqrt(inside / crazyflie["k_eta"]))
    assert saturated == [False] * 4
    speeds, saturated = v.rotor_speed_commands([-0.01, 0.2, 0.07, 0.0])
    assert speeds.tolist()[:2] == [crazyflie["rotor_speed_min"], crazyflie["rotor_speed_max"]]
    assert saturated == [True, True, False, False]
    # RotorPy clips the same way (its signed root, then the limits).
    rotorpy = np.clip(g.motor_speeds(np.array([-0.01, 0.2, 0.07, 0.0])), g.speed_min, g.speed_max)
    assert np.array_equal(speeds, rotorpy)
    np.testing.assert_allclose(v.rotor_thrusts_at(speeds.tolist())[2:], [0.07, 0.0], rtol=1e-15)


def test_lag_compensator_makes_a_first_order_motor_respond_with_tau_c():
    tau, tau_c, ts = 0.072, 0.02, 1e-3
    c = quadflat.LagCompensator(tau, tau_c, ts, [0.0] * 4)
    y = np.zeros(4)
    for k in range(1, 61):
        command, saturated = c.command([1.0] * 4, [-10.0] * 4, [10.0] * 4)
        assert saturated == [False] * 4
        # The motor itself over the sample, exactly: y -> c + (y - c) exp(-Ts / tau).
        y = command + (y - command) * math.exp(-ts / tau)
        assert y[0] == pytest.approx(1 - math.exp(-k * ts / tau_c), abs=1e-12)
    with pytest.raises(ValueError, match="compensated_time_constant"):
        quadflat.LagCompensator(0.05, 0.06, ts, [0.0] * 4)
    with pytest.raises(ValueError, match="4 values"):
        c.command([1.0] * 3, [0.0] * 4, [1.0] * 4)


def test_slow_motors_get_the_compensation_and_drive_rotor_speeds():
    slow = HosmController(crazyflie, lag_compensation=True)
    assert slow.motor_lag is not None and slow.motor_lag[0] == crazyflie["tau_m"]
    assert slow.control_abstraction == "cmd_motor_speeds"
    assert slow.config["motor_lag"] == list(slow.motor_lag)
    fast = HosmController(hummingbird)
    assert fast.motor_lag is None and fast.control_abstraction == "cmd_ctbm"
    # Without the compensation (the default) the Crazyflie is the previous rule, bit for bit.
    off = HosmController(crazyflie)
    assert off.motor_lag is None and "motor_lag" not in off.config
    assert off.config == HosmController(crazyflie, lag_compensation=False).config
    # The output: speeds within the limits, their thrusts, and the wrench of those thrusts, which
    # a cmd_ctbm Multirotor turns back into the same speeds.
    flat = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0]), freq=np.array([0.3, 0.3, 0.0])).update(0.0)
    state = initial_state(crazyflie, flat)
    out = slow.update(0.0, state, flat)
    speeds = np.asarray(out["cmd_motor_speeds"])
    assert np.all((speeds >= crazyflie["rotor_speed_min"]) & (speeds <= crazyflie["rotor_speed_max"]))
    assert len(out["rotor_saturated"]) == 4
    vehicle = Multirotor(crazyflie, initial_state=state, control_abstraction="cmd_ctbm")
    np.testing.assert_allclose(vehicle.get_cmd_motor_speeds(state, out), speeds, rtol=1e-12)
    np.testing.assert_allclose(out["cmd_motor_thrusts"], crazyflie["k_eta"] * speeds**2, rtol=1e-15)


def test_the_reference_is_checked_before_flying():
    controller = HosmController(crazyflie)
    # RotorPy's circle with a z radius reports z''' with the wrong sign.
    bad_jerk = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 1.0]), freq=np.array([0.25] * 3))
    with pytest.raises(ReferenceInfeasible, match="not a derivative chain.*z''"):
        check_reference(crazyflie, bad_jerk, 2.0, controller)
    # 0.5 m at 1 Hz: 19.7 m/s^2, more thrust than four rotors give.
    fast = ThreeDCircularTraj(radius=np.array([0.5, 0.5, 0.0]), freq=np.array([1.0, 1.0, 0.0]))
    with pytest.raises(ReferenceInfeasible, match="reference thrust .* outside the rotors' range"):
        HosmController.for_reference(crazyflie, fast, 2.0)
    # The 0.5-s step: its x⁽⁵⁾ is 2⁵ times the 1-s step's (below), refused by the lag bound at its
    # first sample, with the compensation too; sample by sample it also asks more pitch torque
    # than the rotors have at its thrust.
    short = Reference("step", duration=0.5)
    for compensation in (False, True):
        with pytest.raises(ReferenceInfeasible, match=r"t = 0\.5010 s: .*\|x\*⁽⁵⁾\|"):
            HosmController.for_reference(crazyflie, short.build(), 3.0, lag_compensation=compensation)
    unchecked = HosmController.for_reference(crazyflie, short.build(), 3.0, check=False)
    with pytest.raises(quadflat.ControlError, match="torque about body y"):
        for jet in sample_reference(short.build(), 3.0, unchecked.sample_time):
            unchecked.controller.check_reference(jet)
    # The 1-s step is within the vehicle's authority; without the compensation the design's A is
    # small, so for_reference raises snap_bound until 2A + snap_bound covers 1.1 x its 311 m/s^4
    # (unchecked), and refuses it: the 72 ms lag leaves more of its snap than A.
    step = Reference("step", duration=1.0)
    uncompensated = HosmController.for_reference(crazyflie, step.build(), 3.0, check=False)
    assert uncompensated.config["reference_bounds"]["snap"] == pytest.approx(1.1 * 311.27, rel=1e-3)
    with pytest.raises(ReferenceInfeasible, match=r"\|x\*⁽⁵⁾\| = .* exceeds the sliding term's amplitude"):
        HosmController.for_reference(crazyflie, step.build(), 3.0)
    compensated = HosmController.for_reference(crazyflie, step.build(), 3.0, lag_compensation=True)
    assert compensated.config == HosmController(crazyflie, lag_compensation=True).config


def test_the_lag_residual_is_the_delayed_snap():
    """Check 4 (Rust's ``quad_controller::feasibility``, through the extension): (tau_m + Ts)
    |x*⁽⁵⁾| against A. The degree-9 step's x⁽⁵⁾ is largest at its start, D p⁽⁵⁾(0) / T⁵ = 0.5 ·
    126 · 120 = 7560 m/s⁵ (T = 1 s); over the first 1-ms sample its mean is D (p⁽⁵⁾(0) +
    p⁽⁶⁾(0) Ts / 2) = 0.5 (15120 − 302400 · 5e-4) = 7484.4 m/s⁵, the first sample refused (at
    0.501 s), against A = lag_accuracy / tau_m⁴ (the rule's lag bound)."""
    controller = HosmController(crazyflie)
    jets = sample_reference(Reference("step", duration=1.0).build(), 3.0, 1e-3)
    t, reason = controller.controller.check_sampled_reference(jets)
    assert t == pytest.approx(0.501, abs=1e-12)
    residual, amplitude = (float(v) for v in re.findall(r"= ([0-9.]+) m/s⁴", reason))
    assert "|x*⁽⁵⁾|" in reason
    assert residual == pytest.approx((0.072 + 1e-3) * 7484.4, rel=1e-4)
    assert amplitude == pytest.approx(1.5e-3 / 0.072**4, rel=1e-4)
    # The same jets sample by sample: no rate, no lag bound.
    for jet in jets[495:510]:
        controller.controller.check_reference(jet)


def test_the_yaw_residual_inverts_eq_4s_euler_rates():
    """ψ̇ = (cθ ω3 − sθ ω1) / cφ solves ω = M Φ̇ (EQUATIONS.md, ZXY) for ψ̇."""
    rng = np.random.default_rng(20)
    for phi, theta, *w in rng.uniform(-1.2, 1.2, size=(20, 5)):
        c, s = math.cos, math.sin
        m = np.array([[c(theta), 0, -c(phi) * s(theta)], [0, 1, s(phi)], [s(theta), 0, c(phi) * c(theta)]])
        w = np.array(w)
        psi_dot = np.linalg.solve(m, w)[2]
        assert (c(theta) * w[2] - s(theta) * w[0]) / c(phi) == pytest.approx(psi_dot, rel=1e-12, abs=1e-12)


def test_the_hummingbirds_fast_circle_is_refused_and_diverges_when_flown():
    """A 2 m circle at 0.5 Hz: 2π² = 19.7 m/s², thrust 2.25 g of the four rotors' 10.2 g, tilt
    63.6° (the guard: 85°): within thrust and tilt. But at that tilt a roll acceleration needs
    tan 63.6° = 2 times as much body yaw acceleration (r = tan θ · p, Eq. 4), and the
    Hummingbird's yaw authority does not hold the sliding term's reserve on top of the
    reference's own yaw torque. Flown anyway it diverges."""
    circle = Reference("circle", radius=2.0, frequency=0.5)
    a, g = 2.0 * math.pi**2, 9.81
    assert math.hypot(a, g) / g < 4 * 5.57e-6 * 1500**2 / (0.5 * g)
    assert math.degrees(math.atan2(a, g)) < 85.0
    with pytest.raises(
        ReferenceInfeasible,
        match="torque about body z with the sliding term's most at the reference's attitude",
    ):
        HosmController.for_reference(hummingbird, circle.build(), circle.t_final())
    controller = HosmController.for_reference(hummingbird, circle.build(), circle.t_final(), check=False)
    f = fly(hummingbird, controller, circle.build(), wind("none"), 2.0)
    assert f.diverged_at is not None and f.diverged_at < 2.0


def test_smooth_step_is_the_degree_9_profile():
    step = SmoothStep(np.zeros(3), np.array([0.5, 0.0, 0.5]), 0.5, 1.0)
    mid = step.update(1.0)
    assert mid["x"][0] == pytest.approx(0.25, abs=1e-15)
    assert mid["x_dot"][0] == pytest.approx(0.5 * 315 / 128, abs=1e-12)
    samples = [step.update(0.5 + k * 1e-4) for k in range(10_001)]
    assert max(abs(s["x_ddot"][0]) for s in samples) == pytest.approx(4.686, abs=1e-3)
    assert max(abs(s["x_ddddot"][2]) for s in samples) == pytest.approx(311.27, abs=1e-2)
    assert np.array_equal(step.update(0.2)["x"], np.zeros(3))
    assert np.array_equal(step.update(2.0)["x"], [0.5, 0.0, 0.5]) and not np.any(step.update(2.0)["x_dot"])


def test_the_aggressive_step_needs_the_lag_compensation():
    """Issue 20's step (0.5 m in x and z in 1 s) on RotorPy's Crazyflie: with the compensation
    (an option) the rule stays within centimetres (measured: 26.5 mm max over 3 s); without it the applied
    snap lags the law's by the 72 ms and the vehicle is metres off by 1.5 s (measured: 1.07 m)."""
    step = Reference("step", duration=1.0)
    errors = {}
    for compensation in (True, False):
        controller = HosmController(crazyflie, lag_compensation=compensation)
        f = fly(crazyflie, controller, step.build(), wind("none"), 1.5)
        assert f.diverged_at is None, f.cause
        errors[compensation] = np.linalg.norm(f.position - f.reference, axis=1).max()
    assert errors[True] < 0.05, errors
    assert errors[False] > 0.5, errors


def test_study_keys_criteria_and_tables():
    """The study's key is its options (not its label); the convergence goal and the ratio as
    docs/VEHICLES.md defines them; the tables come from the stored records alone."""
    from quadflat.studies import vehicles as study

    step = Reference("step", duration=1.0)
    a = study.Flight("sweep", "crazyflie", "ours", step, tau_m=0.15, options=study.LAG, label="x")
    b = study.Flight("sweep", "crazyflie", "ours", step, tau_m=0.15, options=study.LAG, label="y")
    assert (
        a.key() == b.key() and a.key() != study.Flight("sweep", "crazyflie", "SE3", a.reference, 0.15).key()
    )
    ok = {"initial_error": 0.5, "max_norm": 0.7, "converged_at": 1.9, "rms_norm": 0.01}
    assert study.converged(ok, "offset")
    assert not study.converged({**ok, "max_norm": 0.76}, "offset")  # past 1.5 x 0.5 m
    assert not study.converged({**ok, "converged_at": 2.1}, "offset")
    assert not study.converged({**ok, "converged_at": None}, "offset")
    # On the reference the size is the 5 cm target itself: 7.5 cm at most.
    assert study.converged({**ok, "initial_error": 0.0, "max_norm": 0.07}, "on")
    assert not study.converged({**ok, "initial_error": 0.0, "max_norm": 0.08}, "on")
    assert study.converged({"refused": "x"}, "on") is None
    assert study.converged({"diverged_at": 1.0}, "on") is False
    assert study.ratio({"rms_norm": 0.002}, {"rms_norm": 0.02}) == pytest.approx(0.1)
    assert study.ratio({"diverged_at": 1.0}, {"rms_norm": 0.02}) == math.inf
    assert study.ratio({"refused": "x"}, {"rms_norm": 0.02}) is None
    flights = {
        a.key(): {"flight": {}, "rms_norm": 0.002, "max_norm": 0.01},
        study.Flight("sweep", "crazyflie", "SE3", a.reference, 0.15).key(): {"flight": {}, "rms_norm": 0.02},
    }
    row = [
        r for r in study.sweep_table(flights).splitlines() if "| 150 | step 1 s |" in r and "crazyflie" in r
    ]
    assert row == ["| crazyflie | 150 | step 1 s | 2 | 20 | 0.1 | 10 | met |"]


def test_stored_flights_the_checks_now_decide_differently_are_flown_again():
    """A stored flight of ours whose refusal today's checks would decide differently is stale;
    SE3Control's and unchecked flights never are."""
    from quadflat.studies import vehicles as study

    refused_now = study.Flight(
        "default", "hummingbird", "ours", Reference("circle", radius=2.0, frequency=0.5)
    )
    accepted_now = study.Flight("default", "hummingbird", "ours", Reference("step", duration=2.0))
    unchecked = study.Flight(
        "causes", "hummingbird", "ours", Reference("circle", radius=2.0, frequency=0.5), check=False
    )
    se3 = study.Flight("default", "hummingbird", "SE3", Reference("circle", radius=2.0, frequency=0.5))
    flew, refused = {"max_norm": 1.0}, {"refused": "reference at t = 0 s: …"}
    done = {
        refused_now.key(): flew,
        accepted_now.key(): refused,
        unchecked.key(): flew,
        se3.key(): flew,
    }
    assert study.stale(done, [refused_now, accepted_now, unchecked, se3]) == [refused_now, accepted_now]
    done = {refused_now.key(): refused, accepted_now.key(): flew}
    assert study.stale(done, [refused_now, accepted_now]) == []


def test_the_rust_check_refuses_what_the_default_table_stores_as_refused():
    """docs/VEHICLES.md's vehicles:default table (the stored flights of the default's grid) was
    decided by the checks when they were Python's; today the controller crate's
    (``Controller.check_sampled_reference``, the one implementation, behind ``for_reference``)
    refuses exactly the flights stored as refused, and flies the rest."""
    import os

    from quadflat.studies import vehicles as study

    root = os.path.join(os.path.dirname(__file__), "..", "..")
    done = study.stored(os.path.join(root, "docs", "vehicles"))
    flights = study.default_flights()
    assert all(f.key() in done for f in flights)
    stored_refused = {f.key() for f in flights if done[f.key()].get("refused")}
    refused_now = {f.key() for f in flights if study.refusal(f) is not None}
    # Both kinds are in the grid (a check that refused all or nothing would say little).
    assert 0 < len(stored_refused) < len(flights)
    assert refused_now == stored_refused


def test_the_documents_tables_are_the_stored_flights():
    """docs/VEHICLES.md's tables are what the study writes from docs/vehicles' stored flights."""
    import os
    import re

    from quadflat.studies import vehicles as study

    root = os.path.join(os.path.dirname(__file__), "..", "..")
    flights = study.stored(os.path.join(root, "docs", "vehicles"))
    with open(os.path.join(root, "docs", "VEHICLES.md")) as f:
        text = f.read()
    for name, table in (
        ("causes", study.causes_table),
        ("summary", study.summary_table),
        ("sweep", study.sweep_table),
        ("convergence", study.convergence_table),
        ("default", study.default_table),
    ):
        block = re.search(rf"<!-- BEGIN vehicles:{name} -->\n(.*?)\n<!-- END", text, re.DOTALL)
        assert block is not None, name
        assert block.group(1) == table(flights), name
