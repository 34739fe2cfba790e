//! The Rust loop that the Python batch API (`python/`, `quadflat.flat_to_state(jets, params)`)
//! is measured against: one map over N = 10⁶ points stored contiguously (the 64 reference points
//! of `benches/maps.rs`, cycled), outputs pushed into a preallocated vector. The time per
//! iteration divided by N is the Rust loop's per-point cost (BENCHMARKS.md, "Python package").

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use quad_bench::implementations::{
    FlatMap, FlatToInputMap, FlatToStateMap, LinearizingLawMap, StateToFlatMap,
};
use quad_bench::points::Points;

const N: usize = 1_000_000;

fn bench_loop<M: FlatMap>(c: &mut Criterion, points: &Points)
where
    M::Input: Clone,
{
    let inputs: Vec<M::Input> = M::points(points).iter().cycle().take(N).cloned().collect();
    let mut outputs: Vec<M::Output> = Vec::with_capacity(N);
    let mut group = c.benchmark_group("batch_loop");
    group.sample_size(10);
    group.bench_function(M::NAME, |b| {
        b.iter(|| {
            outputs.clear();
            outputs.extend(black_box(&inputs).iter().map(M::rust));
            black_box(&outputs);
        });
    });
    group.finish();
}

fn batch_loop(c: &mut Criterion) {
    let points = Points::load().expect("the committed reference vectors parse");
    bench_loop::<FlatToStateMap>(c, &points);
    bench_loop::<FlatToInputMap>(c, &points);
    bench_loop::<StateToFlatMap>(c, &points);
    bench_loop::<LinearizingLawMap>(c, &points);
}

criterion_group!(benches, batch_loop);
criterion_main!(benches);
