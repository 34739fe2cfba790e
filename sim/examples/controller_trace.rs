//! Cross-check entry point of the Python package: a Rust closed loop, sample by sample.
//!
//! ```text
//! cargo run --release -p quadsim --example controller_trace -- SCENARIO.toml SAMPLES
//! ```
//!
//! Runs the scenario's controller (in its `[controller] scalar`: an `f32` one is given its inputs
//! rounded to `f32` and its command is printed widened back, exactly) on its plant (model (1) by
//! RK4, the scenario's substeps; no disturbance or noise: such scenarios are refused) for
//! SAMPLES samples from t = 0 and prints
//! one JSON object per sample: `t`, the measured `chi` and reference `jet` the controller was
//! given, and the command (`u1`, `u2`, `rotor_thrusts` or null, `saturated`, and the diagnostics
//! `z`, `sliding`, `v`, `xi`, `xi_dot`, `xi_ddot`), every float written so that it parses back to
//! the same double. `python/tests` feeds the same inputs to `quadflat.Controller` and requires
//! the same bits.

use std::io::Write;
use std::process::ExitCode;

use quad_controller::schema::ScalarName;
use quad_controller::{Command, Controller, Real};
use quadsim::plant::Plant;
use quadsim::run::initial_state;
use quadsim::scenario;
use serde_json::{json, Value};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("controller_trace: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, samples] = args.as_slice() else {
        return Err("usage: controller_trace SCENARIO.toml SAMPLES".into());
    };
    let samples: u64 = samples
        .parse()
        .map_err(|e| format!("SAMPLES `{samples}`: {e}"))?;
    let scenario = scenario::load(std::path::Path::new(path)).map_err(|e| e.to_string())?;
    if scenario.disturbance().is_some() || scenario.noise().is_some() {
        return Err("scenarios with a disturbance or noise are not supported".into());
    }
    match scenario.controller_scalar() {
        ScalarName::F64 => trace::<f64>(&scenario, samples),
        ScalarName::F32 => trace::<f32>(&scenario, samples),
    }
}

/// The closed loop with `Controller<R>`, its inputs rounded to `R`.
fn trace<R: Real>(scenario: &scenario::Scenario, samples: u64) -> Result<(), String> {
    let mut controller =
        Controller::<R>::try_from(*scenario.controller()).map_err(|e| e.to_string())?;
    let boundary = |x: &[f64; 12], jet: &[f64; 18]| (x.map(R::from_f64), jet.map(R::from_f64));
    let plant = Plant {
        params: *scenario.plant(),
        disturbance: None,
        terms: quadsim::plant::PlantTerms::NONE,
    };
    let ts = scenario.controller().sample_time;
    let mut chi = initial_state(scenario);
    let (chi0, jet0) = boundary(&chi, &scenario.reference().jet(0.0));
    controller
        .reset(R::from_f64(0.0), &chi0, &jet0)
        .map_err(|e| format!("reset: {e}"))?;
    let mut out = std::io::stdout().lock();
    for k in 0..samples {
        let t = k as f64 * ts;
        let jet = scenario.reference().jet(t);
        let (measured, reference) = boundary(&chi, &jet);
        let command = controller
            .step(R::from_f64(t), &measured, &reference)
            .map_err(|e| format!("sample {k}: {e}"))?
            .to_f64();
        writeln!(out, "{}", record(t, &chi, &jet, &command)).map_err(|e| e.to_string())?;
        plant.advance(
            t,
            &mut chi,
            command.u1,
            &command.u2,
            ts,
            scenario.substeps(),
        );
    }
    Ok(())
}

fn record(t: f64, chi: &[f64; 12], jet: &[f64; 18], command: &Command) -> Value {
    let d = &command.diagnostics;
    json!({
        "t": t,
        "chi": chi,
        "jet": jet,
        "u1": command.u1,
        "u2": command.u2,
        "rotor_thrusts": command.rotor_thrusts,
        "saturated": command.saturated,
        "z": d.z,
        "sliding": d.sliding,
        "v": d.v,
        "xi": d.xi,
        "xi_dot": d.xi_dot,
        "xi_ddot": d.xi_ddot,
    })
}
