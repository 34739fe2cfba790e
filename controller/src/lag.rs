//! Motor-lag compensation (issue 20): make actuators with a first-order lag `τ` respond with a
//! shorter time constant `τ_c`, by commanding ahead of them.
//!
//! The law (Eq. 7–11) computes the input it wants *applied* over the next sample, `d`; a motor
//! with `τ ẏ = c − y` (RotorPy's rotor speeds, `τ_m ω̇ = ω_cmd − ω`; quadsim's lagged (u1, u2),
//! `[plant] motor_time_constant`) applies it late, so the chain's relative degree grows by one and
//! the applied snap is roughly the law's v delayed by τ. For a command `c` held over a sample of
//! length Ts, the actuator moves exactly from `y_k` to
//!
//! ```text
//! y_{k+1} = c + (y_k − c) a,          a = e^(−Ts/τ).
//! ```
//!
//! The compensator chooses `c` so that `y` follows `d` as a first-order lag of time constant
//! `τ_c ≤ τ` would, `y_{k+1} = d + (y_k − d) a_c` with `a_c = e^(−Ts/τ_c)`, i.e.
//!
//! ```text
//! c = y_k + g (d − y_k),              g = (1 − a_c) / (1 − a)  (≈ τ/τ_c for Ts ≪ τ_c),
//! ```
//!
//! clipped to the actuator's limits. `τ_c = τ` gives `c = d` (no compensation), `τ_c = 0` the
//! dead-beat inverse (`y_{k+1} = d`: the exact inversion of the lag). `y_k` is the actuator's
//! measured value when one is given (an inner loop on measured rotor speeds), else the
//! compensator's own prediction, advanced with the *clipped* command, so the prediction never
//! winds up against a limit: after a saturation the actuator and the prediction agree and the
//! compensation resumes from where the actuator really is.
//!
//! The gain g multiplies every change of `d`, the sliding term's switching included; the design
//! rule ([`crate::design`](mod@crate::design)) chooses τ_c so that the amplified switching stays within the
//! authority it grants the law.

use crate::config::ConfigError;

/// Actuator channels of a quadrotor (four rotors, or the inputs u1, u21, u22, u23).
pub const CHANNELS: usize = 4;

/// The motors' first-order lag and the time constant the compensation gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorLag {
    /// τ \[s\]: the actuators' time constant (RotorPy's `tau_m`), > 0.
    pub time_constant: f64,
    /// τ_c \[s\] in [0, τ]: the time constant the compensated actuators show.
    pub compensated_time_constant: f64,
}

impl MotorLag {
    /// `τ` finite and > 0, `τ_c` finite in [0, τ] (the error names the field).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let tau = self.time_constant;
        if !(tau.is_finite() && tau > 0.0) {
            return Err(ConfigError::InvalidValue {
                field: "motor_lag.time_constant",
                value: tau,
                expected: "a finite value > 0",
            });
        }
        let tau_c = self.compensated_time_constant;
        if !(tau_c.is_finite() && (0.0..=tau).contains(&tau_c)) {
            return Err(ConfigError::InvalidValue {
                field: "motor_lag.compensated_time_constant",
                value: tau_c,
                expected: "a finite value in [0, motor_lag.time_constant]",
            });
        }
        Ok(())
    }

    /// The gain `g = (1 − e^(−Ts/τ_c)) / (1 − e^(−Ts/τ))` of the module doc (1 for τ_c = τ).
    pub fn gain(&self, sample_time: f64) -> f64 {
        let a = libm::exp(-sample_time / self.time_constant);
        let a_c = if self.compensated_time_constant > 0.0 {
            libm::exp(-sample_time / self.compensated_time_constant)
        } else {
            0.0
        };
        (1.0 - a_c) / (1.0 - a)
    }
}

/// What the compensator commands for one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LagCommand {
    /// The command per channel, within its limits.
    pub command: [f64; CHANNELS],
    /// Per channel: whether the limits clipped the compensated command.
    pub saturated: [bool; CHANNELS],
}

impl LagCommand {
    /// Whether any channel was clipped.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}

/// The compensator of the module doc: its constants and the predicted actuator values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LagCompensator {
    /// `a = e^(−Ts/τ)`.
    decay: f64,
    /// `g` (module doc).
    gain: f64,
    /// The actuators' values at the current sample as predicted from the past commands.
    predicted: [f64; CHANNELS],
}

impl LagCompensator {
    /// A compensator for `lag` (validated by the caller, e.g. [`MotorLag::validate`]) at sample
    /// time `sample_time` > 0, the actuators starting at `applied`.
    pub fn new(lag: &MotorLag, sample_time: f64, applied: [f64; CHANNELS]) -> Self {
        LagCompensator {
            decay: libm::exp(-sample_time / lag.time_constant),
            gain: lag.gain(sample_time),
            predicted: applied,
        }
    }

    /// The actuators' values at the current sample as the compensator predicts them.
    pub fn predicted(&self) -> &[f64; CHANNELS] {
        &self.predicted
    }

    /// The command for the next sample that makes the actuators follow `desired` with the time
    /// constant τ_c, starting from `measured` (their values now) if given, else from the
    /// prediction; each channel clipped to `limits[i] = [low, high]` (`low ≤ high`). Advances
    /// the prediction over the sample with the clipped command.
    pub fn command(
        &mut self,
        desired: &[f64; CHANNELS],
        measured: Option<&[f64; CHANNELS]>,
        limits: &[[f64; 2]; CHANNELS],
    ) -> LagCommand {
        self.command_with(desired, measured, |wanted| {
            core::array::from_fn(|i| wanted[i].clamp(limits[i][0], limits[i][1]))
        })
    }

    /// [`LagCompensator::command`] with the limits applied by `clip` (the compensated command
    /// in, what is sent out: e.g. a rotor allocation's coupled limits); a channel is saturated
    /// where `clip` changed it.
    pub fn command_with(
        &mut self,
        desired: &[f64; CHANNELS],
        measured: Option<&[f64; CHANNELS]>,
        clip: impl FnOnce(&[f64; CHANNELS]) -> [f64; CHANNELS],
    ) -> LagCommand {
        let current = *measured.unwrap_or(&self.predicted);
        let wanted: [f64; CHANNELS] =
            core::array::from_fn(|i| current[i] + self.gain * (desired[i] - current[i]));
        let command = clip(&wanted);
        for i in 0..CHANNELS {
            self.predicted[i] = command[i] + (current[i] - command[i]) * self.decay;
        }
        LagCommand {
            command,
            saturated: core::array::from_fn(|i| command[i] != wanted[i]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FREE: [[f64; 2]; CHANNELS] = [[f64::NEG_INFINITY, f64::INFINITY]; CHANNELS];

    /// The actuator itself, integrated independently: `τ ẏ = c − y` over `ts` by 1000 RK4 steps
    /// (not the closed form the compensator uses).
    fn actuator(y: f64, c: f64, tau: f64, ts: f64) -> f64 {
        let h = ts / 1000.0;
        let f = |y: f64| (c - y) / tau;
        let mut y = y;
        for _ in 0..1000 {
            let k1 = f(y);
            let k2 = f(y + 0.5 * h * k1);
            let k3 = f(y + 0.5 * h * k2);
            let k4 = f(y + h * k3);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        y
    }

    /// A step of the desired value: the compensated actuator follows `1 − e^(−t/τ_c)` (the
    /// response of the faster motor), not the plant's `1 − e^(−t/τ)`, and never overshoots.
    #[test]
    fn the_actuator_follows_the_compensated_time_constant() {
        let (tau, tau_c, ts) = (0.072, 0.02, 1e-3);
        let lag = MotorLag {
            time_constant: tau,
            compensated_time_constant: tau_c,
        };
        let mut c = LagCompensator::new(&lag, ts, [0.0; 4]);
        let mut y = [0.0; 4];
        for k in 1..=100 {
            let cmd = c.command(&[1.0, -2.0, 0.0, 3.0], None, &FREE);
            assert!(!cmd.any_saturated());
            for i in 0..4 {
                y[i] = actuator(y[i], cmd.command[i], tau, ts);
            }
            let t = k as f64 * ts;
            let expected = 1.0 - (-t / tau_c).exp();
            approx::assert_abs_diff_eq!(y[0], expected, epsilon = 1e-12);
            approx::assert_abs_diff_eq!(y[1], -2.0 * expected, epsilon = 1e-12);
            assert_eq!(y[2], 0.0);
            approx::assert_abs_diff_eq!(c.predicted()[..], y[..], epsilon = 1e-12);
        }
        // Without compensation the same 100 ms leave the plant's lag: 1 − e^(−0.1/0.072) = 0.75.
        assert!((1.0 - (-0.1_f64 / tau).exp()) < 0.76 && y[0] > 0.99);
    }

    /// τ_c = τ: the command is the desired value itself; τ_c = 0: dead-beat (the actuator is at
    /// the desired value after one sample).
    #[test]
    fn no_compensation_and_dead_beat() {
        let (tau, ts) = (0.05, 1e-3);
        let same = MotorLag {
            time_constant: tau,
            compensated_time_constant: tau,
        };
        assert_eq!(same.gain(ts), 1.0);
        let mut c = LagCompensator::new(&same, ts, [0.5; 4]);
        assert_eq!(c.command(&[0.7; 4], None, &FREE).command, [0.7; 4]);
        let dead_beat = MotorLag {
            time_constant: tau,
            compensated_time_constant: 0.0,
        };
        let mut c = LagCompensator::new(&dead_beat, ts, [0.5; 4]);
        let cmd = c.command(&[0.7, 0.5, 0.3, 0.5], None, &FREE);
        let y = actuator(0.5, cmd.command[0], tau, ts);
        approx::assert_abs_diff_eq!(y, 0.7, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(c.predicted()[2], 0.3, epsilon = 1e-12);
        assert_eq!(cmd.command[1], 0.5);
    }

    /// Against a limit the command is clipped and reported, and the prediction follows the
    /// actuator under the clipped command (no wind-up): once the desired value is reachable the
    /// actuator converges to it with no overshoot beyond the limit-free response.
    #[test]
    fn clipped_commands_do_not_wind_up() {
        let (tau, tau_c, ts) = (0.1, 0.02, 1e-3);
        let lag = MotorLag {
            time_constant: tau,
            compensated_time_constant: tau_c,
        };
        let limits = [[0.0, 1.2]; 4];
        let mut c = LagCompensator::new(&lag, ts, [0.0; 4]);
        let mut y = 0.0;
        let mut clipped = 0;
        for _ in 0..300 {
            let cmd = c.command(&[1.0; 4], None, &limits);
            assert!(cmd.command[0] <= 1.2 && cmd.command[0] >= 0.0);
            clipped += usize::from(cmd.saturated[0]);
            y = actuator(y, cmd.command[0], tau, ts);
            approx::assert_abs_diff_eq!(c.predicted()[0], y, epsilon = 1e-12);
            assert!(y <= 1.0 + 1e-12, "overshoot {y}");
        }
        assert!(clipped > 10, "{clipped}");
        // Clipped while 1.2 is below what the compensation asks (the first ~30 ms), then the
        // τ_c approach: 1 − y ≈ 4e-5 after 300 ms.
        assert!(y > 1.0 - 1e-4, "{y}");
    }

    /// A measured actuator value replaces the prediction: an actuator that is off the
    /// prediction (e.g. a slower motor than modelled) is driven from where it is.
    #[test]
    fn measured_values_close_the_loop() {
        let lag = MotorLag {
            time_constant: 0.05,
            compensated_time_constant: 0.01,
        };
        let mut c = LagCompensator::new(&lag, 1e-3, [0.0; 4]);
        let from_prediction = c.command(&[1.0; 4], None, &FREE).command[0];
        let mut c = LagCompensator::new(&lag, 1e-3, [0.0; 4]);
        let from_measurement = c.command(&[1.0; 4], Some(&[0.5; 4]), &FREE).command[0];
        let g = lag.gain(1e-3);
        approx::assert_abs_diff_eq!(from_prediction, g, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(from_measurement, 0.5 + 0.5 * g, epsilon = 1e-15);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = |tau, tau_c| {
            MotorLag {
                time_constant: tau,
                compensated_time_constant: tau_c,
            }
            .validate()
            .unwrap_err()
        };
        assert!(matches!(
            bad(0.0, 0.0),
            ConfigError::InvalidValue {
                field: "motor_lag.time_constant",
                ..
            }
        ));
        assert!(matches!(
            bad(0.05, 0.06),
            ConfigError::InvalidValue {
                field: "motor_lag.compensated_time_constant",
                ..
            }
        ));
        assert!(matches!(
            bad(0.05, f64::NAN),
            ConfigError::InvalidValue {
                field: "motor_lag.compensated_time_constant",
                ..
            }
        ));
        assert!(MotorLag {
            time_constant: 0.05,
            compensated_time_constant: 0.0
        }
        .validate()
        .is_ok());
    }
}
