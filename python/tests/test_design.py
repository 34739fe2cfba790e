"""The design rule of issue 8 (quadflat.design) and the default HosmController on RotorPy."""

from __future__ import annotations

import numpy as np
import pytest
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird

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


def test_rule_values():
    c = design_config(hummingbird)
    amplitude = 0.15 * authority(hummingbird).snap  # tau_m = 5 ms: 1.5e-3 / tau^4 is far larger
    assert c["time_scales"][0] == pytest.approx((amplitude / 50) ** 0.25, rel=1e-12)
    assert c["gains"][:3] == [50.0, 50.0, 50.0]
    assert c["differentiator_lipschitz"][0] == pytest.approx(2 * amplitude + 20, rel=1e-12)
    # Crazyflie: tau_m = 72 ms, so the lag bound A = 1.5e-3 / tau^4 binds, and yaw 1e-2 / tau^2.
    c = design_config(crazyflie)
    assert c["time_scales"][0] == pytest.approx((1.5e-3 / 0.072**4 / 50) ** 0.25, rel=1e-12)
    assert c["gains"][3] == pytest.approx(1e-2 / 0.072**2, rel=1e-12)
    assert design_config(crazyflie, derivative_source="model").get("differentiator_lipschitz") is None


@pytest.mark.parametrize(
    "options, message",
    [
        ({"gain": 3.0}, "unknown option"),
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
    about 1.1 m/s^2 of unmodelled deceleration), so both transients start alike; with model-based
    derivatives the drag biases s'' and the plain design settles at decimetres to a metre
    (measured: 0.98 m max), while the default, whose derivatives come from the measured positions,
    peaks at 0.065 m and converges (docs/ROTORPY_DESIGN.md). 0.4 m leaves a factor of 6 to ours
    and of 2.4 to the plain design; a frame or sign error diverges.
    """
    from quadflat.studies.rotorpy import fly, hosm_config, trajectory, wind

    def worst(controller):
        flight = fly(hummingbird, controller, trajectory("circle"), wind("none"), 3.0)
        assert flight.diverged_at is None, flight.cause
        return float(np.linalg.norm(flight.position - flight.reference, axis=1).max())

    ours = worst(HosmController(hummingbird))
    plain = worst(HosmController(hummingbird, hosm_config(50.0, "feedback", "model")))
    assert ours < 0.4 < plain, (ours, plain)


def _pre_port_rule(quad_params, gravity=9.81):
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
    if tau > 0:
        amplitude = min(amplitude, 1.5e-3 / tau**4)
        yaw_amplitude = min(yaw_amplitude, 1e-2 / tau**2)
    scale = (amplitude / 50.0) ** 0.25
    lip = 2 * amplitude + 20.0
    return {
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


@pytest.mark.parametrize("quad_params", [hummingbird, crazyflie], ids=["hummingbird", "crazyflie"])
def test_rust_rule_equals_the_pre_port_python_rule(quad_params):
    ours = design_config(quad_params)
    oracle = _pre_port_rule(quad_params)
    assert ours.keys() == oracle.keys()
    for key, value in oracle.items():
        if isinstance(value, list):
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


def test_reference_rate_feedforward_holds_after_a_minimum_snap_path_ends():
    """Crazyflie (the default design, A = 56 m/s^4), drag on, 1 kHz: RotorPy's MinSnap over one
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

    rate = worst_after_end(HosmController(crazyflie, feedforward="reference_rate"))
    reference = worst_after_end(HosmController(crazyflie, feedforward="reference"))
    assert rate < 0.05 < reference, (rate, reference)
