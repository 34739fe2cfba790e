//! `Controller<f32>` against `Controller<f64>` in closed loop on the paper's six scenarios under
//! the two committed readings (as printed, closest), shared by `paper/tests/f32_controller.rs`
//! and `paper/examples/f32_closed_loop.rs` (which writes the table into BENCHMARKS.md).
//!
//! Three controllers fly each scenario, the plant, reference and metrics being f64 in all:
//! the f64 controller; the f32 controller (`[controller] scalar = "f32"`: its inputs rounded
//! to f32 at its boundary, its command widened back); and the f64 controller fed the f32
//! controller's rounded inputs (`[simulation] controller_inputs = "f32"`), which separates what the rounding
//! of the inputs does from what the f32 arithmetic does.
//!
//! The same three fly the estimator's flights ([`estimator_flights`], a second table): RotorPy's
//! Crazyflie of `scenarios/aggressive_step.toml` under the design rule with
//! `derivative_source = "estimator"`, a gentler step (0.3 m in x and z in 2 s), at 1 kHz and
//! 500 Hz, on `[sensors]` (RotorPy's motion capture, seed 1, every sample or at 100 Hz, with and
//! without its accelerometer) and on the true state.
#![allow(dead_code)] // the test and the example use different parts

use quadsim::metrics::Axes;
use quadsim::run::simulate;
use quadsim::scenario::{load_with_overrides, Scenario};
use quadsim_paper::reading;
use quadsim_paper::reproduce::reading_scenarios;

/// The three controllers, by their `[controller]` overrides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Double,
    DoubleOnSingleInputs,
    Single,
}

impl Mode {
    pub const ALL: [Mode; 3] = [Mode::Double, Mode::DoubleOnSingleInputs, Mode::Single];

    fn overrides(self) -> Vec<String> {
        match self {
            Mode::Double => vec![],
            Mode::DoubleOnSingleInputs => vec![r#"simulation.controller_inputs="f32""#.into()],
            Mode::Single => vec![r#"controller.scalar="f32""#.into()],
        }
    }
}

/// One flight: its RMS errors, or when it diverged.
#[derive(Clone, Debug)]
pub struct Flight {
    pub reading: &'static str,
    pub scenario: String,
    pub mode: Mode,
    pub perturbed: bool,
    pub rms: Option<Axes>,
    pub diverged_at: Option<f64>,
}

/// Every reading, scenario and mode (2 × 6 × 3 flights of 40 s), on two threads.
pub fn flights() -> Vec<Flight> {
    let mut plan: Vec<(&'static str, Mode, Scenario)> = Vec::new();
    for name in [reading::AS_PRINTED, reading::CLOSEST] {
        let reading = reading::named(name).expect("a committed reading").reading();
        for mode in Mode::ALL {
            for scenario in reading_scenarios(&reading, &mode.overrides(), false)
                .expect("the paper scenarios under a committed reading")
            {
                plan.push((name, mode, scenario));
            }
        }
    }
    let fly = |(reading, mode, scenario): &(&'static str, Mode, Scenario)| {
        let outcome = simulate(scenario).expect("a paper scenario runs");
        Flight {
            reading,
            scenario: scenario.name().to_string(),
            mode: *mode,
            perturbed: scenario.condition() == quadsim::scenario::Condition::Perturbed,
            rms: outcome.metrics.map(|m| m.rms),
            diverged_at: outcome.divergence.map(|d| d.time),
        }
    };
    let (first, second) = plan.split_at(plan.len() / 2);
    std::thread::scope(|scope| {
        let other = scope.spawn(|| second.iter().map(fly).collect::<Vec<_>>());
        let mut all: Vec<Flight> = first.iter().map(fly).collect();
        all.extend(other.join().expect("the second thread's flights"));
        all
    })
}

/// The flight of `reading`, `scenario` and `mode`.
pub fn find<'a>(flights: &'a [Flight], reading: &str, scenario: &str, mode: Mode) -> &'a Flight {
    flights
        .iter()
        .find(|f| f.reading == reading && f.scenario == scenario && f.mode == mode)
        .expect("every reading, scenario and mode was flown")
}

pub fn axes(a: &Axes) -> [f64; 4] {
    [a.x, a.y, a.z, a.psi]
}

/// `(other − f64) / f64` of the RMS error per axis, if both flights kept flying.
pub fn relative_change(double: &Flight, other: &Flight) -> Option<[f64; 4]> {
    let (d, o) = (axes(double.rms.as_ref()?), axes(other.rms.as_ref()?));
    Some(std::array::from_fn(|i| (o[i] - d[i]) / d[i]))
}

/// When `f` diverged, or that it flies.
fn diverged(f: &Flight) -> String {
    match f.diverged_at {
        Some(t) => format!("diverged at {t:.3} s"),
        None => "flies".to_string(),
    }
}

/// The f64 flight's RMS errors per axis, or when it diverged.
fn errors(f: &Flight) -> String {
    match &f.rms {
        Some(rms) => axes(rms)
            .iter()
            .map(|e| format!("{e:.2e}"))
            .collect::<Vec<_>>()
            .join(", "),
        None => diverged(f),
    }
}

/// `other`'s RMS errors relative to the f64 flight `double`'s, per axis, in percent (an axis
/// both hold at 0 exactly: "0"), or when one of them diverged.
fn change(double: &Flight, other: &Flight) -> String {
    let (Some(d), Some(o)) = (&double.rms, &other.rms) else {
        return diverged(other);
    };
    axes(d)
        .iter()
        .zip(axes(o))
        .map(|(&d, o)| {
            if d == 0.0 && o == 0.0 {
                "0".to_string()
            } else {
                format!("{:+.1} %", 100.0 * ((o - d) / d))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The BENCHMARKS.md table: one row per reading and scenario.
pub fn table(flights: &[Flight]) -> String {
    let mut lines = vec![
        "| reading | scenario | f64: RMS error x, y, z (m), ψ (rad) | f32: change of the RMS errors | f64 fed the f32 inputs: change |".to_string(),
        "|---|---|---|---|---|".to_string(),
    ];
    for f in flights.iter().filter(|f| f.mode == Mode::Double) {
        let single = find(flights, f.reading, &f.scenario, Mode::Single);
        let rounded = find(flights, f.reading, &f.scenario, Mode::DoubleOnSingleInputs);
        lines.push(format!(
            "| {} | {} | {} | {} | {} |",
            f.reading,
            f.scenario,
            errors(f),
            change(f, single),
            change(f, rounded)
        ));
    }
    lines.join("\n") + "\n"
}

/// The estimator's flights: a label and the overrides of `scenarios/aggressive_step.toml`
/// besides [`ESTIMATOR_STEP`]'s.
pub const ESTIMATOR_FLIGHTS: [(&str, &[&str]); 7] = [
    ("1 kHz, motion capture 1 kHz", &[SENSORS]),
    (
        "1 kHz, motion capture 1 kHz, accelerometer",
        &[SENSORS, ACCELEROMETER[0], ACCELEROMETER[1]],
    ),
    (
        "500 Hz, motion capture 500 Hz",
        &[SENSORS, AT_500_HZ[0], AT_500_HZ[1]],
    ),
    (
        "500 Hz, motion capture 100 Hz",
        &[
            SENSORS,
            AT_500_HZ[0],
            AT_500_HZ[1],
            MOCAP_100_HZ[0],
            MOCAP_100_HZ[1],
        ],
    ),
    (
        "500 Hz, motion capture 100 Hz, accelerometer",
        &[
            SENSORS,
            AT_500_HZ[0],
            AT_500_HZ[1],
            MOCAP_100_HZ[0],
            MOCAP_100_HZ[1],
            ACCELEROMETER[0],
            ACCELEROMETER[1],
        ],
    ),
    ("1 kHz, true state", &[]),
    ("500 Hz, true state", &[AT_500_HZ[0], AT_500_HZ[1]]),
];

/// The estimator's step: 0.3 m in x and z in 2 s from t = 0.5 s, 4 s, without the motor-lag
/// compensation (the rule's default).
const ESTIMATOR_STEP: [&str; 5] = [
    r#"controller.derivative_source="estimator""#,
    "controller.lag_compensation=false",
    "reference.duration=2.0",
    "reference.target=[0.3,0.0,0.3]",
    "simulation.end_time=4.0",
];
/// RotorPy's motion capture (its Environment's densities), every controller sample.
const SENSORS: &str = "sensors.seed=1";
/// RotorPy's accelerometer (1.444e-3 m/s²/√Hz), simulated and fused.
const ACCELEROMETER: [&str; 2] = [
    "sensors.accelerometer.noise_density=1.444e-3",
    "controller.estimator.accelerometer_noise_density=1.444e-3",
];
const AT_500_HZ: [&str; 2] = [
    "controller.sample_time=2e-3",
    "simulation.output_rate=500.0",
];
/// The motion capture at 100 Hz, held between its samples, and the estimator told so.
const MOCAP_100_HZ: [&str; 2] = [
    "sensors.rate=100.0",
    "controller.estimator.measurement_rate=100.0",
];

/// Whether the estimator's flight `label` has `[sensors]` (else: the true state).
pub fn on_sensors(label: &str) -> bool {
    ESTIMATOR_FLIGHTS
        .iter()
        .any(|(l, overrides)| *l == label && overrides.contains(&SENSORS))
}

/// The estimator's flight `label` (of [`ESTIMATOR_FLIGHTS`]) flown by `mode`'s controller.
pub fn estimator_scenario(label: &str, mode: Mode) -> Scenario {
    let (_, overrides) = ESTIMATOR_FLIGHTS
        .iter()
        .find(|(l, _)| *l == label)
        .expect("one of the estimator's flights");
    let all: Vec<String> = ESTIMATOR_STEP
        .iter()
        .chain(overrides.iter())
        .map(|o| o.to_string())
        .chain(mode.overrides())
        .collect();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/aggressive_step.toml"
    );
    load_with_overrides(std::path::Path::new(path), &all)
        .expect("the estimator's flight is a valid scenario")
}

/// Every estimator flight in every mode (7 × 3 flights of 4 s). `reading` of each [`Flight`] is
/// empty, `scenario` its label.
pub fn estimator_flights() -> Vec<Flight> {
    let mut flights = Vec::new();
    for (label, _) in ESTIMATOR_FLIGHTS {
        for mode in Mode::ALL {
            let outcome =
                simulate(&estimator_scenario(label, mode)).expect("the estimator's flight runs");
            flights.push(Flight {
                reading: "",
                scenario: label.to_string(),
                mode,
                perturbed: false,
                rms: outcome.metrics.map(|m| m.rms),
                diverged_at: outcome.divergence.map(|d| d.time),
            });
        }
    }
    flights
}

/// The BENCHMARKS.md table of the estimator's flights: one row per flight.
pub fn estimator_table(flights: &[Flight]) -> String {
    let mut lines = vec![
        "| controller rate, measurements | f64: RMS error x, y, z (m), ψ (rad) | f32: change of the RMS errors | f64 fed the f32 inputs: change |".to_string(),
        "|---|---|---|---|".to_string(),
    ];
    for f in flights.iter().filter(|f| f.mode == Mode::Double) {
        let single = find(flights, f.reading, &f.scenario, Mode::Single);
        let rounded = find(flights, f.reading, &f.scenario, Mode::DoubleOnSingleInputs);
        lines.push(format!(
            "| {} | {} | {} | {} |",
            f.scenario,
            errors(f),
            change(f, single),
            change(f, rounded)
        ));
    }
    lines.join("\n") + "\n"
}

/// The markers between which BENCHMARKS.md holds [`estimator_table`].
pub const ESTIMATOR_TABLE_BEGIN: &str = "<!-- BEGIN f32:closed_loop_estimator (cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md) -->\n";
pub const ESTIMATOR_TABLE_END: &str = "<!-- END f32:closed_loop_estimator -->";

/// The text between the estimator table's markers of `document`, if it has them.
pub fn estimator_table_in(document: &str) -> Option<&str> {
    crate::doc_table::table_between(document, ESTIMATOR_TABLE_BEGIN, ESTIMATOR_TABLE_END)
}

/// The markers between which BENCHMARKS.md holds [`table`].
pub const TABLE_BEGIN: &str = "<!-- BEGIN f32:closed_loop (cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md) -->\n";
pub const TABLE_END: &str = "<!-- END f32:closed_loop -->";

/// The text between the markers of `document`, if it has them.
pub fn table_in(document: &str) -> Option<&str> {
    crate::doc_table::table_between(document, TABLE_BEGIN, TABLE_END)
}
