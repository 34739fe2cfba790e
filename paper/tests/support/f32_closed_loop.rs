//! `Controller<f32>` against `Controller<f64>` in closed loop on the paper's six scenarios under
//! the two committed readings (as printed, closest), shared by `paper/tests/f32_controller.rs`
//! and `paper/examples/f32_closed_loop.rs` (which writes the table into BENCHMARKS.md).
//!
//! Three controllers fly each scenario, the plant, reference and metrics being f64 in all:
//! the f64 controller; the f32 controller (`[controller] scalar = "f32"`: its inputs rounded
//! to f32 at its boundary, its command widened back); and the f64 controller fed the f32
//! controller's rounded inputs (`[simulation] controller_inputs = "f32"`), which separates what the rounding
//! of the inputs does from what the f32 arithmetic does.
#![allow(dead_code)] // the test and the example use different parts

use quadsim::metrics::Axes;
use quadsim::run::simulate;
use quadsim::scenario::Scenario;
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

/// The BENCHMARKS.md table: one row per reading and scenario.
pub fn table(flights: &[Flight]) -> String {
    let mut lines = vec![
        "| reading | scenario | f64: RMS error x, y, z (m), ψ (rad) | f32: change of the RMS errors | f64 fed the f32 inputs: change |".to_string(),
        "|---|---|---|---|---|".to_string(),
    ];
    let percent = |change: [f64; 4]| {
        change
            .iter()
            .map(|c| format!("{:+.1} %", 100.0 * c))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let diverged = |f: &Flight| match f.diverged_at {
        Some(t) => format!("diverged at {t:.3} s"),
        None => "flies".to_string(),
    };
    for f in flights.iter().filter(|f| f.mode == Mode::Double) {
        let single = find(flights, f.reading, &f.scenario, Mode::Single);
        let rounded = find(flights, f.reading, &f.scenario, Mode::DoubleOnSingleInputs);
        let errors = match &f.rms {
            Some(rms) => axes(rms)
                .iter()
                .map(|e| format!("{e:.2e}"))
                .collect::<Vec<_>>()
                .join(", "),
            None => diverged(f),
        };
        let change = |other: &Flight| match relative_change(f, other) {
            Some(change) => percent(change),
            None => diverged(other),
        };
        lines.push(format!(
            "| {} | {} | {errors} | {} | {} |",
            f.reading,
            f.scenario,
            change(single),
            change(rounded)
        ));
    }
    lines.join("\n") + "\n"
}

/// The markers between which BENCHMARKS.md holds [`table`].
pub const TABLE_BEGIN: &str = "<!-- BEGIN f32:closed_loop (cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md) -->\n";
pub const TABLE_END: &str = "<!-- END f32:closed_loop -->";

/// The text between the markers of `document`, if it has them.
pub fn table_in(document: &str) -> Option<&str> {
    crate::doc_table::table_between(document, TABLE_BEGIN, TABLE_END)
}
