//! Scenario files: every file in scenarios/ parses; unknown keys and invalid values are rejected
//! with the key named.

use quad_controller::schema::SchemaError;
use quad_controller::Linearization::{Feedback, Feedforward};
use quadsim::scenario::{self, Condition::Nominal, Condition::Perturbed, ScenarioError};
use std::path::Path;

fn scenario_files() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenarios/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_scenario_file_parses() {
    let files = scenario_files();
    assert!(
        files.len() >= 8,
        "expected the six paper scenarios plus examples: {files:?}"
    );
    for f in files {
        let s = scenario::load(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let stem = f.file_stem().unwrap().to_string_lossy();
        assert_eq!(s.name().as_str(), stem, "name of {}", f.display());
    }
}

#[test]
fn paper_scenarios_have_the_tables_labels() {
    let s = scenario::paper_scenarios(&[]).unwrap();
    let labels: Vec<_> = s
        .iter()
        .map(|s| (s.controller().linearization, s.condition(), s.saturation()))
        .collect();
    assert_eq!(
        labels,
        [
            (Feedback, Nominal, false),
            (Feedforward, Nominal, false),
            (Feedback, Perturbed, false),
            (Feedforward, Perturbed, false),
            // Fig. 6 under the nominal condition: perturbed + saturated is infeasible
            // (scenarios/fb_saturated.toml, REPRODUCTION.md).
            (Feedback, Nominal, true),
            (Feedforward, Nominal, true),
        ]
    );
    // The 10 % error as plant = 1.1 × nominal.
    let p = &s[2];
    assert!((p.plant().mass / p.controller().nominal.mass - 1.1).abs() < 1e-12);
    assert!((p.plant().inertia[2] / p.controller().nominal.inertia[2] - 1.1).abs() < 1e-12);
}

fn parse_err(text: &str) -> ScenarioError {
    scenario::parse(text, "t").expect_err("must be rejected")
}

#[test]
fn unknown_keys_are_rejected_with_the_key_named() {
    for (text, key) in [
        ("bogus = 1", "bogus"),
        ("[simulation]\nend_tme = 3.0", "end_tme"),
        ("[controller]\ngain = [1.0, 1.0, 1.0, 1.0]", "gain"),
        (
            "[reference]\nkind = \"hover\"\nposition = [0.0, 0.0, 1.0]\nheight = 2.0",
            "height",
        ),
        (
            "[reference]\nkind = \"step_helix\"\n[reference.helix]\nradius = 2.0\nradios = 3.0",
            "radios",
        ),
        ("[disturbance]\namplitude = 1.0", "amplitude"),
        (
            "[actuators]\npreset = \"ar_drone_2\"\nmax_thrust = 3.0",
            "max_thrust",
        ),
        ("[sim]\nend_time = 1.0", "sim"),
    ] {
        let msg = parse_err(text).to_string();
        assert!(
            msg.contains(key),
            "error for {text:?} does not name `{key}`: {msg}"
        );
    }
}

#[test]
fn invalid_values_are_rejected_with_key_value_and_expectation() {
    for (text, key, value) in [
        ("[simulation]\nend_time = -1.0", "simulation.end_time", "-1"),
        (
            "[controller]\nsample_time = 0.0",
            "controller.sample_time",
            "0",
        ),
        (
            "[controller]\ngains = [800.0, -1.0, 800.0, 400.0]",
            "controller.gains[1]",
            "-1",
        ),
        ("[plant]\nmass_factor = 0.0", "plant.mass_factor", "0"),
        (
            "[plant]\nrotor_drag = [0.4, -0.1, 0.0]",
            "plant.rotor_drag",
            "[0.4, -0.1, 0.0]",
        ),
        (
            "[plant]\nmotor_time_constant = -0.005",
            "plant.motor_time_constant",
            "-0.005",
        ),
        ("[metrics]\nskip = 50.0", "metrics.skip", "50"),
        (
            "[simulation]\noutput_rate = 1e6",
            "simulation.output_rate",
            "1000000",
        ),
        (
            "[divergence]\nmax_tilt_deg = 120.0",
            "divergence.max_tilt_deg",
            "120",
        ),
        (
            "[reference]\nkind = \"smooth_helix\"\nblend_start = 6.0",
            "reference.helix.start_time",
            "5",
        ),
        (
            "[actuators]\npreset = \"ar_drone_2\"\nmax_rotor_thrust = -2.0",
            "actuators.max_rotor_thrust",
            "-2",
        ),
    ] {
        match parse_err(text) {
            ScenarioError::Schema(SchemaError::Invalid {
                key: k,
                value: v,
                expected,
            }) => {
                assert_eq!(k, key, "for {text:?}");
                assert_eq!(v, value, "for {text:?}");
                assert!(!expected.is_empty());
            }
            other => panic!("{text:?}: expected an Invalid error, got {other:?}"),
        }
    }
    // Wrong types and unknown enum values are parse errors that name the key's line and value.
    let msg = parse_err("[controller]\nlinearization = \"sideways\"").to_string();
    assert!(
        msg.contains("sideways") && msg.contains("feedback"),
        "{msg}"
    );
    let msg = parse_err("[simulation]\nend_time = \"long\"").to_string();
    assert!(msg.contains("end_time") && msg.contains("long"), "{msg}");
}

#[test]
fn overrides_apply_on_top_of_the_file_with_the_same_validation() {
    let text = scenario::PAPER_SCENARIOS[2].1;
    let s = scenario::parse_with_overrides(
        text,
        "p",
        &[
            "controller.time_scales=[2.0, 2.0, 2.0, 2.0]".to_string(),
            "plant.mass_factor = 0.9".to_string(),
            "simulation.substeps=4".to_string(),
        ],
    )
    .unwrap();
    assert_eq!(s.controller().hosm.time_scales, [2.0; 4]);
    assert!((s.plant().mass - 0.45).abs() < 1e-12);
    assert_eq!(s.substeps(), 4);
    let e = scenario::parse_with_overrides(text, "p", &["plant.mass_factr=0.9".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("mass_factr"), "{e}");
    let e = scenario::parse_with_overrides(text, "p", &["plant.mass_factor=-1".to_string()])
        .unwrap_err();
    let ScenarioError::Override {
        assignment, source, ..
    } = e
    else {
        panic!("an error caused by a --set names it: {e:?}")
    };
    assert_eq!(assignment, "plant.mass_factor=-1");
    assert!(
        matches!(*source, ScenarioError::Schema(SchemaError::Invalid { ref key, .. }) if key == "plant.mass_factor")
    );
    assert!(scenario::parse_with_overrides(text, "p", &["no_equals_sign".to_string()]).is_err());
}

/// A parsed scenario changes only through validating methods: a variant outside the ranges or
/// the run bounds is refused with the key named, and the scenario it came from is unchanged.
#[test]
fn scenarios_change_only_into_valid_scenarios() {
    let s = scenario::paper_scenarios(&[]).unwrap().remove(2);
    let mut plant = *s.plant();
    plant.mass = -0.5;
    let e = s.clone().with_plant(plant).unwrap_err();
    assert!(
        matches!(e, ScenarioError::Schema(SchemaError::Invalid { ref key, .. }) if key == "plant.mass"),
        "{e}"
    );
    plant.mass = 0.5;
    plant.inertia[1] = f64::NAN;
    let e = s.clone().with_plant(plant).unwrap_err();
    assert!(
        matches!(e, ScenarioError::Schema(SchemaError::Invalid { ref key, .. }) if key == "plant.inertia[1]"),
        "{e}"
    );
    let mut d = *s.disturbance().unwrap();
    d.moment_phases[2] = f64::INFINITY;
    let e = s.clone().with_disturbance(Some(d)).unwrap_err();
    assert!(
        matches!(e, ScenarioError::Schema(SchemaError::Invalid { ref key, .. }) if key == "disturbance.moment_phases"),
        "{e}"
    );
    // Above the controller rate, or more rows than the bound.
    let e = s.clone().with_output_rate(1e5).unwrap_err();
    assert!(
        matches!(e, ScenarioError::Schema(SchemaError::Invalid { ref key, .. }) if key == "simulation.output_rate"),
        "{e}"
    );
    let long = scenario::paper_scenarios(&[
        "simulation.end_time=5000".into(),
        "simulation.output_rate=1".into(),
    ])
    .unwrap()
    .remove(0);
    let e = long.with_output_rate(1000.0).unwrap_err();
    assert!(
        matches!(e, ScenarioError::Bound(ref b) if b.key == "simulation.output_rate"),
        "{e}"
    );
    let sparse = s.clone().with_output_rate(1.0).unwrap();
    assert_eq!(sparse.output_rate(), 1.0);
    assert_eq!(s.output_rate(), 200.0);
}

/// A bare word is a string for the string-valued keys (each of them), and only there.
#[test]
fn bare_words_are_strings_only_for_string_keys() {
    let text = scenario::PAPER_SCENARIOS[0].1;
    let with = |o: &str| scenario::parse_with_overrides(text, "p", &[o.to_string()]);
    let s = with("name=hover-2").unwrap();
    assert_eq!(s.name().as_str(), "hover-2");
    assert_eq!(with("description=plain").unwrap().description(), "plain");
    let s = with("controller.linearization=feedforward").unwrap();
    assert_eq!(
        s.controller().linearization,
        quad_controller::Linearization::Feedforward
    );
    let s = with("controller.position_law=quasi_continuous").unwrap();
    assert_eq!(
        s.controller().hosm.position_law,
        quad_controller::PositionLaw::QuasiContinuous
    );
    assert!(with("controller.derivative_source=differentiator").is_ok());
    assert_eq!(
        with("controller.feedforward=reference_rate")
            .unwrap()
            .controller()
            .feedforward,
        quad_controller::FeedforwardSource::ReferenceRate
    );
    assert!(with("initial_state.kind=on_reference").is_ok());
    // The model-aided differentiator and the disturbance observer reach the controller.
    let aided = scenario::parse_with_overrides(
        text,
        "p",
        &[
            "controller.derivative_source=differentiator".to_string(),
            "controller.differentiator_input=model".to_string(),
        ],
    )
    .unwrap();
    let quad_controller::DerivativeSource::Differentiator(d) = aided.controller().derivative_source
    else {
        panic!("expected differentiators");
    };
    assert!(d.model_input);
    assert_eq!(
        with("controller.disturbance_bandwidth=30")
            .unwrap()
            .controller()
            .disturbance_bandwidth,
        Some(30.0)
    );
    assert!(with("actuators.preset=ar_drone_2").unwrap().saturation());
    // `reference.kind=hover` is a string; the hover then lacks its position (a schema error).
    let e = with("reference.kind=hover").unwrap_err();
    assert!(matches!(e, ScenarioError::Override { .. }), "{e}");
    assert!(e.to_string().contains("position"), "{e}");
    // Elsewhere a bare word is refused before anything is parsed.
    let e = with("plant.mass_factor=big").unwrap_err();
    assert!(matches!(e, ScenarioError::OverrideSyntax { .. }), "{e}");
}

/// `[controller] design = "authority"`: the rule of issue 8 from the `[vehicle]` description.
/// The vehicle has the hand-computed authority of `quad_controller::design`'s unit tests: hover
/// thrust per rotor F_h = m g / 4 = 1.25 N, rotor thrusts 0 … 2.5e-6 · 1000² = 2.5 N, so ΔF =
/// 1.25 N; rotors at (±4 mm, ±4 mm) give τ_x = τ_y = 4 · 0.004 · 1.25 = 0.02 N m, the moment per
/// thrust 5e-9 / 2.5e-6 = 2 mm gives τ_z = 0.01 N m, so α = τ / I = [10, 5, 1] rad/s², snap
/// authority g · min(α_x, α_y) = 50 m/s⁴, A = 0.15 · 50 = 7.5 (τ_m = 10 ms: the lag bound
/// 1.5e-3 / τ_m⁴ is far larger), λ = (7.5 / 50)^(1/4), γ_4 = 0.1, L = 2 A + 20 = 35 with
/// `derivative_source = "differentiator"`; unset keys take the rule's defaults (1 ms,
/// differentiators, quasi-continuous). The reference is a hover: the paper's default, whose helix
/// starts at 5 s with a step of its snap, is refused for this vehicle before flying (the lag
/// bound: (τ_m + Ts) / Ts = 11 times the step, beyond A = 7.5), unless `preflight = false`.
#[test]
fn authority_design_from_a_scenario_file() {
    const VEHICLE: &str = "[vehicle]\nmass = 0.5\ngravity = 10.0\ninertia = [0.002, 0.004, 0.01]\n\
        rotor_positions = [[0.004, 0.004, 0.0], [0.004, -0.004, 0.0], [-0.004, -0.004, 0.0], \
        [-0.004, 0.004, 0.0]]\nrotor_directions = [1, -1, 1, -1]\nthrust_curve = [2.5e-6, 0.0]\n\
        moment_curve = [5e-9, 0.0]\nrotor_speed_range = [0.0, 1000.0]\nmotor_time_constant = 0.01\n\
        [reference]\nkind = \"hover\"\nposition = [0.0, 0.0, 1.0]\n";
    let s = scenario::parse(
        &format!("[controller]\ndesign = \"authority\"\n{VEHICLE}"),
        "t",
    )
    .unwrap();
    let (paper, _) = VEHICLE.split_once("[reference]").unwrap();
    let e = scenario::parse(
        &format!("[controller]\ndesign = \"authority\"\n{paper}"),
        "t",
    )
    .unwrap_err();
    let ScenarioError::Reference(r) = &e else {
        panic!("{e}");
    };
    assert_eq!(r.t, 5.0, "{e}");
    assert!(
        matches!(r.error, quad_controller::ControlError::ReferenceBeyondBounds(x)
            if matches!(x.bound, quad_controller::Bound::Lag(_)) && x.limit < 7.5 + 1e-9),
        "{e}"
    );
    assert!(scenario::parse(
        &format!("[controller]\ndesign = \"authority\"\npreflight = false\n{paper}"),
        "t"
    )
    .is_ok());
    assert!(matches!(
        s.controller().derivative_source,
        quad_controller::DerivativeSource::Differentiator(_)
    ));
    let s = scenario::parse(
        &format!(
            "[controller]\ndesign = \"authority\"\nderivative_source = \"differentiator\"\n{VEHICLE}"
        ),
        "t",
    )
    .unwrap();
    let c = s.controller();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(
        close(c.hosm.time_scales[0], 0.622_332_977_288_478_4),
        "{c:?}"
    );
    assert_eq!(c.hosm.gains[..3], [50.0; 3]);
    assert!(close(c.hosm.gains[3], 0.1));
    let quad_controller::DerivativeSource::Differentiator(d) = c.derivative_source else {
        panic!("expected differentiators: {c:?}");
    };
    assert!(close(d.lipschitz[0], 35.0) && close(d.lipschitz[3], 0.1));
    assert_eq!(c.sample_time, 1e-3);
    assert_eq!(
        c.hosm.position_law,
        quad_controller::PositionLaw::QuasiContinuous
    );
    assert_eq!(c.nominal.inertia, [0.002, 0.004, 0.01]);
    // The [controller] keys the rule leaves to the user still apply.
    let s = scenario::parse(
        &format!(
            "[controller]\ndesign = \"authority\"\nderivative_source = \"model\"\n\
             sample_time = 2e-3\nlinearization = \"feedforward\"\n{VEHICLE}"
        ),
        "t",
    )
    .unwrap();
    assert_eq!(
        s.controller().derivative_source,
        quad_controller::DerivativeSource::Model
    );
    assert_eq!(s.controller().sample_time, 2e-3);
    assert_eq!(s.controller().linearization, Feedforward);
    // The rule's default v* (scenarios/README.md), and the key overrides it.
    assert_eq!(
        s.controller().feedforward,
        quad_controller::FeedforwardSource::ReferenceRate
    );
    let s = scenario::parse(
        &format!("[controller]\ndesign = \"authority\"\nfeedforward = \"reference\"\n{VEHICLE}"),
        "t",
    )
    .unwrap();
    assert_eq!(
        s.controller().feedforward,
        quad_controller::FeedforwardSource::Reference
    );

    // The rule's constants are keys too: authority_fraction 0.3 doubles A, so λ grows by 2^(1/4);
    // model = "rotor_drag" takes the vehicle's rotor drag at hover (none here: zero).
    let s = scenario::parse(
        &format!(
            "[controller]\ndesign = \"authority\"\nauthority_fraction = 0.3\nmodel = \"rotor_drag\"\n{VEHICLE}"
        ),
        "t",
    )
    .unwrap();
    let scale = s.controller().hosm.time_scales[0];
    assert!(
        close(scale, 0.622_332_977_288_478_4 * 2f64.powf(0.25)),
        "{scale}"
    );
    assert_eq!(
        s.controller().nominal_drag,
        Some(quad_controller::RotorDrag {
            horizontal: 0.0,
            vertical: 0.0
        })
    );

    let rejected = |text: &str, needle: &str| {
        let e = parse_err(text).to_string();
        assert!(e.contains(needle), "{needle:?} not in {e:?}");
    };
    rejected(
        "[controller]\ndesign = \"authority\"\n",
        "controller.design",
    );
    rejected(VEHICLE, "no [vehicle] table unless controller.design");
    rejected(
        &format!("[controller]\ndesign = \"authority\"\n{VEHICLE}[nominal]\nmass = 1.0\ninertia = [1.0, 1.0, 1.0]\n"),
        "no [nominal] table with a [vehicle]",
    );
    rejected(
        &format!("[controller]\ndesign = \"authority\"\ngains = [1.0, 1.0, 1.0, 1.0]\n{VEHICLE}"),
        "controller.gains",
    );
    rejected(
        &format!("[controller]\ndesign = \"authority\"\n{VEHICLE}torqe = 1.0\n"),
        "unknown field `torqe`",
    );
    rejected("[controller]\ndesign = \"guess\"\n", "guess");
    // The rule's own keys without the rule.
    rejected("[controller]\nsnap_bound = 30.0\n", "controller.snap_bound");
    // A vehicle the description refuses, named: too heavy for its rotors (F_h = 25 N > 2.5 N).
    rejected(
        &format!(
            "[controller]\ndesign = \"authority\"\n{}",
            VEHICLE.replace("mass = 0.5", "mass = 10.0")
        ),
        "invalid [vehicle]: mass = 10: expected a hover thrust per rotor",
    );
}
