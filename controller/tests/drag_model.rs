//! The controller with a drag model (`ControllerConfig::nominal_drag`): reset and step evaluate
//! the `drag_*` maps (the extension starts at the drag model's thrust, the feedback law's z is
//! the drag inverse map's), and at zero drag every command equals the paper model's bit for bit
//! (the drag maps reduce to the paper's exactly, `tests/drag_maps_derivatives.rs`).
use quad_controller::{Controller, ControllerConfig, Linearization, RotorDrag};
use quadflat::maps;
use quadflat::trajectory::Helix;

mod support;

const DRAG: RotorDrag = RotorDrag {
    horizontal: 0.45,
    vertical: 0.1,
};

/// On the moving helix (|q̇*| ≈ 2.5 m/s, so the drag terms are not zero), 1 cm off in x.
fn point(t: f64) -> ([f64; 12], [f64; 18]) {
    let reference = Helix::PAPER.jet(t);
    let params = ControllerConfig::paper(Linearization::Feedback)
        .nominal
        .to_array();
    let mut chi = maps::drag_flat_to_state(&reference, &params, &DRAG.to_array()).chi;
    chi[0] += 0.01;
    (chi, reference)
}

#[test]
fn reset_and_step_use_the_drag_maps() {
    let t = 7.0;
    let (chi, reference) = point(t);
    for mut config in support::paper_configs() {
        config.nominal_drag = Some(DRAG);
        let params = config.nominal.to_array();
        let mut controller = Controller::new(config).unwrap();
        controller.reset(t, &chi, &reference).unwrap();
        let command = controller.step(t, &chi, &reference).unwrap();
        let feedforward = maps::drag_flat_to_input(&reference, &params, &DRAG.to_array());
        let paper = maps::flat_to_input(&reference, &params);
        // The thrust is ξ, which reset set to the drag model's u1* (not the paper's).
        assert_eq!(command.u1, feedforward.u1, "{config:?}");
        assert_eq!(command.diagnostics.xi_dot, feedforward.u1_dot);
        assert!((feedforward.u1 - paper.u1).abs() > 1e-3);
        let d = &command.diagnostics;
        let law = maps::drag_linearizing_law(&d.z, &d.v, &params, &DRAG.to_array());
        assert_eq!((d.xi_ddot, command.u2), (law.xi_ddot, law.u2));
        if config.linearization == Linearization::Feedback {
            let z = maps::drag_state_to_flat(&chi, d.xi, d.xi_dot, &params, &DRAG.to_array()).z;
            assert_eq!(d.z, z);
        }
    }
}

#[test]
fn zero_drag_flies_the_papers_controller_bit_for_bit() {
    let zero = RotorDrag {
        horizontal: 0.0,
        vertical: 0.0,
    };
    let mut compared = 0;
    for config in support::paper_configs() {
        let mut paper = Controller::new(config).unwrap();
        let mut variant = Controller::new(ControllerConfig {
            nominal_drag: Some(zero),
            ..config
        })
        .unwrap();
        let (chi, reference) = point(6.0);
        paper.reset(6.0, &chi, &reference).unwrap();
        variant.reset(6.0, &chi, &reference).unwrap();
        for k in 0..20 {
            let t = 6.0 + f64::from(k) * config.sample_time;
            let (chi, reference) = point(t);
            let (a, b) = (
                paper.step(t, &chi, &reference).unwrap(),
                variant.step(t, &chi, &reference).unwrap(),
            );
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{config:?} k = {k}");
            compared += 1;
        }
    }
    // Two linearizations × three derivative sources × 20 steps.
    assert_eq!(compared, 120);
}
