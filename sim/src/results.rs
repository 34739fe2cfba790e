//! A run's results: its `results.json` entry and its time-series CSV.

use crate::metrics::{Axes, Metrics};
use crate::name::ScenarioName;
use crate::run::RunOutcome;
use crate::scenario::{Condition, Scenario};
use quad_controller::schema::ScalarName;
use quad_controller::Linearization;
use serde::Serialize;
use std::io::{self, Write};

/// One `results.json` entry. The first six keys are the contract (`linearization`, `condition`,
/// `saturation`, `diverged`, `ise`, `isi`); the rest are extras.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResultEntry {
    /// "feedback" or "feedforward".
    pub linearization: Linearization,
    /// "nominal" or "perturbed".
    pub condition: Condition,
    /// Actuator limits on.
    pub saturation: bool,
    /// The run ended early (see `divergence`).
    pub diverged: bool,
    /// ISE per axis over the metrics window; `null` when the run diverged.
    pub ise: Option<Axes>,
    /// ISI over the metrics window; `null` when the run diverged.
    pub isi: Option<f64>,
    /// Scenario name.
    pub scenario: ScenarioName,
    /// RMS error per axis over the window; `null` when the run diverged.
    pub rms: Option<Axes>,
    /// Max |error| per axis over the window; `null` when the run diverged.
    pub max_abs_error: Option<Axes>,
    /// [start, end] of the metrics window \[s\]: the scenario's metrics start and end time.
    pub window: [f64; 2],
    /// Divergence time and cause, if any.
    pub divergence: Option<DivergenceEntry>,
    /// Fraction of samples with a clipped command.
    pub saturated_fraction: f64,
    /// Controller sample time \[s\].
    pub sample_time: f64,
    /// The controller's scalar, written only when it is not the default `f64`.
    #[serde(skip_serializing_if = "ScalarName::is_f64")]
    pub scalar: ScalarName,
    /// The precision of its inputs, written only when it is not the default `f64`.
    #[serde(skip_serializing_if = "ScalarName::is_f64")]
    pub controller_inputs: ScalarName,
    /// RK4 sub-steps per sample.
    pub substeps: u32,
    /// Scheduled end time \[s\].
    pub end_time: f64,
}

/// Divergence in `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DivergenceEntry {
    /// Time of detection \[s\].
    pub time: f64,
    /// Human-readable cause.
    pub cause: String,
}

impl ResultEntry {
    /// The entry of one run.
    pub fn new(scenario: &Scenario, outcome: &RunOutcome) -> Self {
        let m: Option<&Metrics> = outcome.metrics.as_ref();
        ResultEntry {
            linearization: scenario.controller().linearization,
            condition: scenario.condition(),
            saturation: scenario.saturation(),
            diverged: outcome.divergence.is_some(),
            ise: m.map(|m| m.ise),
            isi: m.map(|m| m.isi),
            scenario: scenario.name().clone(),
            rms: m.map(|m| m.rms),
            max_abs_error: m.map(|m| m.max_abs),
            window: [scenario.metrics_start(), scenario.end_time()],
            divergence: outcome.divergence.as_ref().map(|d| DivergenceEntry {
                time: d.time,
                cause: d.cause.to_string(),
            }),
            saturated_fraction: outcome.saturated_fraction,
            sample_time: scenario.controller().sample_time,
            scalar: scenario.controller_scalar(),
            controller_inputs: scenario.controller_inputs(),
            substeps: scenario.substeps(),
            end_time: scenario.end_time(),
        }
    }
}

/// Writes the decimated time series of a run as CSV with a header row (plain numbers, `.` as the
/// decimal separator, no quoting: readable by pandas `read_csv` and MATLAB `readtable`). Rotor
/// thrust columns appear only when the allocation is on.
pub fn write_csv(out: &mut (impl Write + ?Sized), outcome: &RunOutcome) -> io::Result<()> {
    let rotors = outcome.samples.iter().any(|s| s.rotor_thrusts.is_some());
    write!(
        out,
        "t,x,y,z,phi,theta,psi,vx,vy,vz,p,q,r,x_ref,y_ref,z_ref,psi_ref,ex,ey,ez,epsi,u1,u21,u22,u23"
    )?;
    if rotors {
        write!(out, ",F1,F2,F3,F4,saturated")?;
    }
    writeln!(out)?;
    for s in &outcome.samples {
        write!(out, "{}", s.t)?;
        for v in s
            .chi
            .iter()
            .chain(&s.reference)
            .chain(&s.error)
            .chain(&s.input)
        {
            write!(out, ",{v:e}")?;
        }
        if rotors {
            let f = s.rotor_thrusts.unwrap_or([f64::NAN; 4]);
            for v in f {
                write!(out, ",{v:e}")?;
            }
            write!(out, ",{}", u8::from(s.saturated))?;
        }
        writeln!(out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Condition;
    use quad_controller::Linearization;

    /// The names in titles are the names serde writes into results.json (and reads from files).
    #[test]
    fn enum_names_are_their_serde_names() {
        for l in [Linearization::Feedback, Linearization::Feedforward] {
            assert_eq!(serde_json::to_value(l).unwrap(), l.name());
        }
        for c in [Condition::Nominal, Condition::Perturbed] {
            assert_eq!(serde_json::to_value(c).unwrap(), c.name());
        }
    }

    /// A run that diverged has no indexes: `null` in results.json (the keys stay), the
    /// divergence time and cause beside them.
    #[test]
    fn a_diverged_run_has_null_indexes_and_its_divergence_time() {
        let scenario =
            crate::scenario::parse("[plant]\nmass_factor = 1.1\n", "fb_perturbed").unwrap();
        let outcome = RunOutcome {
            metrics: None,
            divergence: Some(crate::run::Divergence {
                time: 0.4719,
                cause: crate::run::DivergenceCause::NonFiniteState,
            }),
            samples: Vec::new(),
            saturated_fraction: 0.0,
            steps: 4719,
        };
        let entry = ResultEntry::new(&scenario, &outcome);
        let json = serde_json::to_value(&entry).unwrap();
        for key in ["ise", "isi", "rms", "max_abs_error"] {
            assert!(json[key].is_null(), "{key}: {json}");
        }
        assert_eq!(json["diverged"], true);
        assert_eq!(json["condition"], "perturbed");
        assert_eq!(json["divergence"]["time"], 0.4719);
        assert_eq!(json["divergence"]["cause"], "non-finite plant state");
    }
}
