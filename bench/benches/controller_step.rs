//! One `Controller::step` for the four combinations of linearization (Fig. 2 feedback, Fig. 3
//! feedforward) and derivative source (model-based, Levant differentiators), with the paper's
//! configuration otherwise.
//!
//! Realistic inputs and internal state: the setup closes the loop on the paper's helix with model
//! (1) (`quadsim::plant`, RK4, nominal parameters), starting 1 cm / 10 mrad off the reference,
//! lets it settle for `SETTLE_STEPS`, then records `RECORDED_STEPS` samples (t, χ, reference jet)
//! and clones the controller. The bench replays those samples in order on a clone of that
//! controller: since the controller is deterministic, its internal state (ξ, ξ̇, differentiator
//! estimates) during the replay is exactly the closed-loop one. Restoring the clone at each
//! wrap-around is not timed (`iter_custom`).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use quad_controller::{
    Controller, ControllerConfig, DerivativeSource, DifferentiatorConfig, Linearization,
};
use quadflat::maps::layout;
use quadsim::plant::Plant;
use quadsim::reference::Helix;

/// Samples before recording: 0.5 s at 10 kHz, past the initial transient of the 1 cm offset.
const SETTLE_STEPS: usize = 5_000;
/// Samples replayed: 0.1 s of flight (about 250 KiB of inputs, L2-resident).
const RECORDED_STEPS: usize = 1_000;
/// Start on the helix well after its start time (5 s), away from the paper's step.
const START_TIME: f64 = 10.0;

/// One recorded controller input.
struct Sample {
    t: f64,
    chi: [f64; 12],
    reference: [f64; 18],
}

/// The controller just before the first recorded sample, and the samples.
struct Recording {
    controller: Controller,
    samples: Vec<Sample>,
}

fn record(config: ControllerConfig) -> Recording {
    let helix = Helix::PAPER;
    let plant = Plant {
        params: config.nominal,
        disturbance: None,
        terms: quadsim::plant::PlantTerms::NONE,
    };
    let ts = config.sample_time;
    let jet0 = helix.jet(START_TIME);
    let mut chi = quadflat::maps::flat_to_state(&jet0, &config.nominal.to_array()).chi;
    for (i, offset) in [
        (layout::chi::X, 0.01),
        (layout::chi::Y, -0.01),
        (layout::chi::Z, 0.01),
        (layout::chi::PSI, 0.01),
    ] {
        chi[i] += offset;
    }
    let mut controller = Controller::new(config).expect("the paper's configuration is valid");
    controller
        .reset(START_TIME, &chi, &jet0)
        .expect("the start state is in the domain");
    let mut samples = Vec::with_capacity(RECORDED_STEPS);
    let mut snapshot = None;
    for k in 0..SETTLE_STEPS + RECORDED_STEPS {
        let t = START_TIME + k as f64 * ts;
        let reference = helix.jet(t);
        if k == SETTLE_STEPS {
            snapshot = Some(controller.clone());
        }
        let command = controller
            .step(t, &chi, &reference)
            .expect("the closed loop stays in the domain");
        if k >= SETTLE_STEPS {
            samples.push(Sample { t, chi, reference });
        }
        plant.advance(t, &mut chi, command.u1, &command.u2, ts, 1);
    }
    let end = helix.jet(START_TIME + (SETTLE_STEPS + RECORDED_STEPS) as f64 * ts);
    let error = (chi[layout::chi::X] - end[layout::jet::X]).abs();
    assert!(
        error < 0.05,
        "the recorded loop tracks the helix (x error {error} m)"
    );
    Recording {
        controller: snapshot.expect("recorded after settling"),
        samples,
    }
}

/// Time of `iters` steps replaying the recording from its start (wrapping around as needed).
fn replay(recording: &Recording, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut remaining = iters;
    while remaining > 0 {
        let n = remaining.min(RECORDED_STEPS as u64) as usize;
        let mut controller = recording.controller.clone();
        let start = Instant::now();
        for s in &recording.samples[..n] {
            black_box(controller.step(black_box(s.t), black_box(&s.chi), black_box(&s.reference)))
                .expect("the replay repeats the recorded, successful steps");
        }
        total += start.elapsed();
        remaining -= n as u64;
    }
    total
}

fn controller_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller_step");
    let sources = [
        ("model", DerivativeSource::Model),
        (
            "differentiator",
            DerivativeSource::Differentiator(DifferentiatorConfig::PAPER),
        ),
    ];
    for (linearization_name, linearization) in [
        ("feedback", Linearization::Feedback),
        ("feedforward", Linearization::Feedforward),
    ] {
        for (source_name, source) in sources {
            let config = ControllerConfig {
                derivative_source: source,
                ..ControllerConfig::paper(linearization)
            };
            let recording = record(config);
            group.bench_function(format!("{linearization_name}+{source_name}"), |b| {
                b.iter_custom(|iters| replay(&recording, iters));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, controller_step);
criterion_main!(benches);
