//! The `f32` maps (`quadflat::maps::f32`) against the `f64` ones, at every point of
//! `support::f32_accuracy` (the reference vectors, 10,000 random in-domain points and 10,000
//! at low thrust per map), for every output component:
//!
//! - `|f32 − f64|` is within the bound that `quadflat_codegen::rounding` derives for the tape:
//!   a running error analysis, each operation's rounding (`u = 2⁻²⁴` for `+ − × / √`, 2 ulp for
//!   `libm`'s `sinf`, `cosf`, `atan2f`) carried to the outputs through the operation's
//!   sensitivity — the operation count weighted by the condition of each step — both for the
//!   same inputs and for the `f64` map at the unrounded inputs (whose rounding to `f32` is then
//!   part of the bound). The bound is derived from the tape, not fitted to a measurement; a map
//!   that computed anything but the tape in `f32` exceeds it (checked below with inputs carrying
//!   16 bits).
//! - the bound is finite at every point (it claims something everywhere);
//! - in the domain (reference vectors and random in-domain points) every output is within 1e-5
//!   of the `f64` map, relative to the larger of its value and its RMS, and the arithmetic alone
//!   (the same rounded inputs for both) everywhere, low thrust included (BENCHMARKS.md states
//!   both);
//! - BENCHMARKS.md holds the table `cargo run --release --example f32_accuracy` prints.

#[path = "support/doc_table.rs"]
#[allow(dead_code)] // its writer and command line are the examples'
mod doc_table;
#[path = "support/f32_accuracy.rs"]
mod f32_accuracy;

use f32_accuracy::{compare, points, tapes, PointSet};
use quadflat::maps::Map;

#[test]
fn every_f32_map_is_within_its_rounding_bound_everywhere() {
    let stats = f32_accuracy::measure();
    for s in &stats {
        let what = format!("{} `{}` over {}", s.map.name(), s.port, s.set.label());
        assert_eq!(s.unbounded, 0, "{what}: components without a finite bound");
        assert!(
            s.bound_ratio <= 1.0,
            "{what}: |f32 − f64| is {} times the bound",
            s.bound_ratio
        );
        // Quoted in BENCHMARKS.md (visible with --nocapture).
        println!("{what}: worst |Δ|/bound {:.2}", s.bound_ratio);
        if s.set != PointSet::LowThrust {
            assert!(
                s.end_to_end.error < 1e-5,
                "{what}: {:?} beyond 1e-5",
                s.end_to_end
            );
        }
        // The arithmetic alone, at low thrust too (BENCHMARKS.md: no reordering needed).
        assert!(
            s.arithmetic.error < 1e-5,
            "{what}: arithmetic alone {:?} beyond 1e-5",
            s.arithmetic
        );
    }

    let document = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/BENCHMARKS.md"))
        .expect("BENCHMARKS.md");
    let committed = f32_accuracy::table_in(&document).expect("BENCHMARKS.md has the f32 table");
    assert!(
        committed == f32_accuracy::table(&stats),
        "BENCHMARKS.md's f32 table is not what the maps give now: run \
         `cargo run --release --example f32_accuracy -- --write BENCHMARKS.md`"
    );
}

/// The bound tells 24-bit arithmetic from less: the f32 map run on inputs whose last 8 bits of
/// mantissa are cleared (as a 16-bit format would hold them) exceeds the bound derived for the
/// rounded inputs at most points of every map.
#[test]
fn sixteen_bit_inputs_exceed_the_bound() {
    for (&map, tape) in Map::ALL.iter().zip(&tapes()) {
        let points = points(map, PointSet::Reference);
        let mut caught = 0;
        for inputs in &points {
            #[allow(clippy::cast_possible_truncation)]
            let truncated: Vec<f64> = inputs
                .iter()
                .map(|&x| f64::from(f32::from_bits((x as f32).to_bits() & !0xFF)))
                .collect();
            let honest = compare(map, tape, inputs);
            // The f32 map at the truncated inputs, judged as if it had been given the rounded ones.
            let degraded = compare(map, tape, &truncated);
            let exceeded = honest
                .iter()
                .zip(&degraded)
                .any(|(h, d)| (d.single - h.same).abs() > h.same_bound);
            caught += usize::from(exceeded);
        }
        assert!(
            caught * 10 >= points.len() * 9,
            "{}: only {caught} of {} points caught",
            map.name(),
            points.len()
        );
    }
}
