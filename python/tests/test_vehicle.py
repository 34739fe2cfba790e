"""quadflat.Vehicle, the vehicle description of the one schema (quad_controller::Vehicle), and
its reading from RotorPy's quad_params: one crossing to Rust, every key required or defaulted as
RotorPy does, every error a ValueError naming the key."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird

import quadflat
from quadflat.design import DEFAULTS, design_config
from quadflat.rotorpy import HosmController, vehicle_from_rotorpy


def test_rotorpy_keys_reach_the_description():
    v = quadflat.Vehicle.from_rotorpy(crazyflie)
    assert v.to_dict() == vehicle_from_rotorpy(crazyflie).to_dict()
    keys = v.to_dict()
    assert keys["mass"] == crazyflie["mass"] and keys["motor_time_constant"] == crazyflie["tau_m"]
    assert keys["thrust_curve"] == [crazyflie["k_eta"], 0.0]
    assert keys["rotor_drag"] == [crazyflie["k_d"], crazyflie["k_z"]]
    np.testing.assert_array_equal(keys["rotor_positions"], list(crazyflie["rotor_pos"].values()))
    # RotorPy has one motor time constant: spin-down takes it, and the description says so.
    assert v.defaults == {"motor_time_constant_down": crazyflie["tau_m"]}
    # The hover speed solves 4 k_eta w^2 = m g.
    assert 4 * crazyflie["k_eta"] * v.hover_speed**2 == pytest.approx(crazyflie["mass"] * 9.81, rel=1e-14)
    # The allocation's yaw row is RotorPy's k_m / k_eta times the spin direction.
    ratio = crazyflie["k_m"] / crazyflie["k_eta"]
    np.testing.assert_array_equal(v.allocation[3], ratio * np.asarray(crazyflie["rotor_directions"], float))


@pytest.mark.parametrize("key", ["mass", "Ixx", "k_eta", "k_m", "rotor_speed_max", "tau_m", "rotor_pos"])
def test_a_missing_rotorpy_key_is_a_value_error_naming_it(key):
    params = copy.deepcopy(hummingbird)
    del params[key]
    with pytest.raises(ValueError, match=key):
        vehicle_from_rotorpy(params)
    with pytest.raises(ValueError, match=key):
        HosmController(params)


def test_rotor_drag_defaults_to_none_as_in_rotorpy_and_is_reported():
    params = {k: v for k, v in hummingbird.items() if k not in ("k_d", "k_z")}
    v = vehicle_from_rotorpy(params)
    assert v.rotor_drag == (0.0, 0.0)
    assert v.defaults["rotor_drag"] == 0.0


@pytest.mark.parametrize(
    "edit, message",
    [
        ({"mass": 0.0}, "mass = 0: expected a finite value > 0"),
        ({"rotor_directions": [1, -1, 1, 0]}, r"rotor_directions = 0: expected \+1 or -1"),
        ({"rotor_speed_range": [100.0, 50.0]}, "rotor_speed_range"),
        ({"mass": 10.0}, "hover thrust per rotor"),
        ({"thrust_curve": [2.3e-8]}, "invalid length 1"),
        ({"wings": 2}, "unknown field `wings`"),
    ],
)
def test_bad_vehicle_keys_are_value_errors_naming_them(edit, message):
    keys = dict(vehicle_from_rotorpy(crazyflie).to_dict(), **edit)
    with pytest.raises(ValueError, match=message):
        quadflat.Vehicle(**keys)


def test_the_rule_needs_a_vehicle_and_takes_no_params_beside_it():
    vehicle = vehicle_from_rotorpy(crazyflie)
    with pytest.raises(ValueError, match="a \\[vehicle\\] table"):
        quadflat.Controller({"design": "authority"})
    with pytest.raises(ValueError, match="not both"):
        quadflat.Controller({"design": "authority"}, params=vehicle.params, vehicle=vehicle)
    with pytest.raises(ValueError, match="no \\[vehicle\\] table unless"):
        quadflat.Controller({"sample_time": 1e-3}, vehicle=vehicle)
    # A dict of the description's keys works as the Vehicle does.
    a = quadflat.Controller({"design": "authority"}, vehicle=vehicle).explicit_config()
    b = quadflat.Controller({"design": "authority"}, vehicle=vehicle.to_dict()).explicit_config()
    assert a == b == design_config(crazyflie)


def test_defaults_are_the_schemas_and_each_is_documented():
    """DEFAULTS comes from Rust (DesignRule::DEFAULT through the schema); every option is named
    in design_config's docstring, and none is silently accepted without the rule."""
    assert DEFAULTS["sample_time"] == 1e-3 and DEFAULTS["position_law"] == "quasi_continuous"
    for key in DEFAULTS:
        assert f"``{key}``" in design_config.__doc__, key
    for key in ("authority_fraction", "snap_bound", "model"):
        with pytest.raises(ValueError, match=f"controller.{key}"):
            quadflat.Controller({key: DEFAULTS[key]})


def test_none_leaves_a_key_unset_and_deep_values_are_refused():
    assert design_config(crazyflie, disturbance_bandwidth=None) == design_config(crazyflie)
    loop: list = []
    loop.append(loop)
    with pytest.raises(ValueError, match="nested deeper"):
        quadflat.Controller({"gains": loop})
    deep: dict = {}
    node = deep
    for _ in range(100):
        node["a"] = {}
        node = node["a"]
    with pytest.raises(ValueError, match="nested deeper"):
        quadflat.Controller(deep)
