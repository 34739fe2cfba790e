"""The design rule of issue 8 (quadflat.design) and the default HosmController on RotorPy."""

from __future__ import annotations

import numpy as np
import pytest
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.crazyfliebrushless_params import quad_params as crazyflie_brushless
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
from rotorpy.vehicles.px4_sihsim_quadx_params import quad_params as px4_sihsim

from quadflat.design import authority, design_config
from quadflat.rotorpy import HosmController


def test_authority_by_hand():
    # Hummingbird, X layout: arms at (+-d, +-d) (d = 0.1202 m), hover 0.5 * 9.81 / 4 N per
    # rotor, F_min = 0 < F_h, so dF = F_h; roll torque 4 d F_h, yaw torque 4 (k_m / k_eta) F_h.
    hover = 0.5 * 9.81 / 4
    d = hummingbird["rotor_pos"]["r1"][0]
    assert d == pytest.approx(0.12020815, abs=1e-8)
    a = authority(hummingbird)
    assert a.torque[0] == pytest.approx(4 * d * hover, rel=1e-12)
    assert a.torque[1] == pytest.approx(4 * d * hover, rel=1e-12)
    assert a.torque[2] == pytest.approx(4 * (1.36e-07 / 5.57e-06) * hover, rel=1e-12)
    assert a.snap == pytest.approx(9.81 * a.torque[1] / 0.00368, rel=1e-12)  # Iyy > Ixx binds
    # Crazyflie: F_max = 2.3e-8 * 2500^2 = 0.14375 N < 2 F_h, so the upper margin binds.
    hover = 0.03 * 9.81 / 4
    margin = 2.3e-08 * 2500**2 - hover
    d = crazyflie["rotor_pos"]["r1"][0]
    assert authority(crazyflie).torque[0] == pytest.approx(4 * d * margin, rel=1e-12)


#: The configuration for measured positions (docs/ROTORPY_DESIGN.md, motion-capture noise):
#: model-based sliding variables through RotorPy's rotor-drag model.
MODEL_DRAG = {"derivative_source": "model", "model": "rotor_drag"}


def test_default_is_the_differentiator_with_model_1():
    """The rule's default sliding variables come from differentiators on the measured positions
    with model (1) as the controller's model; the model-based configuration for measured
    positions (with RotorPy's rotor drag) differs from it in exactly those keys."""
    from quadflat.design import rotor_drag

    c = design_config(hummingbird)
    assert c["derivative_source"] == "differentiator" and "rotor_drag" not in c
    noisy = design_config(hummingbird, **MODEL_DRAG)
    assert noisy["derivative_source"] == "model" and "differentiator_lipschitz" not in noisy
    assert noisy["rotor_drag"] == list(rotor_drag(hummingbird))
    assert design_config(px4_sihsim, **MODEL_DRAG)["rotor_drag"] == [0.0, 0.0]  # no k_d, k_z
    assert {k: v for k, v in c.items() if k not in ("derivative_source", "differentiator_lipschitz")} == {
        k: v for k, v in noisy.items() if k not in ("derivative_source", "rotor_drag")
    }


def test_rule_values():
    c = design_config(hummingbird)
    amplitude = 0.15 * authority(hummingbird).snap  # tau_m = 5 ms: 1.5e-3 / tau^4 is far larger
    assert c["time_scales"][0] == pytest.approx((amplitude / 50) ** 0.25, rel=1e-12)
    assert c["gains"][:3] == [50.0, 50.0, 50.0]
    assert c["differentiator_lipschitz"][0] == pytest.approx(2 * amplitude + 20, rel=1e-12)
    assert "motor_lag" not in c  # 5 ms: the compensation's tau_c would be above tau_m
    # Crazyflie without the compensation (the default): tau_m = 72 ms, so the lag bound
    # A = 1.5e-3 / tau^4 binds, and yaw 1e-2 / tau^2.
    c = design_config(crazyflie)
    assert c == design_config(crazyflie, lag_compensation=False) and "motor_lag" not in c
    assert c["time_scales"][0] == pytest.approx((1.5e-3 / 0.072**4 / 50) ** 0.25, rel=1e-12)
    assert c["gains"][3] == pytest.approx(1e-2 / 0.072**2, rel=1e-12)
    # With it (lag_compensation=True): tau_c^5 = 1.5e-3 * 0.072 / (0.15 snap), A = 1.5e-3 /
    # tau_c^4, yaw 1e-2 / tau_c^2 (below 0.1 alpha_z tau_c / tau_m).
    c = design_config(crazyflie, lag_compensation=True)
    tau_c = (1.5e-3 * 0.072 / (0.15 * authority(crazyflie).snap)) ** 0.2
    assert c["motor_lag"] == [0.072, pytest.approx(tau_c, rel=1e-12)]
    assert c["time_scales"][0] == pytest.approx((1.5e-3 / tau_c**4 / 50) ** 0.25, rel=1e-12)
    assert c["gains"][3] == pytest.approx(1e-2 / tau_c**2, rel=1e-12)
    assert design_config(crazyflie, derivative_source="model").get("differentiator_lipschitz") is None


@pytest.mark.parametrize(
    "options, message",
    [
        ({"gain": 3.0}, "unknown field `gain`"),
        ({"authority_fraction": 1.5}, "authority_fraction"),
        ({"normalized_gain": -1.0}, "normalized_gain"),
        ({"snap_bound": float("nan")}, "snap_bound"),
    ],
)
def test_bad_options_raise(options, message):
    with pytest.raises(ValueError, match=message):
        HosmController(hummingbird, **options)


def test_config_and_options_are_exclusive():
    with pytest.raises(ValueError, match="either config or design options"):
        HosmController(hummingbird, {"sample_time": 1e-3}, position_law="nested")


def test_default_flight_beats_the_plain_design():
    """Hummingbird, drag on, 2 m circle at 0.2 Hz, 1 kHz, 3 s, from the reference's drag-free
    flat state: the largest position error over the flight must stay below 0.4 m with the default
    controller; the plain design of issue 7 (model derivatives, gamma = 50, 10) exceeds it.

    Why this bound: the start is off the drag equilibrium (2.5 m/s at 0.45 1/s of rotor drag is
    about 1.1 m/s^2 of deceleration model (1) does not have), so both transients start alike;
    with model-based derivatives through model (1) the drag biases s'' and the plain design
    settles at decimetres to a metre (measured: 0.98 m max), while the default (differentiators
    on the measured positions) and the model-based rule whose model has RotorPy's rotor drag
    peak at centimetres and converge (docs/ROTORPY_DESIGN.md). 0.4 m leaves a factor of 2.4 to
    the plain design; a frame or sign error diverges.
    """
    from quadflat.studies.rotorpy import fly, hosm_config, trajectory, wind

    def worst(controller):
        flight = fly(hummingbird, controller, trajectory("circle"), wind("none"), 3.0)
        assert flight.diverged_at is None, flight.cause
        return float(np.linalg.norm(flight.position - flight.reference, axis=1).max())

    ours = worst(HosmController(hummingbird))
    model_drag = worst(HosmController(hummingbird, **MODEL_DRAG))
    plain = worst(HosmController(hummingbird, hosm_config(50.0, "feedback", "model")))
    assert max(ours, model_drag) < 0.4 < plain, (ours, model_drag, plain)


def test_model_drag_holds_under_mocap_noise_where_the_default_diverges():
    """Hummingbird, drag on, 2 m circle at 0.2 Hz, 1 kHz, 2 s, the controllers fed RotorPy's
    default motion capture (seed 8, as the study: position noise 11.2 mm per sample). The
    model-based rule with RotorPy's rotor drag (the configuration for measured positions) must
    stay below SE3Control's largest error on the same flight (same noise sequence); the default,
    with differentiators on the measured positions, diverges (docs/ROTORPY_DESIGN.md).

    Why this bound: SE3Control is the issue's yardstick and differentiates nothing, so the noise
    costs it little (measured: 0.13 m max, about its noise-free error); a controller whose
    sliding variables are not made of differentiated noise should do no worse. Measured: the
    model-based rule peaks at 0.067 m (the start transient); the differentiator's estimate of the
    jerk is mostly noise (Levant's L^(3/4) e^(1/4) with L = 492 m/s^4), and the vehicle passes the
    flat maps' 85 degree tilt at 0.95 s.
    """
    from quadflat.studies.rotorpy import fly, trajectory, wind

    def flight(controller):
        return fly(hummingbird, controller, trajectory("circle"), wind("none"), 2.0, mocap_seed=8)

    def worst(f):
        assert f.diverged_at is None, f.cause
        return float(np.linalg.norm(f.position - f.reference, axis=1).max())

    se3 = worst(flight(SE3Control(hummingbird)))
    ours = worst(flight(HosmController(hummingbird, **MODEL_DRAG)))
    assert ours < se3, (ours, se3)
    assert flight(HosmController(hummingbird)).diverged_at is not None


def _pre_port_rule(quad_params, gravity=9.81, compensation=True):
    """The rule as design.py computed it in Python before it moved to Rust
    (``quad_controller::design``), kept verbatim as an independent oracle: a port error (a
    swapped axis, a lost branch, a different exponent) shows as a mismatch on a real vehicle."""
    from quadflat.rotorpy import RotorGeometry

    geometry = RotorGeometry(quad_params)
    inertia = [float(quad_params[k]) for k in ("Ixx", "Iyy", "Izz")]
    hover = float(quad_params["mass"]) * gravity / 4
    margin = min(geometry.max_thrust - hover, hover - geometry.min_thrust)
    torque = [float(np.abs(geometry.f_to_tm[1 + i]).sum() * margin) for i in range(3)]
    alpha = [t / i for t, i in zip(torque, inertia)]
    amplitude = 0.15 * gravity * min(alpha[0], alpha[1])
    yaw_amplitude = 0.1 * alpha[2]
    tau = float(quad_params.get("tau_m", 0.0))
    motor_lag = None
    if tau > 0 and not compensation:
        amplitude = min(amplitude, 1.5e-3 / tau**4)
        yaw_amplitude = min(yaw_amplitude, 1e-2 / tau**2)
    elif tau > 0:
        # Added after the port (issue 20): the motor-lag compensation's tau_c and its bounds.
        tau_c = min(tau, (1.5e-3 * tau / amplitude) ** 0.2)
        amplitude = min(amplitude * tau_c / tau, 1.5e-3 / tau_c**4)
        yaw_amplitude = min(yaw_amplitude * tau_c / tau, 1e-2 / tau_c**2)
        motor_lag = [tau, tau_c] if tau_c < tau else None
    scale = (amplitude / 50.0) ** 0.25
    lip = 2 * amplitude + 20.0
    # Added after the port (issue 20): the rotors' range and the reference's bounds.
    extras = {
        "thrust_range": [4 * geometry.min_thrust, 4 * geometry.max_thrust],
        "reference_bounds": {
            "snap": lip,
            "rotor_thrust": [geometry.min_thrust, geometry.max_thrust],
            "torque_arm": [t / margin for t in torque],
            "torque_reserve": [0.15 * torque[0], 0.15 * torque[1], 0.1 * torque[2]],
        },
    }
    # Added after the port (issue 20): the lag bound's delay, the motors as driven and a sample.
    extras["reference_bounds"]["lag_delay"] = (tau if motor_lag is None else motor_lag[1]) + 1e-3
    if motor_lag is not None:
        extras["motor_lag"] = motor_lag
    return extras | {
        "linearization": "feedback",
        "sample_time": 1e-3,
        "position_law": "quasi_continuous",
        "gains": [50.0, 50.0, 50.0, yaw_amplitude],
        "time_scales": [scale, scale, scale, 1.0],
        "derivative_source": "differentiator",
        "differentiator_lipschitz": [lip, lip, lip, yaw_amplitude],
        # Added after the port (issue 8's MinSnap misses): the rule's feedforward source.
        "feedforward": "reference_rate",
    }


@pytest.mark.parametrize(
    "quad_params",
    [hummingbird, crazyflie, crazyflie_brushless, px4_sihsim],
    ids=["hummingbird", "crazyflie", "crazyflie_brushless", "px4_sihsim"],
)
def test_rust_rule_equals_the_pre_port_python_rule(quad_params):
    for compensation in (True, False):
        ours = design_config(quad_params, lag_compensation=compensation)
        oracle = _pre_port_rule(quad_params, compensation=compensation)
        assert ours.keys() == oracle.keys()
        for key, value in oracle.items():
            if isinstance(value, dict):
                assert ours[key].keys() == value.keys(), key
                for k, v in value.items():
                    np.testing.assert_allclose(ours[key][k], v, rtol=1e-14, atol=0, err_msg=f"{key}.{k}")
            elif isinstance(value, list):
                np.testing.assert_allclose(ours[key], value, rtol=1e-14, atol=0, err_msg=key)
            else:
                assert ours[key] == value, key


@pytest.mark.parametrize(
    "options, message",
    [
        ({"position_law": "sliding"}, "position_law"),
        ({"lag_accuracy": 0.0}, "lag_accuracy"),
        ({"yaw_authority_fraction": 2.0}, "yaw_authority_fraction"),
        ({"feedforward": "snap"}, "feedforward"),
    ],
)
def test_bad_rule_inputs_raise(options, message):
    with pytest.raises(ValueError, match=message):
        design_config(hummingbird, **options)


@pytest.mark.parametrize("quad_params", [hummingbird, crazyflie], ids=["hummingbird", "crazyflie"])
def test_rotor_drag_is_rotorpys_rotor_drag_at_hover(quad_params):
    """d_xy, d_z against RotorPy's own wrench: with every rotor at the hover speed and the body
    moving (no rotation) at v, RotorPy's aero wrench minus its drag-free one is the summed rotor
    drag H plus the parasitic drag D = -|v| c_D v and the translational lift 4 k_h (v_x^2 + v_y^2)
    along z (both known, subtracted), so the per-mass rotor drag is -diag(d_xy, d_xy, d_z) v."""
    from rotorpy.vehicles.multirotor import Multirotor

    from quadflat.design import rotor_drag
    from quadflat.studies.rotorpy import initial_state, trajectory

    mass = quad_params["mass"]
    hover_speed = np.sqrt(mass * 9.81 / (4 * quad_params["k_eta"]))
    start = initial_state(quad_params, trajectory("circle").update(0.0))
    aero = Multirotor(quad_params, start, aero=True)
    plain = Multirotor(quad_params, start, aero=False)
    v = np.array([1.5, -0.7, 0.4])
    speeds = np.full(4, hover_speed)
    force = (
        aero.compute_body_wrench(np.zeros(3), speeds, v)[0]
        - plain.compute_body_wrench(np.zeros(3), speeds, v)[0]
    )
    c_d = np.array([quad_params.get(k, 0.0) for k in ("c_Dx", "c_Dy", "c_Dz")])
    lift = np.array([0.0, 0.0, 4 * quad_params.get("k_h", 0.0) * (v[0] ** 2 + v[1] ** 2)])
    rotor_force = force + np.linalg.norm(v) * c_d * v - lift
    d_xy, d_z = rotor_drag(quad_params)
    np.testing.assert_allclose(rotor_force / mass, -np.array([d_xy, d_xy, d_z]) * v, rtol=1e-12, atol=0)
    config = design_config(quad_params, model="rotor_drag")
    assert config["rotor_drag"] == [d_xy, d_z]
    assert "rotor_drag" not in design_config(quad_params)  # the default model: model (1)
    assert "rotor_drag" not in design_config(quad_params, model="rigid_body")
    with pytest.raises(ValueError, match="model"):
        design_config(quad_params, model="quadratic")


def test_rotor_drag_model_flies():
    """HosmController(quad_params, model="rotor_drag") on the Hummingbird with aero, 2 m circle,
    1 kHz, 2 s from the drag-free flat state: it flies (no divergence, no refused sample) and
    stays within 0.2 m (measured: see docs/ROTORPY_DESIGN.md; the start is off the drag
    equilibrium, so both this and the default controller have a transient of centimetres)."""
    from quadflat.studies.rotorpy import fly, trajectory, wind

    controller = HosmController(hummingbird, model="rotor_drag")
    flight = fly(hummingbird, controller, trajectory("circle"), wind("none"), 2.0)
    assert flight.diverged_at is None, flight.cause
    worst = float(np.linalg.norm(flight.position - flight.reference, axis=1).max())
    assert worst < 0.2, worst


def test_reference_rate_feedforward_holds_after_a_minimum_snap_path_ends():
    """Crazyflie (the rule with differentiators without the lag compensation, A = 56 m/s^4; with
    it A = 506 m/s^4 holds the end point either way), drag on, 1 kHz: RotorPy's MinSnap over one
    segment from the origin to (0.2, 0.2, 0.1) m in 1.5 s, flown for 3 s. After the path's end
    MinSnap reports x, x', x'', x''' = 0 but the last segment's end snap, (-33, -33, -17) m/s^4,
    forever. The largest position error after the end (t > 1.5 s) must stay below 0.05 m with
    ``feedforward = "reference_rate"`` (v* from the rate of x''': 0 there), and exceeds it with
    Eq. (10)'s v* = x''''* (``feedforward = "reference"``), which is told to accelerate while holding.

    Why this bound: measured, SE3Control (which uses no snap) peaks at 44 mm on the path and
    35 mm after it, the rate source at 9.8 mm after the end (the snap step at the end, through
    the 72 ms motors) and the reference source drifts to 1.03 m at 3 s (62 mm already at 2 s).
    0.05 m is SE3Control's error with a margin (a controller that holds the end point must not
    do worse than one that ignores snap), five times ours and a twentieth of the drift.
    """
    from rotorpy.trajectories.minsnap import MinSnap

    from quadflat.studies.rotorpy import fly, wind

    def worst_after_end(controller):
        path = MinSnap(points=np.array([[0.0, 0.0, 0.0], [0.2, 0.2, 0.1]]), v_avg=0.2, verbose=False)
        end = float(path.t_keyframes[-1])
        assert 1.45 < end < 1.55, end
        assert np.allclose(path.update(2.0)["x_dddot"], 0.0) and abs(path.update(2.0)["x_ddddot"][1]) > 30
        flight = fly(crazyflie, controller, path, wind("none"), 3.0)
        assert flight.diverged_at is None, flight.cause
        error = np.linalg.norm(flight.position - flight.reference, axis=1)
        return float(error[flight.t > end].max())

    rate = worst_after_end(HosmController(crazyflie, feedforward="reference_rate", lag_compensation=False))
    reference = worst_after_end(HosmController(crazyflie, feedforward="reference", lag_compensation=False))
    assert rate < 0.05 < reference, (rate, reference)


def test_held_out_vehicles_authority_by_hand():
    """RotorPy's two vehicles the rule's constants were not chosen on. PX4 SIH quad-x: arms at
    (+-0.17, +-0.17) m, F_h = 1.0 * 9.81 / 4 N, F_max = 5e-6 * 1000^2 = 5 N > 2 F_h, F_min = 0,
    so dF = F_h; roll torque 4 * 0.17 * F_h, yaw 4 (1e-7 / 5e-6) F_h; Ixx = Iyy = 0.025.
    Crazyflie Brushless: arms 0.043 / sqrt(2), F_h = 0.044 * 9.81 / 4 N < F_max = 0.389 N,
    dF = F_h; Iyy = 3.6e-5 > Ixx binds the snap."""
    hover = 9.81 / 4
    a = authority(px4_sihsim)
    assert a.torque[0] == pytest.approx(4 * 0.17 * hover, rel=1e-12)
    assert a.torque[2] == pytest.approx(4 * 0.02 * hover, rel=1e-12)
    assert a.snap == pytest.approx(9.81 * 4 * 0.17 * hover / 0.025, rel=1e-12)
    hover = 0.044 * 9.81 / 4
    a = authority(crazyflie_brushless)
    assert a.torque[1] == pytest.approx(4 * 0.043 / np.sqrt(2) * hover, rel=1e-9)
    assert a.snap == pytest.approx(9.81 * a.torque[1] / 3.6e-5, rel=1e-12)


def test_held_out_vehicles_design_config_is_valid_and_takes_both_branches():
    """The rule's table for the held-out vehicles: finite positive gains, time scales and
    differentiator bounds, and between them both branches of step 2 on each channel. PX4 SIH
    (tau_m = 50 ms, weak: snap authority 654 m/s^4, yaw 6.5 rad/s^2): 0.15 * 654 = 98 m/s^4 <
    1.5e-3 / 0.05^4 = 240, so its amplitude is authority-bound, and yaw 0.1 * 6.5 < 1e-2 /
    0.05^2 = 4 too. Crazyflie Brushless (tau_m = 50 ms, 3576 m/s^4, 141 rad/s^2): 536 > 240 and
    14 > 4, both lag-bound without the lag compensation (with it, lag_compensation=True: tau_c^5 =
    1.5e-3 * 0.05 / 536, A = 536 tau_c / tau_m = 1.5e-3 / tau_c^4 = 457 m/s^4)."""
    px4 = design_config(px4_sihsim)
    brushless = design_config(crazyflie_brushless, lag_compensation=False)
    tau_c = (1.5e-3 * 0.05 / (0.15 * authority(crazyflie_brushless).snap)) ** 0.2
    compensated = design_config(crazyflie_brushless, lag_compensation=True)
    assert compensated["motor_lag"] == [0.05, pytest.approx(tau_c, rel=1e-12)]
    assert compensated["gains"][0] * compensated["time_scales"][0] ** 4 == pytest.approx(1.5e-3 / tau_c**4)
    # tau_c would be 60 ms, above its 50 ms: not compensated even when asked.
    assert "motor_lag" not in design_config(px4_sihsim, lag_compensation=True)
    for quad_params, c in ((px4_sihsim, px4), (crazyflie_brushless, brushless)):
        for key in ("gains", "time_scales", "differentiator_lipschitz"):
            values = np.asarray(c[key], float)
            assert values.shape == (4,) and np.all(np.isfinite(values)) and np.all(values > 0), key
        assert c["position_law"] == "quasi_continuous" and c["derivative_source"] == "differentiator"
        amplitude = c["gains"][0] * c["time_scales"][0] ** 4
        assert c["differentiator_lipschitz"][0] == pytest.approx(2 * amplitude + 20, rel=1e-12)
        HosmController(quad_params, c)  # the controller accepts the table
    assert px4["gains"][0] * px4["time_scales"][0] ** 4 == pytest.approx(0.15 * authority(px4_sihsim).snap)
    assert px4["gains"][3] == pytest.approx(0.1 * authority(px4_sihsim).angular_acceleration[2])
    assert brushless["gains"][0] * brushless["time_scales"][0] ** 4 == pytest.approx(1.5e-3 / 0.05**4)
    assert brushless["gains"][3] == pytest.approx(1e-2 / 0.05**2)


@pytest.mark.parametrize("quad_params", [crazyflie_brushless, px4_sihsim], ids=["brushless", "px4_sihsim"])
def test_se3control_reads_the_held_out_vehicles(quad_params):
    """SE3Control(quad_params) works as shipped: every key it reads is there (PX4 SIH has no
    kp_att / kd_att, so it takes its defaults 310 / 57), and at hover on the reference it asks
    for m g of thrust."""
    controller = SE3Control(quad_params)
    state = {"x": np.zeros(3), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3)}
    flat = {
        "x": np.zeros(3),
        "x_dot": np.zeros(3),
        "x_ddot": np.zeros(3),
        "x_dddot": np.zeros(3),
        "x_ddddot": np.zeros(3),
        "yaw": 0.0,
        "yaw_dot": 0.0,
        "yaw_ddot": 0.0,
    }
    out = controller.update(0.0, state, flat)
    assert out["cmd_thrust"] == pytest.approx(quad_params["mass"] * 9.81, rel=1e-12)
    if "kp_att" not in quad_params:
        assert (controller.kp_att, controller.kd_att) == (310, 57.0)


def test_snap_zero_after_end_changes_only_the_snap_after_the_path():
    """The cause isolation of the MinSnap end: RotorPy's reference unchanged up to the last
    keyframe, after it the same values with x⁗ = 0 (RotorPy reports the end segment's nonzero
    snap there while x, ẋ, ẍ, x⃛ are at their end constraints)."""
    from quadflat.studies.design import SnapZeroAfterEnd
    from quadflat.studies.rotorpy import trajectory

    shipped, held = trajectory("minsnap"), SnapZeroAfterEnd(trajectory("minsnap"))
    end = held.t_end
    assert end == pytest.approx(4 * np.sqrt(2.5), rel=1e-12)  # 4 segments of sqrt(2.5) m at 1 m/s
    for t in (0.0, 1.0, end - 1e-3, end, end + 0.5, 9.0):
        a, b = shipped.update(t), held.update(t)
        assert a.keys() == b.keys()
        for key in a:
            if key == "x_ddddot" and t >= end:
                np.testing.assert_array_equal(b[key], np.zeros(3))
            else:
                np.testing.assert_array_equal(a[key], b[key], err_msg=f"{key} at {t}")
    assert np.abs(shipped.update(9.0)["x_ddddot"]).max() > 10  # the shipped end snap is not 0


@pytest.mark.parametrize(
    "config, message",
    [
        ({"derivative_source": "differentiator", "differentiator_input": "maybe"}, "differentiator_input"),
        ({"derivative_source": "model", "differentiator_input": "model"}, "differentiator_input"),
        ({"derivative_source": "differentiator", "disturbance_bandwidth": 30.0}, "disturbance_bandwidth"),
        ({"derivative_source": "model", "disturbance_bandwidth": -1.0}, "disturbance_bandwidth"),
        ({"derivative_source": "model", "disturbance_bandwidth": "fast"}, "disturbance_bandwidth"),
    ],
)
def test_noise_options_bad_values_raise(config, message):
    """The options tried for the mocap noise (model-aided differentiator, disturbance observer):
    a value outside their set, or one the chosen derivative source would ignore, is an error."""
    from quadflat import Controller

    with pytest.raises(ValueError, match=message):
        Controller(dict(config, sample_time=1e-3))


def test_noise_options_are_accepted():
    from quadflat import Controller

    Controller({"sample_time": 1e-3, "derivative_source": "differentiator", "differentiator_input": "model"})
    Controller({"sample_time": 1e-3, "derivative_source": "model", "disturbance_bandwidth": 30})
