//! `Controller::step_into` (the command written into the caller's buffer) gives exactly what
//! `Controller::step` returns (which writes into a zeroed one), whatever the buffer held before:
//! every field is written.
use quad_controller::{AllocationConfig, Command, Controller, ControllerConfig};
use quadflat::{maps, model::Params};

mod support;

#[test]
fn step_into_a_dirty_buffer_equals_step() {
    // A hover at (0, 0, 1), ψ = 0.3, measured 1 cm / 10 mrad off, so no signal is zero.
    let mut reference = [0.0; 18];
    reference[10] = 1.0;
    reference[15] = 0.3;
    let mut chi = maps::flat_to_state(&reference, &Params::PAPER.to_array()).chi;
    chi[0] += 0.01;
    chi[3] += 0.01;
    // Tight rotor limits: the allocation clips, so `rotor_thrusts` and `saturated` are set.
    let tight = AllocationConfig {
        arm_length: 8.84e-2,
        yaw_moment_coefficient: 0.1,
        min_rotor_thrust: 0.0,
        max_rotor_thrust: 1.3,
    };
    let mut compared = 0;
    for config in support::paper_configs() {
        for allocation in [None, Some(tight)] {
            let c = ControllerConfig {
                allocation,
                ..config
            };
            let mut a = Controller::new(c).unwrap();
            a.reset(0.0, &chi, &reference).unwrap();
            let mut b = a.clone();
            let mut buffer = Command {
                u1: f64::NAN,
                u2: [f64::NAN; 3],
                rotor_thrusts: Some([f64::NAN; 4]),
                saturated: true,
                reference_excess: Some(quad_controller::ReferenceExcess {
                    bound: quad_controller::Bound::Thrust,
                    value: f64::NAN,
                    limit: f64::NAN,
                }),
                diagnostics: Default::default(),
            };
            buffer.diagnostics.z = [f64::NAN; 14];
            buffer.diagnostics.sliding = [[f64::NAN; 4]; 4];
            buffer.diagnostics.v = [f64::NAN; 4];
            buffer.diagnostics.xi = f64::NAN;
            buffer.diagnostics.xi_dot = f64::NAN;
            buffer.diagnostics.xi_ddot = f64::NAN;
            for k in 0..5 {
                let t = k as f64 * c.sample_time;
                let expected = a.step(t, &chi, &reference).unwrap();
                b.step_into(t, &chi, &reference, &mut buffer).unwrap();
                assert_eq!(buffer, expected, "{c:?} k = {k}");
                compared += 1;
            }
        }
    }
    // Two linearizations × three derivative sources × two allocations × 5 steps.
    assert_eq!(compared, 60);
}
