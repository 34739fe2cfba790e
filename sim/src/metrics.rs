//! Performance indexes of Section V over a time window: ISE = ∫ e² dt per axis (x, y, z, ψ) and
//! ISI = ∫ |u|² dt with u = (u1, u21, u22, u23), plus RMS and maximum absolute errors.
//!
//! The paper computes both "considering only the steady state evolution, i.e., skipping the first
//! ten seconds"; the window start is configurable, the window ends with the run.

use crate::bounds::{MIN_WINDOW_SAMPLES, WINDOW_SLACK};
use serde::{Deserialize, Serialize};

/// A metrics window with fewer than [`MIN_WINDOW_SAMPLES`] error samples: its integrals would
/// be zero and look perfect, so it has no indexes.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "the metrics window from {window_start} s holds {samples} error sample(s); at least \
     {MIN_WINDOW_SAMPLES} are needed"
)]
pub struct DegenerateWindow {
    /// Start of the window, in seconds.
    pub window_start: f64,
    /// Error samples in it.
    pub samples: u64,
}

/// Per-axis values for x, y, z, ψ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// x axis.
    pub x: f64,
    /// y axis.
    pub y: f64,
    /// z axis.
    pub z: f64,
    /// Yaw.
    pub psi: f64,
}

impl Axes {
    /// From `[x, y, z, ψ]`.
    pub fn from_array(a: [f64; 4]) -> Self {
        Axes {
            x: a[0],
            y: a[1],
            z: a[2],
            psi: a[3],
        }
    }

    /// As `[x, y, z, ψ]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.x, self.y, self.z, self.psi]
    }
}

/// The indexes of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Start of the window \[s\].
    pub window_start: f64,
    /// End of the window \[s\] (the end of the run, or the divergence time).
    pub window_end: f64,
    /// ISE per axis [m² s] (ψ: [rad² s]).
    pub ise: Axes,
    /// ISI [N² s, mixed with (N m)² s as in the paper].
    pub isi: f64,
    /// RMS error per axis over the window, √(ISE / window length).
    pub rms: Axes,
    /// Maximum absolute error per axis over the window.
    pub max_abs: Axes,
}

/// Accumulates the indexes sample by sample, without allocation.
///
/// Errors are sampled at the controller instants and integrated with the trapezoidal rule
/// (error O(Ts²)); the input is held over each sample interval (zero-order hold), so its integral
/// Σ |u_k|² Ts is exact.
#[derive(Clone, Copy, Debug)]
pub struct MetricsAccumulator {
    window_start: f64,
    /// Time and squared error of the previous sample in the window.
    previous: Option<(f64, [f64; 4])>,
    first_time: Option<f64>,
    samples: u64,
    last_time: f64,
    ise: [f64; 4],
    isi: f64,
    max_abs: [f64; 4],
}

impl MetricsAccumulator {
    /// A new accumulator whose window opens at `window_start`.
    pub fn new(window_start: f64) -> Self {
        MetricsAccumulator {
            window_start,
            previous: None,
            first_time: None,
            samples: 0,
            last_time: window_start,
            ise: [0.0; 4],
            isi: 0.0,
            max_abs: [0.0; 4],
        }
    }

    fn in_window(&self, t: f64) -> bool {
        // Sample times are k·Ts; the slack absorbs their rounding (≈1e-15 s), not a sample.
        t >= self.window_start - WINDOW_SLACK
    }

    /// The tracking error e = σ − σ* (x, y, z, ψ) sampled at time `t` (increasing).
    pub fn add_error(&mut self, t: f64, error: [f64; 4]) {
        if !self.in_window(t) {
            return;
        }
        let squared = error.map(|e| e * e);
        if let Some((t_prev, squared_prev)) = self.previous {
            let half_dt = 0.5 * (t - t_prev);
            for ((ise, a), b) in self.ise.iter_mut().zip(squared_prev).zip(squared) {
                *ise += half_dt * (a + b);
            }
        } else {
            self.first_time = Some(t);
        }
        for (m, e) in self.max_abs.iter_mut().zip(&error) {
            *m = m.max(e.abs());
        }
        self.previous = Some((t, squared));
        self.last_time = t;
        self.samples += 1;
    }

    /// The input u = (u1, u21, u22, u23) applied (held) over [t, t + duration).
    pub fn add_held_input(&mut self, t: f64, duration: f64, input: [f64; 4]) {
        if !self.in_window(t) {
            return;
        }
        self.isi += duration * input.iter().map(|u| u * u).sum::<f64>();
    }

    /// The indexes so far; an error when the window holds fewer than two error samples.
    pub fn finish(&self) -> Result<Metrics, DegenerateWindow> {
        let (Some(start), true) = (self.first_time, self.samples >= MIN_WINDOW_SAMPLES) else {
            return Err(DegenerateWindow {
                window_start: self.window_start,
                samples: self.samples,
            });
        };
        // Two samples at increasing times: a positive length.
        let length = self.last_time - start;
        let rms = self.ise.map(|v| (v / length).sqrt());
        Ok(Metrics {
            window_start: self.window_start,
            window_end: self.last_time,
            ise: Axes::from_array(self.ise),
            isi: self.isi,
            rms: Axes::from_array(rms),
            max_abs: Axes::from_array(self.max_abs),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ise_of_known_signals() {
        // e = (t, sin t, 1, 0) on [10, 12] (samples from 0): ∫ t² = (12³ − 10³)/3, ∫ sin² t =
        // 1 − (sin 24 − sin 20)/4, ∫ 1 = 2. Trapezoid error ≤ (b−a) dt² max|f''|/12 ≈ 1e-5 at
        // dt = 5e-3 for t² (f'' = 2 → 2·2.5e-5/12·2 ≈ 8e-6); tolerance 1e-4 absolute.
        let dt = 5e-3;
        let mut acc = MetricsAccumulator::new(10.0);
        for k in 0..=2400 {
            let t = k as f64 * dt;
            acc.add_error(t, [t, t.sin(), 1.0, 0.0]);
        }
        let m = acc.finish().unwrap();
        assert_relative_eq!(m.ise.x, (1728.0 - 1000.0) / 3.0, epsilon = 1e-4);
        let sin_sq = 1.0 - (24f64.sin() - 20f64.sin()) / 4.0;
        assert_relative_eq!(m.ise.y, sin_sq, epsilon = 1e-4);
        assert_relative_eq!(m.ise.z, 2.0, epsilon = 1e-9);
        assert_eq!(m.ise.psi, 0.0);
        assert_relative_eq!(m.rms.z, 1.0, epsilon = 1e-9);
        assert_relative_eq!(m.max_abs.x, 12.0, epsilon = 1e-9);
        assert_relative_eq!(m.window_end, 12.0, epsilon = 1e-9);
    }

    #[test]
    fn isi_of_a_held_input_is_exact_and_skips_the_transient() {
        // u = (k, 1, 0, 2) held for 0.1 s from t = k·0.1: only intervals starting at t ≥ 1 count.
        let mut acc = MetricsAccumulator::new(1.0);
        for k in 0..20 {
            let t = k as f64 * 0.1;
            acc.add_held_input(t, 0.1, [k as f64, 1.0, 0.0, 2.0]);
        }
        let expected: f64 = (10..20).map(|k| 0.1 * (f64::from(k).powi(2) + 5.0)).sum();
        acc.add_error(1.0, [0.0; 4]);
        acc.add_error(2.0, [0.0; 4]);
        assert_relative_eq!(acc.finish().unwrap().isi, expected, max_relative = 1e-12);
    }

    #[test]
    fn a_window_of_fewer_than_two_samples_has_no_indexes() {
        let mut acc = MetricsAccumulator::new(1.0);
        acc.add_error(0.5, [1.0; 4]); // before the window
        assert_eq!(acc.finish().unwrap_err().samples, 0);
        acc.add_error(1.0, [1.0; 4]);
        assert_eq!(acc.finish().unwrap_err().samples, 1);
        acc.add_error(1.5, [1.0; 4]);
        assert_relative_eq!(acc.finish().unwrap().ise.x, 0.5);
    }
}
