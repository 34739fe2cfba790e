//! The host side of the MCU check (scripts/mcu/check.sh):
//!
//! ```text
//! quadflat-mcu-host record OUT.bin                 the test vectors: a closed loop, recorded
//! quadflat-mcu-host replay VECTORS.bin             the replay's lines, f32 then f64
//! quadflat-mcu-host compare VECTORS.bin MCU.txt    the MCU's lines against the host's replay
//! quadflat-mcu-host corrupt IN.bin OUT.bin K       IN with 1 cm added to x of sample K
//! ```
//!
//! `record` closes the loop of the MCU's controller (`quadflat_mcu_replay::config`, in f32) on
//! model (1) — RK4, 10 steps per sample, the vehicle's mass and inertia 5 % above the
//! controller's model — along a small helix from 3 cm and 0.1 rad off it, for 500 samples
//! (1 s at 500 Hz), and writes every sample's inputs (`quadflat_mcu_replay::vectors`). The
//! committed `mcu/vectors/closed_loop.bin` is its output (check.sh re-records and compares), so a
//! change of the controller's numbers shows there as a re-recorded file to review.
//!
//! `compare` replays the vectors here with each controller of `config::Setup` (the rule's
//! differentiators, the estimator) in f32 and f64 and requires the MCU's lines of each run to be
//! these, bit for bit; it prints one summary line per run and exits with status 1 on a
//! difference (naming the run and the step) or a missing line, 2 on a usage or file error. The
//! estimator's runs replay the recorded inputs open loop (the vectors were recorded with the
//! differentiators' controller): a comparison of two builds' arithmetic, not a flight. It also
//! replays the first (f32, differentiators) run through the C ABI (`quadflat-ffi`: the configuration as a
//! `QuadflatConfig`, the controller in `QuadflatController` storage) and requires its commands to
//! be the Rust replay's, bit for bit.
use std::fs;
use std::process::ExitCode;

use quad_controller::Controller;
use quadflat::maps;
use quadflat::maps::layout::{chi, jet};
use quadflat::model::Params;
use quadflat::testing::rk4_model;
use quadflat::trajectory::Helix;
use quadflat_mcu_replay::config::{self, Setup};
use quadflat_mcu_replay::replay::{replay_lines, Named, Run};
use quadflat_mcu_replay::vectors::{self, Sample, Vectors};

/// Samples recorded: 1 s at the firmware's 500 Hz.
const SAMPLES: usize = 500;
/// RK4 steps per sample.
const SUBSTEPS: usize = 10;
/// The plant's mass and inertia over the controller's model.
const PLANT_SCALE: f64 = 1.05;

/// The reference: a helix of 0.3 m radius at 0.25 Hz climbing 0.1 m/s from 1 m, its yaw
/// turning at 0.5 rad/s (snap r ω⁴ ≈ 1.8 m/s⁴, inside the rule's 20 m/s⁴ bound).
const REFERENCE: Helix = Helix {
    start_time: 0.0,
    center: [0.0, 0.0],
    radius: 0.3,
    angular_rate: 0.5 * core::f64::consts::PI,
    climb_rate: 0.1,
    altitude: 1.0,
    yaw: 0.0,
    yaw_rate: 0.5,
};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = match args.as_slice() {
        ["record", out] => record(out).map(|()| true),
        ["replay", path] => replay(path).map(|()| true),
        ["compare", path, mcu] => compare(path, mcu),
        ["corrupt", input, out, k] => corrupt(input, out, k).map(|()| true),
        _ => Err(
            "usage: quadflat-mcu-host record OUT | replay VECTORS | compare VECTORS MCU_OUTPUT | corrupt IN OUT K"
                .into(),
        ),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(message) => {
            eprintln!("quadflat-mcu-host: {message}");
            ExitCode::from(2)
        }
    }
}

fn to_f32<const N: usize>(x: &[f64; N]) -> [f32; N] {
    x.map(|v| v as f32)
}

fn record(out: &str) -> Result<(), String> {
    let config = config::config().map_err(|e| format!("configuration: {e:?}"))?;
    let mut controller =
        Controller::<f32>::try_from(config).map_err(|e| format!("configuration: {e}"))?;
    let nominal = config.nominal;
    let plant = Params {
        mass: PLANT_SCALE * nominal.mass,
        inertia: nominal.inertia.map(|i| PLANT_SCALE * i),
        ..nominal
    };
    let ts = config.sample_time;
    let mut state = maps::flat_to_state(&REFERENCE.jet(0.0), &nominal.to_array()).chi;
    state[chi::X] += 0.03;
    state[chi::Y] -= 0.02;
    state[chi::Z] -= 0.03;
    state[chi::PSI] += 0.1;
    let mut bytes = vectors::header(SAMPLES as u32).to_vec();
    for k in 0..SAMPLES {
        let t = k as f64 * ts;
        let sample = Sample {
            t: t as f32,
            chi: to_f32(&state),
            jet: to_f32(&REFERENCE.jet(t)),
        };
        if k == 0 {
            controller
                .reset(sample.t, &sample.chi, &sample.jet)
                .map_err(|e| format!("reset: {e}"))?;
        }
        let command = controller
            .step(sample.t, &sample.chi, &sample.jet)
            .map_err(|e| format!("step {k}: {e}"))?;
        bytes.extend_from_slice(&vectors::encode(&sample));
        let u1 = f64::from(command.u1);
        let u2 = command.u2.map(f64::from);
        for _ in 0..SUBSTEPS {
            state = rk4_model(&state, u1, &u2, ts / SUBSTEPS as f64, &plant);
        }
    }
    let end = REFERENCE.jet(SAMPLES as f64 * ts);
    let error =
        [(chi::X, jet::X), (chi::Y, jet::Y), (chi::Z, jet::Z)].map(|(i, j)| state[i] - end[j]);
    fs::write(out, &bytes).map_err(|e| format!("{out}: {e}"))?;
    eprintln!(
        "recorded {SAMPLES} samples to {out}; final position error [{:.2e}, {:.2e}, {:.2e}] m",
        error[0], error[1], error[2]
    );
    Ok(())
}

fn read_vectors(path: &str) -> Result<Vec<u8>, String> {
    let bytes = fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    Vectors::parse(&bytes).map_err(|e| format!("{path}: {e}"))?;
    Ok(bytes)
}

/// One run's name and the host's lines of it.
struct HostRun {
    name: String,
    lines: String,
}

/// The host's lines of `run` on `vectors`.
fn host_run<R: Named>(setup: Setup, vectors: Vectors<'_>) -> Result<HostRun, String> {
    let run = Run::<R>::new(setup);
    let config = setup
        .config()
        .map_err(|e| format!("configuration of {run}: {e:?}"))?;
    let mut lines = String::new();
    replay_lines(&mut lines, &run, config, vectors).map_err(|e| e.to_string())?;
    Ok(HostRun {
        name: run.to_string(),
        lines,
    })
}

/// The host's runs of the vectors in `bytes`, in the firmware's order: each setup in f32, then
/// f64.
fn host_runs(bytes: &[u8]) -> Result<Vec<HostRun>, String> {
    let vectors = Vectors::parse(bytes).map_err(|e| e.to_string())?;
    let mut runs = Vec::new();
    for setup in Setup::ALL {
        runs.push(host_run::<f32>(setup, vectors)?);
        runs.push(host_run::<f64>(setup, vectors)?);
    }
    Ok(runs)
}

fn replay(path: &str) -> Result<(), String> {
    let bytes = read_vectors(path)?;
    for run in host_runs(&bytes)? {
        print!("{}", run.lines);
    }
    Ok(())
}

/// One run's comparison: `true` if the MCU printed exactly the host's lines.
fn compare_run(host: &HostRun, mcu: &str) -> bool {
    let name = &host.name;
    let prefix = format!("{name} ");
    let mcu_lines: Vec<&str> = mcu.lines().filter(|l| l.starts_with(&prefix)).collect();
    let host_lines: Vec<&str> = host.lines.lines().collect();
    for (k, expected) in host_lines.iter().enumerate() {
        match mcu_lines.get(k) {
            Some(got) if got == expected => {}
            Some(got) => {
                println!("{name} step {k} differs:\n  mcu  {got}\n  host {expected}");
                return false;
            }
            None => {
                println!(
                    "{name}: the MCU printed {} of the host's {} lines",
                    mcu_lines.len(),
                    host_lines.len()
                );
                return false;
            }
        }
    }
    if mcu_lines.len() != host_lines.len() {
        println!(
            "{name}: the MCU printed {} lines, the host {}",
            mcu_lines.len(),
            host_lines.len()
        );
        return false;
    }
    let errors = host_lines.iter().filter(|l| !l.contains(" ok ")).count();
    println!(
        "{name}: {} steps bit-equal on the MCU and the host ({errors} of them errors)",
        host_lines.len()
    );
    true
}

fn compare(path: &str, mcu: &str) -> Result<bool, String> {
    let bytes = read_vectors(path)?;
    let mcu = fs::read_to_string(mcu).map_err(|e| format!("{mcu}: {e}"))?;
    let runs = host_runs(&bytes)?;
    // Every run compared (no short circuit: each prints its summary).
    let equal: Vec<bool> = runs.iter().map(|run| compare_run(run, &mcu)).collect();
    let equal = equal.iter().all(|&e| e);
    let abi_equal = compare_abi(&bytes, &runs[0].lines)?;
    Ok(equal && abi_equal)
}

/// The f32 replay through the C ABI: its commands (u1, u2) against the Rust replay's lines.
fn compare_abi(bytes: &[u8], rust_lines: &str) -> Result<bool, String> {
    use quadflat_ffi::controller::{
        quadflat_controller_init, quadflat_controller_reset, quadflat_controller_step,
    };
    use quadflat_ffi::{QuadflatCommand, QuadflatConfig, QuadflatController, QuadflatStatus};

    let vectors = Vectors::parse(bytes).map_err(|e| e.to_string())?;
    let config = config::config().map_err(|e| format!("configuration: {e:?}"))?;
    let c_config = QuadflatConfig::from_config(&config);
    let mut storage = Box::new(QuadflatController {
        words: [0; quadflat_ffi::QUADFLAT_CONTROLLER_WORDS],
    });
    let s0 = vectors.sample(0);
    // SAFETY: valid pointers to initialized values of the types the C ABI takes.
    let status = unsafe {
        match quadflat_controller_init(&mut *storage, &c_config, std::ptr::null_mut(), 0) {
            QuadflatStatus::Ok => {
                quadflat_controller_reset(&mut *storage, s0.t, s0.chi.as_ptr(), s0.jet.as_ptr())
            }
            other => other,
        }
    };
    if status != QuadflatStatus::Ok {
        println!("C ABI: no controller ({status:?})");
        return Ok(false);
    }
    for (k, line) in rust_lines.lines().enumerate() {
        let s = vectors.sample(k);
        let mut command = QuadflatCommand::default();
        // SAFETY: as above.
        let status = unsafe {
            quadflat_controller_step(
                &mut *storage,
                s.t,
                s.chi.as_ptr(),
                s.jet.as_ptr(),
                &mut command,
            )
        };
        let values = [
            command.thrust,
            command.torque[0],
            command.torque[1],
            command.torque[2],
        ]
        .map(|x| format!("{:016x}", f64::from(x).to_bits()))
        .join(" ");
        let expected = line
            .split(' ')
            .skip(3)
            .take(4)
            .collect::<Vec<_>>()
            .join(" ");
        if status != QuadflatStatus::Ok || values != expected {
            println!("C ABI step {k} differs: {status:?} {values}, Rust {expected}");
            return Ok(false);
        }
    }
    println!(
        "C ABI: {} steps' commands bit-equal to the Rust f32 replay on the host",
        vectors.len()
    );
    Ok(true)
}

fn corrupt(input: &str, out: &str, k: &str) -> Result<(), String> {
    let mut bytes = read_vectors(input)?;
    let vectors = Vectors::parse(&bytes).map_err(|e| e.to_string())?;
    let k: usize = k.parse().map_err(|e| format!("K `{k}`: {e}"))?;
    if k >= vectors.len() {
        return Err(format!("K = {k}: the file has {} samples", vectors.len()));
    }
    let mut sample = vectors.sample(k);
    sample.chi[chi::X] += 0.01;
    let at = vectors::HEADER_LEN + k * vectors::SAMPLE_LEN;
    bytes[at..at + vectors::SAMPLE_LEN].copy_from_slice(&vectors::encode(&sample));
    fs::write(out, &bytes).map_err(|e| format!("{out}: {e}"))
}
