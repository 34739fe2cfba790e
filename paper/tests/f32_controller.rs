//! `Controller<f32>` against `Controller<f64>` in closed loop on the paper's scenarios
//! (`support::f32_closed_loop`: both committed readings, the plant f64, the f32 controller's
//! inputs rounded to f32 at its boundary), and the statements of BENCHMARKS.md ("f32 controller
//! in closed loop") about its table:
//!
//! - the f32 controller diverges only where the f64 one does;
//! - where the errors are far above f32's resolution — the closest reading's perturbed runs
//!   (7–11 cm) — its RMS errors are within 9 % of the f64 controller's, and the f64 controller
//!   fed the same f32-rounded inputs moves at least as far on some axis (so the difference is
//!   the inputs' rounding, not the f32 arithmetic); on the as-printed nominal runs' x and y
//!   (the 2.5 m helix-start transient, ≈ 1 m RMS), within 3 %;
//! - where the f64 errors are below f32's resolution (the closest reading's nominal x and z,
//!   1e-9 to 2e-8 m, against the 4.8e-7 m spacing of f32 at 4 to 8 m), the f32 loop's errors
//!   stay below that spacing too;
//! - BENCHMARKS.md holds the table `cargo run --release -p quadsim-paper --example f32_closed_loop`
//!   prints;
//! - with the estimator (`support::f32_closed_loop::estimator_flights`, "With the estimator"): on
//!   `[sensors]` the f32 controller is within 1 % of the f64 one on every axis; on the true
//!   state it is not, because the f64 loop sits on the reference exactly until the step and the
//!   f32 one does not; BENCHMARKS.md holds that table too.

#[path = "../../tests/support/doc_table.rs"]
#[allow(dead_code)] // its writer and command line are the examples'
mod doc_table;
#[path = "support/f32_closed_loop.rs"]
mod f32_closed_loop;

use f32_closed_loop::{axes, find, flights, relative_change, Flight, Mode};
use quadsim_paper::reading::{AS_PRINTED, CLOSEST};

/// The spacing of f32 values between 4 and 8 (m): 2⁻²¹.
const F32_SPACING_AT_4_M: f64 = 4.0 * f32::EPSILON as f64;

#[test]
fn the_f32_controller_flies_the_paper_scenarios_as_the_f64_one_does() {
    let all = flights();
    let double: Vec<&Flight> = all.iter().filter(|f| f.mode == Mode::Double).collect();
    let (mut largest_f32_effect, mut largest_rounding_effect) = (0.0_f64, 0.0_f64);
    for f in &double {
        let single = find(&all, f.reading, &f.scenario, Mode::Single);
        let rounded = find(&all, f.reading, &f.scenario, Mode::DoubleOnSingleInputs);
        let what = format!("{} {}", f.reading, f.scenario);
        assert!(
            single.diverged_at.is_none() || f.diverged_at.is_some(),
            "{what}: the f32 controller diverges where the f64 one flies"
        );
        if f.reading == CLOSEST && f.perturbed {
            // Errors far above f32's resolution.
            let change = relative_change(f, single).expect("both fly");
            assert!(
                change.iter().all(|c| c.abs() < 0.09),
                "{what}: RMS changes {change:?}"
            );
            largest_f32_effect = change
                .iter()
                .fold(largest_f32_effect, |m, c| m.max(c.abs()));
            let rounding = relative_change(f, rounded).expect("both fly");
            largest_rounding_effect = rounding
                .iter()
                .fold(largest_rounding_effect, |m, c| m.max(c.abs()));
        }
        if f.reading == AS_PRINTED && !f.perturbed {
            let change = relative_change(f, single).expect("both fly");
            assert!(
                change[..2].iter().all(|c| c.abs() < 0.03),
                "{what}: x, y RMS changes {change:?}"
            );
        }
        if f.reading == CLOSEST
            && !f.perturbed
            && f.diverged_at.is_none()
            && single.diverged_at.is_none()
        {
            let (d, s) = (
                axes(f.rms.as_ref().unwrap()),
                axes(single.rms.as_ref().unwrap()),
            );
            for axis in [0, 2] {
                assert!(
                    d[axis] < F32_SPACING_AT_4_M && s[axis] < F32_SPACING_AT_4_M,
                    "{what}, axis {axis}: f64 {} m, f32 {} m",
                    d[axis],
                    s[axis]
                );
            }
        }
    }
    assert!(
        largest_rounding_effect >= largest_f32_effect,
        "rounding the inputs to f32 moved the f64 loop by {largest_rounding_effect}, the f32 \
         controller differs by {largest_f32_effect}"
    );

    let document =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../BENCHMARKS.md"))
            .expect("BENCHMARKS.md");
    let committed =
        f32_closed_loop::table_in(&document).expect("BENCHMARKS.md has the closed-loop table");
    assert!(
        committed == f32_closed_loop::table(&all),
        "BENCHMARKS.md's closed-loop f32 table is not what the controllers fly now: run \
         `cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md`"
    );
}

/// The estimator's flights (`support::f32_closed_loop::estimator_flights`, BENCHMARKS.md "With
/// the estimator"): every flight flies in all three modes; on `[sensors]` (RotorPy's motion
/// capture, every sample or at 100 Hz, with and without its accelerometer, at 1 kHz and 500 Hz)
/// the f32 controller's RMS errors are within 1 % of the f64 controller's on every axis (issue
/// 17's goal). On the true state they are not, and the reason is checked too: the loop starts
/// on the reference at hover, where the f64 estimator predicts the hover exactly — s = 0, the
/// laws' signs 0, the vehicle held on the reference to the bit until the step starts at 0.5 s —
/// while the f32 prediction's roundings leave an s of order 1e-7 that the discontinuous laws turn
/// into their limit cycle (|e_z| above 1e-5 m before the step), so the two loops chatter in
/// different cycles from the start of the metrics window on; the f64 controller fed the f32
/// inputs, exactly on the reference as well, moves by less than 0.1 %.
#[test]
fn the_f32_controller_flies_the_estimators_flights_as_the_f64_one_does() {
    let all = f32_closed_loop::estimator_flights();
    for f in all.iter().filter(|f| f.mode == Mode::Double) {
        let single = find(&all, f.reading, &f.scenario, Mode::Single);
        let rounded = find(&all, f.reading, &f.scenario, Mode::DoubleOnSingleInputs);
        for flight in [f, single, rounded] {
            assert!(
                flight.diverged_at.is_none(),
                "{} ({:?}) diverged",
                f.scenario,
                flight.mode
            );
        }
        let within = |other: &Flight, bound: f64| {
            let (d, o) = (
                axes(f.rms.as_ref().unwrap()),
                axes(other.rms.as_ref().unwrap()),
            );
            d.iter()
                .zip(o)
                .all(|(&d, o)| (d == 0.0 && o == 0.0) || ((o - d) / d).abs() < bound)
        };
        if f32_closed_loop::on_sensors(&f.scenario) {
            assert!(
                within(single, 0.01),
                "{}: {:?} vs {:?}",
                f.scenario,
                single.rms,
                f.rms
            );
        } else {
            assert!(
                within(rounded, 0.001),
                "{}: {:?} vs {:?}",
                f.scenario,
                rounded.rms,
                f.rms
            );
        }
    }
    let before_the_step = |mode: Mode| -> f64 {
        let scenario = f32_closed_loop::estimator_scenario("500 Hz, true state", mode);
        let outcome = quadsim::run::simulate(&scenario).expect("the flight runs");
        outcome
            .samples
            .iter()
            .filter(|s| s.t < 0.5)
            .flat_map(|s| s.error)
            .fold(0.0, |m: f64, e| m.max(e.abs()))
    };
    assert_eq!(before_the_step(Mode::Double), 0.0);
    assert!(before_the_step(Mode::Single) > 1e-5);

    let document =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../BENCHMARKS.md"))
            .expect("BENCHMARKS.md");
    let committed = f32_closed_loop::estimator_table_in(&document)
        .expect("BENCHMARKS.md has the estimator's closed-loop table");
    assert!(
        committed == f32_closed_loop::estimator_table(&all),
        "BENCHMARKS.md's closed-loop f32 table of the estimator is not what the controllers fly \
         now: run `cargo run --release -p quadsim-paper --example f32_closed_loop -- --write \
         BENCHMARKS.md`"
    );
}
