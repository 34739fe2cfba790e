//! Short closed-loop runs: tracking on a hover, divergence reported with its cause (the
//! campaign's determinism is tested in `campaign.rs`).

use quad_controller::Controller;
use quadflat::maps::layout::{chi, jet};
use quadsim::plant::{Plant, PlantTerms};
use quadsim::run::{simulate, DivergenceCause};
use quadsim::scenario;

/// Issue 8 in quadsim: the paper's smooth helix (5 m radius) on model (1) plus linear rotor drag
/// (0.45 1/s in x, y: RotorPy's Hummingbird, 4 ω_hover k_d / m) and a 5 ms motor lag, Ts = 1 ms,
/// γ = 50. With the model-based sliding variables (the paper's reading) the drag biases s̈ and
/// the error is metres; with Levant's differentiator on the measured positions the same gains
/// track to micrometres (measured: 1.39 m vs 1.3e-5 m RMS in x; 1e-9 m without drag and lag).
fn drag_and_lag_scenario(derivatives: &str) -> scenario::Scenario {
    drag_scenario(derivatives, 0.005)
}

/// [`drag_and_lag_scenario`] with the motor time constant `lag` [s] (0: drag only) and the
/// `[controller]` lines `derivatives`.
fn drag_scenario(derivatives: &str, lag: f64) -> scenario::Scenario {
    drag_scenario_with(derivatives, lag, "")
}

/// [`drag_scenario`] with the tables `tables` after the others (e.g. `[sensors]`).
fn drag_scenario_with(derivatives: &str, lag: f64, tables: &str) -> scenario::Scenario {
    scenario::parse(
        &format!(
            r#"
            [simulation]
            end_time = 15.0
            [controller]
            sample_time = 1e-3
            gains = [50.0, 50.0, 50.0, 1.0]
            {derivatives}
            [reference]
            kind = "smooth_helix"
            start = [0.0, 0.0, 0.0]
            blend_start = 0.2
            [reference.helix]
            start_time = 5.0
            radius = 5.0
            [plant]
            rotor_drag = [0.45, 0.45, 0.0]
            motor_time_constant = {lag}
            [metrics]
            skip = 10.0
            {tables}
            "#
        ),
        "drag_and_lag",
    )
    .unwrap()
}

#[test]
fn with_rotor_drag_and_motor_lag_the_differentiator_converges_where_the_model_does_not() {
    let plain = simulate(&drag_and_lag_scenario("")).unwrap();
    let remedy = simulate(&drag_and_lag_scenario(
        "derivative_source = \"differentiator\"\ndifferentiator_lipschitz = [100.0, 100.0, 100.0, 2.0]",
    ))
    .unwrap();
    assert!(remedy.divergence.is_none(), "{:?}", remedy.divergence);
    let m = remedy.metrics.expect("completed");
    for (axis, e) in [("x", m.max_abs.x), ("y", m.max_abs.y), ("z", m.max_abs.z)] {
        assert!(e < 1e-3, "differentiator, {axis}: max error {e} m");
    }
    // The plain design either diverges or misses by more than 0.2 m.
    if let Some(p) = plain.metrics {
        assert!(p.max_abs.x > 0.2 && p.max_abs.y > 0.2, "{:?}", p.max_abs);
    }
}

/// The controller's model given the plant's drag (`[controller] rotor_drag = [0.45, 0.0]`, the
/// plant's dx = dy = 0.45 1/s, dz = 0): the model-based sliding variables are exact again but
/// for the 5 ms motor lag, and the plain design's 1.3 m become 9e-7 m (measured max |error| in
/// x over the last 5 s; 2e-7 m RMS). Bound 1e-5 m: the lag's residual with a 10× margin, while
/// the drag left out (1.3 m) or half of it would exceed it by orders of magnitude.
#[test]
fn with_the_plants_drag_in_the_model_the_model_based_design_converges_despite_the_lag() {
    let modelled = simulate(&drag_and_lag_scenario("rotor_drag = [0.45, 0.0]")).unwrap();
    assert!(modelled.divergence.is_none(), "{:?}", modelled.divergence);
    let m = modelled.metrics.expect("completed");
    for (axis, e) in [("x", m.max_abs.x), ("y", m.max_abs.y), ("z", m.max_abs.z)] {
        assert!(e < 1e-5, "drag model, {axis}: max error {e} m");
    }
}

/// Drag only (no lag): with the plant's drag in the model the loop is exact, and the error is
/// the sampling floor of the nominal loop (measured max 5.7e-9 m in x, as model (1) without
/// drag at the same Ts and gains). The same controller on a plant whose drag has the opposite
/// sign — what a sign error in the drag term of the maps would fly — misses by more than 0.1 m
/// (measured: it does not even complete; the helix's 5 m/s with the drag pushing instead of
/// damping take the loop out of the maps' domain).
#[test]
fn on_a_drag_only_plant_the_drag_model_tracks_at_the_sampling_floor_and_a_flipped_sign_fails() {
    let scenario = drag_scenario("rotor_drag = [0.45, 0.0]", 0.0);
    let exact = simulate(&scenario).unwrap();
    assert!(exact.divergence.is_none(), "{:?}", exact.divergence);
    let m = exact.metrics.expect("completed");
    for (axis, e) in [("x", m.max_abs.x), ("y", m.max_abs.y), ("z", m.max_abs.z)] {
        assert!(
            e < 1e-7,
            "drag model on its own plant, {axis}: max error {e} m"
        );
    }
    let flipped = PlantTerms {
        rotor_drag: scenario.plant_terms().rotor_drag.map(|d| -d),
        ..*scenario.plant_terms()
    };
    let worst = |terms: PlantTerms| {
        max_position_error_after(&scenario, *scenario.controller(), terms, 10.0)
    };
    let same_sign = worst(*scenario.plant_terms());
    let opposite_sign = worst(flipped);
    println!("drag model: same sign {same_sign:e} m, opposite sign {opposite_sign:e} m");
    // The loop below is `simulate`'s (same plant step, same controller calls).
    assert!(same_sign < 1e-7, "{same_sign}");
    assert!(
        opposite_sign > 1e-1,
        "flipped drag sign: only {opposite_sign} m"
    );
}

/// The controller `config` flying the scenario's plant with the terms `terms` (which may be
/// ones a scenario file refuses, e.g. a negative drag) from its initial state; the largest
/// |position error| on any axis from `skip` seconds on (infinite if the controller refuses).
fn max_position_error_after(
    scenario: &scenario::Scenario,
    config: quad_controller::ControllerConfig,
    terms: PlantTerms,
    skip: f64,
) -> f64 {
    let ts = config.sample_time;
    let plant = Plant {
        params: *scenario.plant(),
        disturbance: None,
        terms,
    };
    let mut controller = Controller::new(config).unwrap();
    let mut chi = quadsim::run::initial_state(scenario);
    controller
        .reset(0.0, &chi, &scenario.reference().jet(0.0))
        .unwrap();
    let steps = (scenario.end_time() / ts).round() as u64;
    let mut worst = 0.0f64;
    for k in 0..steps {
        let t = k as f64 * ts;
        let jet = scenario.reference().jet(t);
        if t >= skip {
            for (state, reference) in [(chi::X, jet::X), (chi::Y, jet::Y), (chi::Z, jet::Z)] {
                worst = worst.max((chi[state] - jet[reference]).abs());
            }
        }
        let Ok(command) = controller.step(t, &chi, &jet) else {
            return f64::INFINITY;
        };
        plant.advance(
            t,
            &mut chi,
            command.u1,
            &command.u2,
            ts,
            scenario.substeps(),
        );
        if !chi.iter().all(|x| x.is_finite()) {
            return f64::INFINITY;
        }
    }
    worst
}

#[test]
fn hover_from_an_offset_converges() {
    // 0.3 m / 0.2 m / 0.2 m / 0.1 rad initial offsets, nominal plant, 5 s at Ts = 1e-4.
    let s = scenario::parse(
        r#"
        [simulation]
        end_time = 5.0
        [reference]
        kind = "hover"
        position = [0.0, 0.0, 1.0]
        yaw = 0.5
        [initial_state]
        kind = "explicit"
        state = [0.3, -0.2, 0.8, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        [metrics]
        skip = 4.5
        "#,
        "hover_test",
    )
    .unwrap();
    let o = simulate(&s).unwrap();
    assert!(o.divergence.is_none(), "{:?}", o.divergence);
    let first = o.samples.first().unwrap();
    let last = o.samples.last().unwrap();
    assert!(first.error[0].abs() > 0.29);
    // The offsets of 0.1–0.3 m shrink by more than 300× within 5 s (measured: x is 5e-4 at
    // 4.5 s and still decreasing); a controller sign or scaling error would not get there.
    for (axis, e) in last.error.iter().enumerate() {
        assert!(e.abs() < 1e-3, "axis {axis}: final error {e}");
    }
    let m = o.metrics.expect("a completed run has indexes");
    assert!(m.max_abs.x < 1e-3, "{:?}", m.max_abs);
}

#[test]
fn a_plant_far_heavier_than_the_model_diverges_with_the_cause() {
    // The controller accepts its configuration, but the plant is 10× heavier: it cannot hold
    // altitude and falls; the run must end at the error bound on z, with the data kept.
    let s = scenario::parse(
        r#"
        [simulation]
        end_time = 5.0
        [reference]
        kind = "hover"
        position = [0.0, 0.0, 1.0]
        [plant]
        mass_factor = 10.0
        [divergence]
        max_position_error = 0.5
        [metrics]
        skip = 1.0
        "#,
        "heavy",
    )
    .unwrap();
    let o = simulate(&s).unwrap();
    let d = o.divergence.expect("must diverge");
    match d.cause {
        DivergenceCause::ErrorBound { axis, error } => {
            assert_eq!(axis, "z");
            assert!(error < -0.5, "{error}");
        }
        other => panic!("unexpected cause {other:?}"),
    }
    // Falling 0.5 m with a thrust deficit needs a fraction of a second, not the whole run.
    assert!(d.time > 0.05 && d.time < 2.0, "{}", d.time);
    assert!(!o.samples.is_empty());
    assert!(o.samples.last().unwrap().t <= d.time);
    // The window (from 1 s) was cut short: no indexes rather than a misleading partial sum.
    assert!(o.metrics.is_none(), "{:?}", o.metrics);
}

/// The disturbance observer (`ControllerConfig::disturbance_bandwidth`, quad_controller's
/// `observer`): hover at 1 m on a plant 10 % heavier than the controller's model, model-based
/// sliding variables, γ = 50, Ts = 1 ms. The unmodelled 0.89 m/s² (g · 0.1 / 1.1) is a bias of
/// the model's s̈, and the plain design settles 1.55 m off (measured; the equilibrium of cause 1
/// in docs/ROTORPY_DESIGN.md); with the observer's estimate added to s̈ (ω = 5 rad/s) it holds
/// the hover to 3e-10 m (measured, from t = 10 s). Bounds: 0.5 m and 1e-6 m; an observer of
/// the wrong sign or not reaching s̈ would leave the metre.
#[test]
fn the_disturbance_observer_removes_a_constant_bias_of_the_model_based_design() {
    let scenario = scenario::parse(
        r#"
        [simulation]
        end_time = 15.0
        [controller]
        sample_time = 1e-3
        gains = [50.0, 50.0, 50.0, 1.0]
        [reference]
        kind = "hover"
        position = [0.0, 0.0, 1.0]
        yaw = 0.0
        [plant]
        mass_factor = 1.1
        "#,
        "heavier",
    )
    .unwrap();
    let terms = *scenario.plant_terms();
    let plain = max_position_error_after(&scenario, *scenario.controller(), terms, 10.0);
    let config = quad_controller::ControllerConfig {
        disturbance_bandwidth: Some(5.0),
        ..*scenario.controller()
    };
    let observed = max_position_error_after(&scenario, config, terms, 10.0);
    assert!(plain > 0.5, "{plain}");
    assert!(observed < 1e-6, "{observed}");
}

/// `scenarios/aggressive_step.toml` with the `--set` overrides `overrides`.
fn aggressive_step(overrides: &[&str]) -> Result<scenario::Scenario, scenario::ScenarioError> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/aggressive_step.toml"
    ))
    .unwrap();
    let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
    scenario::parse_with_overrides(&text, "aggressive_step", &overrides)
}

/// Issue 20 in quadsim: the 1-s, 0.5 m step in x and z on a Crazyflie-like vehicle with 72 ms
/// motors and rotor drag. The design rule with its motor-lag compensation tracks it to
/// centimetres (measured: 26 mm max); without the compensation (the same rule otherwise, its
/// amplitude then lag-bound at 1.5 mm / τ⁴ = 56 m/s⁴) the applied snap lags the law's by the
/// 72 ms, a lag times the reference's rate of snap far beyond 56 m/s⁴, and x runs away after the
/// step (measured: 10.6 m) — the mechanism of RotorPy's divergence, without RotorPy. So the
/// uncompensated rule refuses the step before flying (the lag bound of
/// `quad_controller::feasibility`: (τ_m + Ts) |x*⁽⁵⁾| = 0.073 · 7484 = 546 m/s⁴ over the first
/// sample of the degree-9 profile, against A = 1.5e-3 / 0.072⁴ = 55.8 m/s⁴), and flies it only
/// when told to (`[controller] preflight = false`), into that divergence.
#[test]
fn the_aggressive_step_needs_the_lag_compensation() {
    let compensated = aggressive_step(&[]).unwrap();
    let lag = compensated
        .controller()
        .motor_lag
        .expect("the rule compensates 72 ms");
    // Rule step 2: τ_c⁵ = lag_accuracy τ / (0.15 g τ_x / I_x), the roll torque of the X layout
    // at the upper hover margin, τ_x = 4 d (F_max − F_h), d the arm's y.
    // RotorPy's arm factor as its file writes it (scenarios/aggressive_step.toml's positions).
    #[allow(clippy::approx_constant)]
    let arm = 0.043 * 0.707_106_781_18;
    let torque = 4.0 * arm * (2.3e-8 * 2500.0 * 2500.0 - 0.03 * 9.81 / 4.0);
    let snap: f64 = 9.81 * torque / 1.43e-5;
    let expected = (1.5e-3 * 0.072 / (0.15 * snap)).powf(0.2);
    approx::assert_relative_eq!(
        lag.compensated_time_constant,
        expected,
        max_relative = 1e-12
    );
    assert_eq!(lag.time_constant, 0.072);
    let run = simulate(&compensated).unwrap();
    assert!(run.divergence.is_none(), "{:?}", run.divergence);
    let m = run.metrics.expect("completed");
    for (axis, e) in [("x", m.max_abs.x), ("z", m.max_abs.z)] {
        assert!(e < 0.05, "compensated, {axis}: max error {e} m");
    }
    let refused = aggressive_step(&["controller.lag_compensation=false"]).unwrap_err();
    let text = refused.to_string();
    let scenario::ScenarioError::Override { source, .. } = refused else {
        panic!("{text}");
    };
    let scenario::ScenarioError::Reference(r) = *source else {
        panic!("{text}");
    };
    let quad_controller::ControlError::ReferenceBeyondBounds(e) = r.error else {
        panic!("{text}");
    };
    assert_eq!(e.bound, quad_controller::Bound::Lag(0), "{text}");
    assert!((r.t - 0.501).abs() < 1e-12, "{text}");
    approx::assert_relative_eq!(e.value, 0.073 * 7484.4, max_relative = 1e-3);
    approx::assert_relative_eq!(e.limit, 1.5e-3 / 0.072f64.powi(4), max_relative = 1e-12);
    let uncompensated = aggressive_step(&[
        "controller.lag_compensation=false",
        "controller.preflight=false",
    ])
    .unwrap();
    assert_eq!(uncompensated.controller().motor_lag, None);
    let run = simulate(&uncompensated).unwrap();
    let worst = match (&run.metrics, &run.divergence) {
        (Some(m), None) => m.max_abs.x,
        (_, Some(_)) => f64::INFINITY,
        (None, None) => unreachable!(),
    };
    assert!(worst > 1.0, "uncompensated: max x error {worst} m");
}

/// The state and disturbance estimator (`derivative_source = "estimator"`, quad_controller's
/// `estimator`) on the drag + 5-ms-lag plant of [`drag_and_lag_scenario`] made 10 % heavier than
/// the controller's model, whose model has the plant's drag: the unmodelled 0.89 m/s² of the
/// mass error is the estimator's d, added to s̈, and the helix is tracked to 1.4e-5 m
/// (max |error| from t = 10 s, measurements exact), where the model-based design with the same
/// model settles 1.28 m off (cause 1 of docs/ROTORPY_DESIGN.md). Bounds 1e-3 m and 0.1 m: a
/// d̂ of the wrong sign in s̈ or a frozen estimator (the bias) break them.
#[test]
fn the_estimator_removes_the_bias_of_an_unmodelled_mass_on_the_drag_and_lag_plant() {
    let model = worst(heavier(drag_scenario("rotor_drag = [0.45, 0.0]", 0.005)));
    let estimated = worst(heavier(drag_scenario(
        "rotor_drag = [0.45, 0.0]\nderivative_source = \"estimator\"\n\
         [controller.estimator]\nmotor_time_constant = 0.005",
        0.005,
    )));
    println!("mass error: model {model:?} m, estimator {estimated:?} m");
    assert!(model.iter().any(|&e| e > 0.1), "{model:?}");
    assert!(estimated.iter().all(|&e| e < 1e-3), "{estimated:?}");
}

/// The same plant measured by `[sensors]` (RotorPy's `Environment` motion capture: 11 mm,
/// 22 mm/s, 11 mrad per sample at 1 kHz, seeded): the estimator tracks to 5.8 mm (max |error|
/// from t = 10 s, measured), Levant's differentiator on the measured positions (L = 100 m/s⁴)
/// is metres off (measured 18 m in x: its third derivative of 11 mm noise), inside the 20 m
/// divergence bound. Bound: the estimator under 5 cm and within a tenth of the differentiator.
#[test]
fn on_measured_states_the_estimator_tracks_where_the_differentiator_is_noisy() {
    let sensors = "\n[sensors]\nseed = 3\n";
    let measured = |controller: &str| {
        let text = format!("rotor_drag = [0.45, 0.0]\n{controller}");
        let s = drag_scenario_with(&text, 0.005, sensors);
        worst(heavier(s))
    };
    let estimated = measured(
        "derivative_source = \"estimator\"\n[controller.estimator]\nmotor_time_constant = 0.005",
    );
    let differentiated = measured(
        "derivative_source = \"differentiator\"\n\
         differentiator_lipschitz = [100.0, 100.0, 100.0, 2.0]",
    );
    println!("measured: estimator {estimated:?} m, differentiator {differentiated:?} m");
    let e = estimated.iter().copied().fold(0.0, f64::max);
    let d = differentiated.iter().copied().fold(0.0, f64::max);
    assert!(
        e < 0.05 && e < 0.1 * d,
        "estimator {e} m, differentiator {d} m"
    );
}

/// Max |error| in x, y, z over the metrics window of a run that must not diverge.
fn worst(s: scenario::Scenario) -> [f64; 3] {
    let o = simulate(&s).unwrap();
    assert!(o.divergence.is_none(), "{:?}", o.divergence);
    let m = o.metrics.expect("completed").max_abs;
    [m.x, m.y, m.z]
}

/// The motors' lag in the estimator's known input ((E9) of quad_controller's `estimator`: the
/// model's acceleration with the lagged thrust, not the command): on the plant of the test above
/// with a 72 ms lag (the Crazyflie's), the z error, where the thrust acts, is 2.0 mm with the
/// lag modelled and 10.4 mm without (max from t = 10 s); the claim tested is that modelling
/// it at least halves the z error (a lag of the wrong sign or none would not).
#[test]
fn the_motor_lag_in_the_known_input_reduces_the_thrust_axis_error() {
    let z = |model_lag: f64| {
        let s = heavier(drag_scenario(
            &format!(
                "rotor_drag = [0.45, 0.0]\nderivative_source = \"estimator\"\n\
                 [controller.estimator]\nmotor_time_constant = {model_lag}"
            ),
            0.072,
        ));
        worst(s)[2]
    };
    let (modelled, unmodelled) = (z(0.072), z(0.0));
    println!("72 ms lag: z {modelled:e} m modelled, {unmodelled:e} m not");
    assert!(modelled < 0.5 * unmodelled, "{modelled} vs {unmodelled}");
}

/// `scenario` on a plant 10 % heavier (mass and inertia) than the controller's model.
fn heavier(scenario: scenario::Scenario) -> scenario::Scenario {
    let plant = scenario.plant().scaled(1.1);
    scenario.with_plant(plant).expect("a valid plant")
}
