//! One paper scenario run: `fb_nominal` (feedback linearization, nominal plant), 40 s at 10 kHz
//! control with RK4, through `quadsim::run::simulate` (the library call behind `quadsim run`,
//! which records decimated samples and metrics but writes no files).
//!
//! The 1,000-run campaign is one long measurement and is timed outside criterion; see
//! BENCHMARKS.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use quadsim::run::simulate;
use quadsim::scenario::paper_scenarios;

/// The scenario timed: the paper's first column (Table II, FB, nominal).
const SCENARIO: &str = "fb_nominal";

fn paper_run(c: &mut Criterion) {
    let scenario = paper_scenarios(&[])
        .expect("the compiled-in paper scenarios parse")
        .into_iter()
        .find(|s| s.name() == SCENARIO)
        .expect("fb_nominal is a paper scenario");
    let check = simulate(&scenario).expect("fb_nominal sets up");
    assert!(
        check.divergence.is_none(),
        "fb_nominal must not diverge: {:?}",
        check.divergence
    );
    let mut group = c.benchmark_group("paper_run");
    group.sample_size(10);
    group.bench_function(SCENARIO, |b| {
        b.iter(|| simulate(black_box(&scenario)).expect("fb_nominal sets up"));
    });
    group.finish();
}

criterion_group!(benches, paper_run);
criterion_main!(benches);
