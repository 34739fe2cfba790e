"""quadflat.rotorpy against RotorPy's own code: frames, quaternions, rotor allocation and moment
sign, the flight loop, sample-time handling, and a short flight."""

from __future__ import annotations

import math

import numpy as np
import pytest

# rotorpy is a test dependency (pip install ./python[rotorpy]): a missing one fails, not skips.
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.environments import Environment
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
from rotorpy.trajectories.hover_traj import HoverTraj
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
from rotorpy.vehicles.multirotor import Multirotor
from rotorpy.wind.default_winds import NoWind
from scipy.spatial.transform import Rotation

import quadflat
from quadflat.rotorpy import (
    HosmController,
    ImuFeed,
    RotorGeometry,
    StateConverter,
    euler_zxy_from_quaternion,
    jet_from_flat_output,
    params_from_rotorpy,
    quaternion_from_euler_zxy,
    rotation_from_quaternion,
)
from quadflat.studies.rotorpy import SeededMocap, fly, initial_state


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_quaternion_convention_is_scipys_scalar_last():
    rng = np.random.default_rng(1)
    for q in rng.normal(size=(200, 4)):
        q /= np.linalg.norm(q)
        np.testing.assert_allclose(rotation_from_quaternion(q), Rotation.from_quat(q).as_matrix(), atol=1e-15)


def test_euler_angles_are_zxy_and_round_trip():
    rng = np.random.default_rng(2)
    for _ in range(500):
        phi, theta = rng.uniform(-1.5, 1.5, 2)
        psi = rng.uniform(-math.pi, math.pi)
        q = quaternion_from_euler_zxy(phi, theta, psi)
        np.testing.assert_allclose(
            Rotation.from_quat(q).as_matrix(), rz(psi) @ rx(phi) @ ry(theta), atol=1e-15
        )
        np.testing.assert_allclose(euler_zxy_from_quaternion(q), (phi, theta, psi), atol=1e-13)


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("margin_deg, tolerance", [(0.1, 1e-13), (1e-4, 1e-9)])
def test_round_trip_near_plus_minus_90_degrees_of_roll(sign, margin_deg, tolerance):
    # ZXY is singular at phi = +-90 deg; theta and psi lose ~eps / cos(phi) of accuracy there.
    phi = sign * math.radians(90.0 - margin_deg)
    for theta, psi in [(0.3, -2.0), (-1.2, 3.1), (0.0, 0.0)]:
        got = euler_zxy_from_quaternion(quaternion_from_euler_zxy(phi, theta, psi))
        np.testing.assert_allclose(got, (phi, theta, psi), atol=tolerance)


def test_attitude_agrees_with_the_flat_maps_thrust_direction():
    """Model (1): m q'' = -m g e3 + R u1 e3, so R's third column is alpha / |alpha| for the
    attitude flat_to_state returns, and the heading is psi."""
    rng = np.random.default_rng(3)
    params = params_from_rotorpy(hummingbird)
    for _ in range(100):
        jet = rng.uniform(-3, 3, 18)
        chi = quadflat.flat_to_state(jet, params)["chi"]
        r = rotation_from_quaternion(quaternion_from_euler_zxy(*chi[3:6]))
        alpha = np.array([jet[2], jet[7], jet[12] + 9.81])
        np.testing.assert_allclose(r[:, 2], alpha / np.linalg.norm(alpha), atol=1e-14)


def test_yaw_is_unwrapped_across_plus_minus_pi():
    convert = StateConverter()
    base = {"x": np.zeros(3), "v": np.zeros(3), "w": np.zeros(3)}
    yaws = np.linspace(2.9, 3.5, 13)  # crosses pi: RotorPy's quaternion gives a jump to -pi
    got = [
        convert({**base, "q": quaternion_from_euler_zxy(0.1, -0.2, y)}, reference_yaw=0.0)[5] for y in yaws
    ]
    np.testing.assert_allclose(got, yaws, atol=1e-13)
    # The first call takes the branch nearest the reference's yaw.
    convert.reset()
    psi = convert({**base, "q": quaternion_from_euler_zxy(0.0, 0.0, 0.1)}, reference_yaw=2 * math.pi)[5]
    assert psi == pytest.approx(2 * math.pi + 0.1, abs=1e-13)


@pytest.mark.parametrize("quad_params", [hummingbird, crazyflie], ids=["hummingbird", "crazyflie"])
def test_allocation_and_moment_sign_are_rotorpys(quad_params):
    """Our (u1, u2) -> rotor speeds, fed to RotorPy's own wrench (no aero, no rotation), gives
    thrust u1 along body z and moment u2: cmd_moment is our u2 without a sign change."""
    geometry = RotorGeometry(quad_params)
    np.testing.assert_array_equal(geometry.tm_to_f, SE3Control(quad_params).TM_to_f)
    vehicle = Multirotor(quad_params, aero=False, control_abstraction="cmd_ctbm")
    rng = np.random.default_rng(4)
    mass = quad_params["mass"]
    for _ in range(20):
        u1 = mass * 9.81 * rng.uniform(0.8, 1.2)
        u2 = rng.uniform(-1, 1, 3) * 0.02 * u1 * np.array([0.1, 0.1, 0.01])
        speeds = geometry.motor_speeds(geometry.rotor_thrusts(u1, u2))
        assert np.all(speeds > 0)
        force, moment = vehicle.compute_body_wrench(np.zeros(3), speeds, np.zeros(3))
        np.testing.assert_allclose(force, [0.0, 0.0, u1], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(moment, u2, rtol=1e-9, atol=1e-15)
        # and RotorPy's own cmd_ctbm path commands the same speeds
        rotorpy_speeds = vehicle.get_cmd_motor_speeds({}, {"cmd_thrust": u1, "cmd_moment": u2})
        np.testing.assert_allclose(rotorpy_speeds, speeds, rtol=1e-14)


def test_params_and_jet_from_rotorpy_dicts():
    assert params_from_rotorpy(hummingbird).tolist() == [0.5, 9.81, 3.65e-3, 3.68e-3, 7.03e-3]
    with pytest.raises(ValueError, match="products of inertia"):
        params_from_rotorpy({**hummingbird, "Ixy": 1e-5})
    with pytest.raises(ValueError, match="missing key 'Izz'"):
        params_from_rotorpy({k: v for k, v in hummingbird.items() if k != "Izz"})
    flat = ThreeDCircularTraj(radius=np.array([2.0, 2.0, 1.0])).update(0.7)
    jet = jet_from_flat_output(flat)
    keys = ["x", "x_dot", "x_ddot", "x_dddot", "x_ddddot"]
    for axis in range(3):
        assert jet[5 * axis : 5 * axis + 5].tolist() == [flat[k][axis] for k in keys]
    assert jet[15:].tolist() == [flat["yaw"], flat["yaw_dot"], flat["yaw_ddot"]]
    no_yaw_ddot = {k: v for k, v in flat.items() if k != "yaw_ddot"}
    assert jet_from_flat_output(no_yaw_ddot)[17] == 0.0
    with pytest.raises(ValueError, match="missing key 'x_ddddot'"):
        jet_from_flat_output({k: v for k, v in flat.items() if k != "x_ddddot"})
    with pytest.raises(ValueError, match=r"flat_output\['x_dot'\]: expected shape \(3,\)"):
        jet_from_flat_output({**flat, "x_dot": np.zeros(2)})
    with pytest.raises(ValueError, match=r"state\['q'\]: expected shape \(4,\)"):
        StateConverter()({"x": np.zeros(3), "v": np.zeros(3), "q": np.zeros(3), "w": np.zeros(3)})


def test_flight_loop_is_rotorpys_simulate():
    """quadflat.studies.rotorpy.fly gives RotorPy's Environment/simulate states bit for bit."""
    traj = ThreeDCircularTraj(radius=np.array([2.0, 2.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))
    start = initial_state(hummingbird, traj.update(0.0))
    vehicle = Multirotor(hummingbird, initial_state=start, control_abstraction="cmd_ctbm")
    env = Environment(vehicle, SE3Control(hummingbird), traj, sim_rate=1000)
    reference = env.run(t_final=0.05, terminate=False)["state"]["x"]
    ours = fly(hummingbird, SE3Control(hummingbird), traj, NoWind(), 0.05).position
    assert ours.shape == reference.shape
    np.testing.assert_array_equal(ours, reference)


def test_sample_time_runs_every_due_sample():
    start = initial_state(hummingbird, HoverTraj().update(0.0))
    flat = HoverTraj().update(0.0)
    slow = HosmController(hummingbird, {"sample_time": 2e-3, "gains": [50.0, 50.0, 50.0, 10.0]})
    outputs = [slow.update(k * 1e-3, start, flat) for k in range(6)]
    assert slow._samples == 3  # t = 0, 2, 4 ms
    assert outputs[1] is outputs[0] and outputs[3] is outputs[2] and outputs[2] is not outputs[1]
    fast = HosmController(hummingbird, {"sample_time": 1e-4})
    for k in range(4):
        fast.update(k * 1e-3, start, flat)
    assert fast._samples == 31  # 0 .. 3 ms every 0.1 ms
    # The reference-rate feedforward differences consecutive samples' references: several
    # samples on one reference would give v* = 0, so they are refused, the controller unchanged.
    rate = HosmController(hummingbird, {"sample_time": 1e-4, "feedforward": "reference_rate"})
    rate.update(0.0, start, flat)
    with pytest.raises(
        ValueError, match=r'10 controller samples on one update; feedforward = "reference_rate"'
    ):
        rate.update(1e-3, start, flat)
    assert rate._samples == 1
    assert HosmController(hummingbird)._needs_fresh_reference  # the design rule's default
    assert HosmController.control_abstraction == "cmd_ctbm"


def test_short_flight_converges_to_hover():
    """Hummingbird (drag on, 5 ms motors) starts 0.1 m off a hover point on each axis: after 3 s
    at 1 kHz (gains 50, 50, 50 and yaw 1, model derivatives) the error must have shrunk tenfold,
    below 1.7 cm, over the whole last quarter second.

    Why this bound: the nested HOSM converges in finite time on model (1), and at hover RotorPy's
    drag terms vanish, so only the 5 ms motor lag is left to stop it. A controller that merely
    held its position (or altitude) keeps the 17 cm; a wrong frame, rotor order or moment sign
    diverges. The yaw gain is lowered from the study's 10 because the Hummingbird's yaw authority
    is small (k_m / k_eta = 2.4 cm): a +-10 rad/s^2 switching yaw law needs +-2.9 N of rotor
    thrust differences, whose lagged squares bias the total thrust (docs/ROTORPY.md, Causes).
    """
    target = np.array([0.0, 0.0, 1.0])
    controller = HosmController(hummingbird, {"sample_time": 1e-3, "gains": [50.0, 50.0, 50.0, 1.0]})
    flight = fly(hummingbird, controller, HoverTraj(x0=target), NoWind(), 3.0, start_offset=np.full(3, 0.1))
    assert flight.diverged_at is None, flight.cause
    error = np.linalg.norm(flight.position - target, axis=1)
    assert error[0] == pytest.approx(math.sqrt(3) * 0.1)
    assert error[-250:].max() < error[0] / 10, error[-250:].max()


class Recorder:
    """A controller that hands on to another and keeps the states it was given."""

    def __init__(self, controller):
        self.controller, self.states = controller, []

    def update(self, t, state, flat_output):
        self.states.append({k: np.array(state[k], float) for k in ("x", "v", "q", "w")})
        return self.controller.update(t, state, flat_output)


def test_noisy_flight_is_seeded_deterministic_and_leaves_numpys_generator_alone():
    """Same seed, same bits, whatever numpy's global generator holds; and the mocap draws
    nothing from it (RotorPy's Multirotor.step does, for its motor noise: the same amount with
    and without the mocap)."""
    traj = ThreeDCircularTraj(radius=np.array([2.0, 2.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))

    def flight(seed, global_seed):
        np.random.seed(global_seed)
        out = fly(hummingbird, HosmController(hummingbird), traj, NoWind(), 0.3, mocap_seed=seed)
        return out.position, np.random.get_state()[1].copy()

    first, after = flight(8, 0)
    np.testing.assert_array_equal(first, flight(8, 1)[0])  # same seed, same bits
    assert not np.array_equal(first, flight(9, 0)[0])  # the noise reaches the controller
    np.random.seed(0)
    true_state = fly(hummingbird, HosmController(hummingbird), traj, NoWind(), 0.3).position
    np.testing.assert_array_equal(np.random.get_state()[1], after)
    assert not np.array_equal(first, true_state)


def test_mocap_noise_has_rotorpys_default_std():
    """RotorPy's MotionCapture defaults: noise densities 0.0005 m, 0.005 m/s, 0.0005 rad and
    0.0005 rad/s per sqrt(Hz), times its rate_scale sqrt(rate / 2), per sample and axis.

    Bound: for n independent normal samples the sample std s has a relative standard error of
    1/sqrt(2n) and the mean a standard error of sigma/sqrt(n); 5 of those (n = 3000 per
    quantity: 9 %, and 0.09 sigma) is not reached by chance (seeded anyway), while a noise
    scaled by sqrt(2) (a wrong rate_scale) or a missing quantity is far outside."""
    rate = 1000.0
    mocap = SeededMocap(rate, seed=3)
    scale = math.sqrt(rate / 2)
    expected = {"x": 0.0005 * scale, "v": 0.005 * scale, "q": 0.0005 * scale, "w": 0.0005 * scale}
    for key, value in mocap.noise_std.items():
        np.testing.assert_allclose(value, np.full(3, expected[key]), rtol=1e-15)
    true = {
        "x": np.array([1.0, -2.0, 0.5]),
        "v": np.array([0.3, 2.0, -0.1]),
        "q": quaternion_from_euler_zxy(0.2, -0.3, 2.5),
        "w": np.array([0.5, -1.0, 3.0]),
    }
    n = 1000
    samples = [mocap.measurement(true) for _ in range(n)]
    r_true = Rotation.from_quat(true["q"])
    errors = {
        "x": np.array([m["x"] - true["x"] for m in samples]),
        "v": np.array([m["v"] - true["v"] for m in samples]),
        # q_m = q * exp(delta): delta in the body frame
        "q": np.array([(r_true.inv() * Rotation.from_quat(m["q"])).as_rotvec() for m in samples]),
        "w": np.array([m["w"] - true["w"] for m in samples]),
    }
    count = 3 * n
    for key, e in errors.items():
        sigma = expected[key]
        assert abs(e.std() / sigma - 1) < 5 / math.sqrt(2 * count), (key, e.std(), sigma)
        assert abs(e.mean()) < 5 * sigma / math.sqrt(count), (key, e.mean())
        corr = np.corrcoef(e.T)
        assert np.abs(corr - np.eye(3)).max() < 5 / math.sqrt(n), key  # axes independent


def test_controller_sees_the_mocap_and_the_metrics_the_true_state():
    """In a flight the controller's x is the true x (recorded) plus the mocap's noise; with
    mocap_quantities only the listed quantities are measured."""
    hover = HoverTraj(x0=np.array([0.0, 0.0, 1.0]))
    recorder = Recorder(SE3Control(hummingbird))
    flight = fly(hummingbird, recorder, hover, NoWind(), 1.0, mocap_seed=5)
    assert flight.diverged_at is None, flight.cause
    seen = np.array([s["x"] for s in recorder.states])
    assert seen.shape == flight.position.shape
    e = seen - flight.position
    sigma = 0.0005 * math.sqrt(500)
    assert abs(e.std() / sigma - 1) < 5 / math.sqrt(2 * e.size), e.std()
    # position only: the controller's v is the true one; at hover under SE3 it stays small,
    # far below the mocap's 0.11 m/s noise.
    recorder = Recorder(SE3Control(hummingbird))
    fly(hummingbird, recorder, hover, NoWind(), 0.2, mocap_seed=5, mocap_quantities=("x",))
    v = np.array([s["v"] for s in recorder.states])
    assert np.abs(v).max() < 0.01, np.abs(v).max()
    with pytest.raises(ValueError, match="expected some of"):
        fly(hummingbird, recorder, hover, NoWind(), 0.1, mocap_seed=5, mocap_quantities=("p",))
    with pytest.raises(ValueError, match="expected some of"):
        fly(hummingbird, recorder, hover, NoWind(), 0.1, mocap_seed=5, mocap_quantities=())
    with pytest.raises(ValueError, match="needs mocap_seed"):
        fly(hummingbird, recorder, hover, NoWind(), 0.1, mocap_quantities=("x",))


def test_the_f32_controller_flies_as_the_f64_one():
    """Controller<f32> (issue 17: the Crazyflie's single-precision FPU) through
    ``HosmController(..., scalar="f32")``, the model-based sliding variables with RotorPy's rotor
    drag, Crazyflie, 2 m circle at 0.2 Hz, 1 kHz, 3 s: the RMS position error over 1-3 s within
    1 % of the f64 controller's (the issue's goal). Measured (5-s flights, window 2-5 s): within
    0.5 % on the Hummingbird and Crazyflie circle and Lissajous. With the differentiator (the
    rule's sliding variables of issue 8) f32 is 4-55 % off: rounding a position of a few metres
    to f32 is a noise of ~1e-7 m that Levant's order-3 differentiator turns into
    L^(3/4) eps^(1/4) ~ 0.7 m/s^3 on s''' (L = 131 m/s^4)."""
    from rotorpy.vehicles.crazyflie_params import quad_params

    from quadflat.studies.rotorpy import fly, metrics, trajectory, wind

    def rms(scalar):
        controller = HosmController(quad_params, scalar=scalar, derivative_source="model", model="rotor_drag")
        assert controller.controller.scalar == scalar
        flight = fly(quad_params, controller, trajectory("circle"), wind("none"), 3.0)
        assert flight.diverged_at is None, flight.cause
        return metrics(flight, quad_params, 1.0)["rms_norm"]

    single, double = rms("f32"), rms("f64")
    assert abs(single - double) <= 0.01 * double, (single, double)


@pytest.mark.parametrize(
    "key, index, value, message",
    [
        ("x", 0, 1e300, "position error"),
        ("v", 2, -1e300, "velocity error"),
        ("w", 1, 5e3, "body rate"),
        ("x", 1, float("nan"), "non-finite state"),
    ],
)
def test_an_absurd_measured_state_is_an_error_not_a_hover_command(key, index, value, message):
    """Issue 19: a position or velocity of 1e300 got exactly the hover command (the saturated
    law's answer). The controller's guards (quad_controller::GuardConfig: 10 km, 1000 m/s,
    1000 rad/s) refuse it, with the sample's time, and the controller is unchanged: the next good
    state gets the command a controller that never saw the bad one gives."""
    reference = HoverTraj(x0=np.array([0.0, 0.0, 1.0]))
    state = initial_state(hummingbird, reference.update(0.0))
    ours, twin = HosmController(hummingbird), HosmController(hummingbird)
    ours.update(0.0, state, reference.update(0.0))
    twin.update(0.0, state, reference.update(0.0))
    bad = {k: np.array(v, float) for k, v in state.items()}
    bad[key][index] = value
    with pytest.raises(quadflat.ControlError, match=message):
        ours.update(1e-3, bad, reference.update(1e-3))
    # The refused sample left the Rust controller unchanged: on a good state it commands what the
    # twin's, which never saw the bad one, does.
    chi = quadflat.rotorpy.StateConverter()(state)
    jet = quadflat.rotorpy.jet_from_flat_output(reference.update(1e-3))
    a, b = ours.controller.step(1e-3, chi, jet), twin.controller.step(1e-3, chi, jet)
    assert (a.u1, list(a.u2)) == (b.u1, list(b.u2))


def use_mocap_flight(controller, estimator=None, t_final=3.0):
    """RotorPy's own measured-state path, Environment(...).run(use_mocap=True) with its default
    motion capture and IMU (numpy's global generator seeded), on the 2 m circle: the RMS of the
    true position's distance from the reference over t >= 2 s."""
    traj = ThreeDCircularTraj(radius=np.array([2.0, 2.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))
    start = initial_state(hummingbird, traj.update(0.0))
    vehicle = Multirotor(hummingbird, initial_state=start, control_abstraction="cmd_ctbm")
    env = Environment(vehicle, controller, traj, sim_rate=1000, estimator=estimator)
    np.random.seed(11)
    result = env.run(
        t_final=t_final, terminate=False, use_mocap=True, plot=False, animate_bool=False, verbose=False
    )
    error = np.linalg.norm(result["state"]["x"] - result["flat"]["x"], axis=1)
    return float(np.sqrt(np.mean(error[result["time"] >= 2.0] ** 2)))


def test_the_estimator_option_flies_rotorpys_use_mocap_path_and_the_accelerometer_helps():
    """On Environment(...).run(use_mocap=True) (the default raises a pitch-guard error at 1.45 s
    there, issue 16), HosmController(hummingbird, derivative_source="estimator") tracks the circle
    with an RMS of 2.1 mm over 2-3 s, and with RotorPy's accelerometer fused through ImuFeed
    1.5 mm (measured, seed 11; SE3Control on the same measurements: 125 mm). Bounds: below
    0.2 x SE3Control's 125 mm (the issue's goal), and the accelerometer below the motion capture
    alone: it helps (measured 0.70 x; the specific force with x and y swapped gives 300 x, with
    its sign flipped a thrust-guard error at 1.9 s)."""
    alone = use_mocap_flight(HosmController(hummingbird, derivative_source="estimator"))
    fused = HosmController(
        hummingbird, derivative_source="estimator", estimator={"accelerometer_noise_density": 0.038**2}
    )
    feed = ImuFeed(fused)
    with_imu = use_mocap_flight(fused, feed)
    assert alone < 0.2 * 0.125, alone
    assert with_imu < alone, (with_imu, alone)
    estimate = feed.step(None, None, {"accel": np.array([0.0, 0.0, 9.81])}, None)
    assert estimate["filter_state"].shape == (12,) and estimate["covariance"].shape == (12, 12)
    with pytest.raises(ValueError, match="takes no accelerometer"):
        ImuFeed(HosmController(hummingbird, derivative_source="estimator"))


def test_the_f32_estimator_flies_rotorpys_motion_capture_as_the_f64_one():
    """Controller<f32> with the estimator (issue 17: the controller with the estimator on the
    Crazyflie's single-precision FPU), ``HosmController(..., scalar="f32",
    derivative_source="estimator")``, on motion-capture measurements: RotorPy's own use_mocap=True
    path on the Hummingbird's circle, with and without the accelerometer fused through ImuFeed,
    and the Crazyflie's circle in the sinusoidal wind on SeededMocap (seed 3, 3 s, window 1-3 s):
    the RMS position error within 1 % of the f64 controller's on every flight (issue 17's goal).
    Measured: within 0.02 % on these, and on SeededMocap's 5-s circles (window 2-5 s) of both
    vehicles in still air and in the sinusoid."""
    from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie_params

    from quadflat.studies.rotorpy import metrics, trajectory, wind

    def flights(scalar):
        alone = HosmController(hummingbird, scalar=scalar, derivative_source="estimator")
        fused = HosmController(
            hummingbird,
            scalar=scalar,
            derivative_source="estimator",
            estimator={"accelerometer_noise_density": 0.038**2},
        )
        assert alone.controller.scalar == fused.controller.scalar == scalar
        windy = HosmController(crazyflie_params, scalar=scalar, derivative_source="estimator")
        flight = fly(crazyflie_params, windy, trajectory("circle"), wind("sinusoid"), 3.0, mocap_seed=3)
        assert flight.diverged_at is None, flight.cause
        return [
            use_mocap_flight(alone),
            use_mocap_flight(fused, ImuFeed(fused)),
            metrics(flight, crazyflie_params, 1.0)["rms_norm"],
        ]

    for single, double in zip(flights("f32"), flights("f64")):
        assert abs(single - double) <= 0.01 * double, (single, double)
