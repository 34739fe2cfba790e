//! Issue 20: the reference against the design's bounds (`Controller::check_reference`, the
//! command's `reference_excess`) and the extension kept within the rotors' thrust range.
use quad_controller::{
    design, Bound, ControlError, Controller, DesignRule, Params, VehicleAuthority,
};
use quadflat::maps::{self, layout::jet};

/// A 1 kg vehicle (g = 10) with a 4 × [0, 5] N rotor range: hover 2.5 N per rotor, margin 2.5 N,
/// torque authority 0.25 N m per axis (arm 0.1 m per unit margin).
fn vehicle() -> VehicleAuthority {
    VehicleAuthority {
        params: Params {
            mass: 1.0,
            gravity: 10.0,
            inertia: [0.01, 0.01, 0.02],
        },
        torque: [0.25, 0.25, 0.25],
        motor_time_constant: 0.0,
        rotor_thrust: Some([0.0, 5.0]),
    }
}

fn hover_jet() -> [f64; jet::LEN] {
    let mut j = [0.0; jet::LEN];
    j[jet::Z] = 1.0;
    j
}

#[test]
fn a_reference_beyond_the_bounds_is_refused_by_the_check_and_reported_by_the_step() {
    let config = design(&vehicle(), &DesignRule::DEFAULT).unwrap();
    let bounds = config.reference_bounds.unwrap();
    let mut controller = Controller::new(config).unwrap();
    let params = config.nominal.to_array();
    let hover = hover_jet();
    assert_eq!(controller.check_reference(&hover), Ok(()));
    // A snap just above what the design covers (A + snap_bound).
    let mut snappy = hover;
    snappy[jet::Y_D4] = 1.01 * bounds.snap;
    match controller.check_reference(&snappy) {
        Err(ControlError::ReferenceBeyondBounds(e)) => {
            assert_eq!(e.bound, Bound::Snap(1));
            assert_eq!((e.value, e.limit), (snappy[jet::Y_D4], bounds.snap));
        }
        other => panic!("{other:?}"),
    }
    // 3 g up: 30 N of collective thrust, 7.5 N per rotor, beyond the 5 N rotors.
    let mut climbing = hover;
    climbing[jet::Z_D2] = 20.0;
    match controller.check_reference(&climbing) {
        Err(ControlError::ReferenceBeyondBounds(e)) => {
            assert_eq!((e.bound, e.value, e.limit), (Bound::Thrust, 30.0, 20.0))
        }
        other => panic!("{other:?}"),
    }
    // The step flies either, and says so.
    let state = maps::flat_to_state(&hover, &params).chi;
    controller.reset(0.0, &state, &hover).unwrap();
    assert_eq!(
        controller
            .step(0.0, &state, &hover)
            .unwrap()
            .reference_excess,
        None
    );
    let command = controller.step(1e-3, &state, &snappy).unwrap();
    assert_eq!(command.reference_excess.unwrap().bound, Bound::Snap(1));
    assert!(command.u1.is_finite());
}

/// A reference asking more than the rotors' collective range while the vehicle does not follow
/// (the sliding variables keep asking for more thrust): ξ, the thrust command, stops at the 20 N
/// the rotors can give instead of integrating towards what they cannot (unbounded: 179 N after
/// 3 s, measured).
#[test]
fn the_extension_stays_within_the_thrust_range() {
    let config = design(&vehicle(), &DesignRule::DEFAULT).unwrap();
    assert_eq!(config.thrust_range, Some([0.0, 20.0]));
    let params = config.nominal.to_array();
    let mut bounded = Controller::new(config).unwrap();
    let mut unbounded = Controller::new(quad_controller::ControllerConfig {
        thrust_range: None,
        ..config
    })
    .unwrap();
    let hover = hover_jet();
    let state = maps::flat_to_state(&hover, &params).chi;
    let mut climbing = hover;
    climbing[jet::Z_D2] = 20.0;
    let mut high = [0.0_f64; 2];
    for (i, c) in [&mut bounded, &mut unbounded].into_iter().enumerate() {
        c.reset(0.0, &state, &hover).unwrap();
        for k in 0..3000 {
            let command = c.step(k as f64 * 1e-3, &state, &climbing).unwrap();
            high[i] = high[i].max(command.u1);
            assert_eq!(command.diagnostics.xi, command.u1);
        }
    }
    assert_eq!(high[0], 20.0);
    assert!(high[1] > 25.0, "{high:?}");
}
