//! `[sensors]` (quadsim's `sensors`: RotorPy's motion capture and IMU, seeded): bit-reproducible
//! runs, the refusals of the table, and the accelerometer fed to the estimator.

use quadsim::run::{simulate, RunOutcome};
use quadsim::scenario;

/// A hover at 1 m on a plant 10 % heavier than the model with a 72 ms motor lag (the
/// Crazyflie's), the estimator's controller at 1 kHz, `tables` appended.
fn hover(controller: &str, tables: &str) -> Result<scenario::Scenario, scenario::ScenarioError> {
    scenario::parse(
        &format!(
            r#"
            [simulation]
            end_time = 6.0
            [controller]
            sample_time = 1e-3
            gains = [50.0, 50.0, 50.0, 1.0]
            derivative_source = "estimator"
            {controller}
            [reference]
            kind = "hover"
            position = [0.0, 0.0, 1.0]
            [plant]
            mass_factor = 1.1
            motor_time_constant = 0.072
            [metrics]
            skip = 3.0
            {tables}
            "#
        ),
        "sensors",
    )
}

fn run(s: &scenario::Scenario) -> RunOutcome {
    let o = simulate(s).unwrap();
    assert!(o.divergence.is_none(), "{:?}", o.divergence);
    o
}

/// The same seed gives the same run bit for bit (every recorded state), another seed another
/// run; without `[sensors]` the measurements are exact (a third run).
#[test]
fn runs_are_bit_reproducible_by_seed() {
    let table = |seed: u64| format!("[sensors]\nseed = {seed}\nrate = 100.0");
    let states = |o: &RunOutcome| -> Vec<u64> {
        o.samples
            .iter()
            .flat_map(|s| s.chi.map(f64::to_bits))
            .collect()
    };
    let a = run(&hover("", &table(1)).unwrap());
    let b = run(&hover("", &table(1)).unwrap());
    let c = run(&hover("", &table(2)).unwrap());
    let exact = run(&hover("", "").unwrap());
    assert_eq!(states(&a), states(&b));
    assert_ne!(states(&a), states(&c));
    assert_ne!(states(&a), states(&exact));
}

/// Each refusal names its key: `[sensors]` beside `[noise]`, an accelerometer the controller
/// does not take, a rate that is no whole number of controller samples, a negative density.
#[test]
fn the_table_refuses_what_it_cannot_simulate() {
    let error = |controller: &str, tables: &str| hover(controller, tables).unwrap_err().to_string();
    let noise = error(
        "",
        "[noise]\nseed = 1\nposition = 1e-3\n[sensors]\nseed = 1",
    );
    assert!(noise.contains("`sensors`"), "{noise}");
    let accelerometer = error(
        "",
        "[sensors]\nseed = 1\n[sensors.accelerometer]\nnoise_density = 1e-3",
    );
    assert!(
        accelerometer.contains("sensors.accelerometer"),
        "{accelerometer}"
    );
    let rate = error("", "[sensors]\nseed = 1\nrate = 300.0");
    assert!(rate.contains("sensors.rate"), "{rate}");
    let density = error("", "[sensors]\nseed = 1\nposition_noise_density = -1.0");
    assert!(
        density.contains("sensors.position_noise_density"),
        "{density}"
    );
}

/// The accelerometer measures the disturbance directly ((E6) of quad_controller's `estimator`):
/// on the heavier, lagged hover with RotorPy's motion capture at 100 Hz (a fresh sample every 10
/// controller samples), fusing a 1 kHz accelerometer (noise density 1.444e-3 m/s²/√Hz) lowers
/// the RMS position error from 22.5 mm to 4.6 mm (measured, seed 4). Bound: below 0.8 ×
/// (an accelerometer sample rotated wrongly, or of the wrong sign, would raise it).
#[test]
fn the_accelerometer_lowers_the_error_on_slow_motion_capture() {
    let mocap = "[sensors]\nseed = 4\nrate = 100.0\n";
    let rms = |controller: &str, tables: &str| {
        let m = run(&hover(controller, tables).unwrap())
            .metrics
            .unwrap()
            .rms;
        (m.x * m.x + m.y * m.y + m.z * m.z).sqrt()
    };
    let estimator = "[controller.estimator]\nmotor_time_constant = 0.072\nmeasurement_rate = 100.0";
    let without = rms(estimator, mocap);
    let with = rms(
        &format!("{estimator}\naccelerometer_noise_density = 1.444e-3"),
        &format!("{mocap}[sensors.accelerometer]\nnoise_density = 1.444e-3"),
    );
    println!("RMS position error: {without:e} m mocap only, {with:e} m with the accelerometer");
    assert!(with < 0.8 * without, "{with} vs {without}");
}
