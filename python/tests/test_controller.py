"""quadflat.Controller: configuration as a scenario file's [controller] table, bit-for-bit equality
with a Rust closed loop, ControlError."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import PAPER_PARAMS, cargo_example

import quadflat

SAMPLES = 1000


def toml_value(value) -> str:
    # json's rendering of str, float and lists of floats is valid TOML.
    return json.dumps(value)


def toml_table(name: str, table: dict) -> str:
    return f"[{name}]\n" + "".join(f"{k} = {toml_value(v)}\n" for k, v in table.items())


CASES = {
    "feedback, model, no allocation": (
        {"linearization": "feedback", "sample_time": 1e-3, "gains": [50.0, 50.0, 50.0, 10.0]},
        None,
    ),
    "feedback, model, drag model": (
        {
            "linearization": "feedback",
            "sample_time": 1e-3,
            "gains": [50.0, 50.0, 50.0, 10.0],
            "rotor_drag": [0.45, 0.87],
        },
        None,
    ),
    "feedforward, differentiator, quasi-continuous, AR.Drone allocation": (
        {
            "linearization": "feedforward",
            "sample_time": 1e-3,
            "position_law": "quasi_continuous",
            "derivative_source": "differentiator",
            "differentiator_lipschitz": [300.0, 300.0, 300.0, 100.0],
            "gains": [100.0, 100.0, 100.0, 20.0],
        },
        {"preset": "ar_drone_2"},
    ),
    # Controller<f32> (issue 17): its inputs rounded to f32 at the call, its command widened back
    # exactly, on both sides.
    "f32: feedback, differentiator, quasi-continuous": (
        {
            "scalar": "f32",
            "sample_time": 1e-3,
            "position_law": "quasi_continuous",
            "derivative_source": "differentiator",
            "differentiator_lipschitz": [300.0, 300.0, 300.0, 100.0],
            "gains": [50.0, 50.0, 50.0, 10.0],
        },
        None,
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_step_equals_a_rust_closed_loop_bit_for_bit(case, tmp_path):
    """examples/controller_trace runs the closed loop in Rust (plant: model (1), mass and inertia
    +10 %, hover reference from an offset start); the Python controller, configured from the same
    tables, is given the same states and references and must return the same bits."""
    config, actuators = CASES[case]
    scenario = (
        toml_table("controller", config)
        + (toml_table("actuators", actuators) if actuators else "")
        + toml_table(
            "nominal", {"mass": PAPER_PARAMS[0], "gravity": PAPER_PARAMS[1], "inertia": PAPER_PARAMS[2:]}
        )
        + toml_table("plant", {"mass_factor": 1.1, "inertia_factor": 1.1})
        + toml_table("reference", {"kind": "hover", "position": [0.0, 0.0, 1.0], "yaw": 0.5})
        + toml_table(
            "initial_state", {"kind": "explicit", "state": [0.3, -0.2, 0.8, 0.05, -0.05, 0.4] + [0.0] * 6}
        )
        + toml_table("metrics", {"skip": 0.0})
    )
    path = tmp_path / "trace.toml"
    path.write_text(scenario)
    trace = cargo_example("quadsim", "controller_trace", [str(path), str(SAMPLES)])
    assert len(trace) == SAMPLES
    controller = quadflat.Controller(config, PAPER_PARAMS, actuators)
    assert controller.allocation == (actuators is not None)
    controller.reset(0.0, trace[0]["chi"], trace[0]["jet"])
    saturated = 0
    for k, sample in enumerate(trace):
        command = controller.step(sample["t"], np.array(sample["chi"]), sample["jet"])
        got = {
            "u1": command.u1,
            "u2": command.u2,
            "rotor_thrusts": command.rotor_thrusts,
            "z": command.diagnostics.z,
            "sliding": command.diagnostics.sliding,
            "v": command.diagnostics.v,
            "xi": command.diagnostics.xi,
            "xi_dot": command.diagnostics.xi_dot,
            "xi_ddot": command.diagnostics.xi_ddot,
        }
        for key, value in got.items():
            if sample[key] is None:
                assert value is None, (k, key)
                continue
            a = np.asarray(value, dtype=np.float64).view(np.uint64)
            b = np.asarray(sample[key], dtype=np.float64).view(np.uint64)
            assert np.array_equal(a, b), (k, key, value, sample[key])
        assert command.saturated == sample["saturated"], k
        saturated += command.saturated
    # The loop did something: the offset start moved the vehicle.
    assert np.abs(np.array(trace[-1]["chi"][:3]) - np.array(trace[0]["chi"][:3])).max() > 0.05


def test_configuration_errors_are_the_scenario_files():
    for config, message in [
        (
            {"gainz": [1.0, 1.0, 1.0, 1.0]},
            "[controller]: unknown field `gainz`, expected one of `linearization`",
        ),
        (
            {"gains": [1.0, 2.0, 3.0, -4.0]},
            "invalid `controller.gains[3]` = -4: expected a finite number > 0",
        ),
        ({"gains": [1.0, 2.0, 3.0]}, "[controller]: invalid length 3, expected an array of length 4"),
        ({"gains": [1.0, 2.0, 3.0, 4.0, 5.0]}, "[controller]: invalid length 5, expected fewer elements"),
        (
            {"rotor_drag": [0.4, -0.1]},
            "invalid `controller.rotor_drag` = [0.4, -0.1]: expected finite numbers >= 0",
        ),
        (
            {"rotor_drag": 0.4},
            "[controller]: invalid type: floating point `0.4`, expected an array of length 2",
        ),
        ({"linearization": "fb"}, "unknown variant `fb`, expected `feedback` or `feedforward`"),
        ({"feedforward": "snap"}, "unknown variant `snap`, expected `reference` or `reference_rate`"),
        ({"sample_time": "fast"}, 'invalid type: string "fast", expected f64'),
        ({"differentiator_lipschitz": [1.0] * 4}, 'no value unless derivative_source = "differentiator"'),
        ({"gains": {"x": 1.0}}, "[controller]: invalid type: map"),
        ({"gains": [1.0, None, 1.0, 1.0]}, "controller.gains[1]: unsupported value None"),
        ({1: 2}, "controller: keys must be strings"),
        ({"scalar": "f16"}, "unknown variant `f16`, expected `f64` or `f32`"),
    ]:
        with pytest.raises(ValueError) as error:
            quadflat.Controller(config)
        assert message in str(error.value), (config, str(error.value))
    quadflat.Controller({"scalar": "f64"})
    with pytest.raises(ValueError, match=r"invalid `nominal.mass` = 0: expected a finite number > 0"):
        quadflat.Controller(params=[0.0, 9.81, 1e-3, 1e-3, 1e-3])
    with pytest.raises(ValueError, match="params: expected shape"):
        quadflat.Controller(params=[0.5, 9.81])
    with pytest.raises(ValueError, match=r"\[actuators\]: unknown field `foo`"):
        quadflat.Controller(actuators={"preset": "ar_drone_2", "foo": 1.0})
    with pytest.raises(ValueError, match="actuators.arm_length"):
        quadflat.Controller(actuators={"preset": "custom"})


def test_configuration_values_reach_the_controller():
    c = quadflat.Controller(
        {"sample_time": 2e-3, "gains": np.array([10, 20, 30, 4])}, [1.0, 9.8, 1e-2, 2e-2, 3e-2]
    )
    assert c.sample_time == 2e-3 and not c.allocation
    assert c.params.tolist() == [1.0, 9.8, 1e-2, 2e-2, 3e-2]
    assert "gains: [10.0, 20.0, 30.0, 4.0]" in repr(c)
    assert "sample_time: 0.0001" in repr(quadflat.Controller())  # the paper's default
    assert "feedforward: Reference," in repr(quadflat.Controller())  # Eq. (10)
    assert "feedforward: ReferenceRate," in repr(quadflat.Controller({"feedforward": "reference_rate"}))


def hover(params=PAPER_PARAMS):
    jet = np.zeros(18)
    jet[10] = 1.0
    chi = quadflat.flat_to_state(jet, params)["chi"]
    return chi, jet


def test_control_errors_carry_the_rust_text_and_leave_the_state_unchanged():
    c = quadflat.Controller({"sample_time": 1e-3})
    chi, jet = hover()
    with pytest.raises(quadflat.ControlError, match="controller stepped before reset"):
        c.step(0.0, chi, jet)
    c.reset(0.0, chi, jet)
    tilted = chi.copy()
    tilted[3] = 1.55
    with pytest.raises(quadflat.ControlError, match=r"State Roll angle 88\.808° is outside ±85\.000°"):
        c.step(0.0, tilted, jet)
    bad = chi.copy()
    bad[0] = np.nan
    with pytest.raises(quadflat.ControlError, match="non-finite state"):
        c.step(0.0, bad, jet)
    falling = jet.copy()
    falling[12] = -9.81
    with pytest.raises(quadflat.ControlError, match="Reference thrust 0 N is not above the minimum"):
        c.step(0.0, chi, falling)
    with pytest.raises(quadflat.ControlError, match="non-finite t"):
        c.step(float("nan"), chi, jet)
    assert issubclass(quadflat.ControlError, RuntimeError)
    # Nothing above changed the controller: the next step is a fresh controller's first.
    fresh = quadflat.Controller({"sample_time": 1e-3})
    fresh.reset(0.0, chi, jet)
    offset = chi.copy()
    offset[0] += 0.1
    a, b = c.step(0.0, offset, jet), fresh.step(0.0, offset, jet)
    assert a.u1 == b.u1 and a.u2.tolist() == b.u2.tolist()


def test_shape_errors_are_value_errors():
    c = quadflat.Controller()
    chi, jet = hover()
    with pytest.raises(ValueError, match=r"chi: expected shape \(12,\), got \(11,\)"):
        c.reset(0.0, chi[:11], jet)
    with pytest.raises(ValueError, match=r"jet: expected shape \(18,\), got \(2, 18\)"):
        c.reset(0.0, chi, np.stack([jet, jet]))
    with pytest.raises(TypeError):
        c.step("now", chi, jet)


def test_command_without_allocation_has_no_rotor_thrusts():
    c = quadflat.Controller({"sample_time": 1e-3})
    chi, jet = hover()
    c.reset(0.0, chi, jet)
    command = c.step(0.0, chi, jet)
    assert command.rotor_thrusts is None and not command.saturated
    assert command.u1 == pytest.approx(0.5 * 9.81, rel=1e-15)
    assert command.diagnostics.sliding.shape == (4, 4) and command.diagnostics.z.shape == (14,)


def test_the_estimator_option_its_keys_estimate_and_accelerometer():
    """derivative_source = "estimator" through the one schema: its keys written back (q derived
    from the default U = 20 m/s^4), the estimate before and after a step (a hover measured 1 cm
    high: p^ moves from the reset's measurement towards the new one, never past it), the same in
    Controller<f32>, and the accelerometer refused without one configured or with a non-finite
    value."""
    plain = quadflat.Controller({"sample_time": 1e-3, "derivative_source": "estimator"})
    table = plain.explicit_config()
    assert table["derivative_source"] == "estimator"
    assert table["estimator"]["position_noise_density"] == 5e-4
    assert table["estimator"]["disturbance_density"] > 0
    assert "accelerometer_noise_density" not in table["estimator"]
    assert quadflat.Controller(table).explicit_config() == table
    assert plain.estimate() is None
    chi, jet = hover()
    plain.reset(0.0, chi, jet)
    e = plain.estimate()
    assert set(e) == {"position", "velocity", "disturbance", "disturbance_rate", "covariance"}
    np.testing.assert_array_equal(e["position"], chi[:3])
    assert e["covariance"].shape == (4, 4)
    np.testing.assert_array_equal(e["covariance"], e["covariance"].T)
    with pytest.raises(quadflat.ControlError, match="without an estimator with an accelerometer"):
        plain.accelerometer([0.0, 0.0, 9.81])
    plain.step(0.0, chi, jet)  # the reset's sample: nothing new
    high = chi.copy()
    high[2] += 0.01
    plain.step(1e-3, high, jet)
    z = plain.estimate()["position"][2]
    assert chi[2] < z < high[2], z
    fused = quadflat.Controller(
        {
            "sample_time": 1e-3,
            "derivative_source": "estimator",
            "estimator": {"accelerometer_noise_density": 1.444e-3},
        }
    )
    fused.reset(0.0, chi, jet)
    fused.accelerometer([0.0, 0.0, 9.81])
    with pytest.raises(quadflat.ControlError, match="non-finite accelerometer"):
        fused.accelerometer([0.0, np.nan, 9.81])
    with pytest.raises(ValueError, match=r"f: expected shape \(3,\)"):
        fused.accelerometer([0.0, 9.81])
    with pytest.raises(ValueError, match="controller.estimator"):
        quadflat.Controller({"estimator": {}})
    # Controller<f32> runs the same estimator in f32: its estimate widened to f64, the reset's
    # measurement rounded to f32, the step's p^ between the two measurements as in f64 and
    # within f32's rounding of the f64 one (the covariance, from P-infinity rounded once, too).
    single = quadflat.Controller({"scalar": "f32", "sample_time": 1e-3, "derivative_source": "estimator"})
    single.reset(0.0, chi, jet)
    np.testing.assert_array_equal(single.estimate()["position"], chi[:3].astype(np.float32))
    single.step(0.0, chi, jet)
    single.step(1e-3, high, jet)
    e32 = single.estimate()
    assert e32["position"].dtype == np.float64
    assert chi[2] < e32["position"][2] < high[2]
    assert e32["position"][2] == pytest.approx(z, rel=1e-6)
    # The covariance relative to its diagonal's scale, |dP_ij| / sqrt(P_ii P_jj) (the reset's p-d
    # and p-r cross terms start at 0 and are small after one step: f32 rounds them relative to
    # P's scale, not their own; measured 7e-8, elementwise 8e-5 on those two).
    p64, p32 = plain.estimate()["covariance"], e32["covariance"]
    scale = np.sqrt(np.outer(np.diag(p64), np.diag(p64)))
    assert np.max(np.abs(p32 - p64) / scale) < 1e-5
    with pytest.raises(ValueError, match="unknown field"):
        quadflat.Controller({"derivative_source": "estimator", "estimator": {"density": 1.0}})
