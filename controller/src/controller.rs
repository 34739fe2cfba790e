//! One controller sample: sliding variables (Eq. 9), HOSM virtual input (Eq. 10–11), linearizing
//! law (Eq. 7) on the feedback (Fig. 2) or feedforward (Fig. 3) state, dynamic extension,
//! optional allocation.
use quadflat::maps;

use crate::allocation::allocate;
use crate::config::{ControllerConfig, DerivativeSource, Linearization, PositionLaw};
use crate::differentiator::{Differentiator, MAX_ORDER};
use crate::extension::Extension;
use crate::guards::{finite, ControlError, Guards};
use crate::hosm::SlidingLaw;

/// What to apply during the next Ts, and how it was obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Total thrust [N]: ξ at the start of the sample (after allocation clipping if allocation is on).
    pub u1: f64,
    /// Body torques [N m] from Eq. (7) (after allocation clipping if allocation is on).
    pub u2: [f64; 3],
    /// F1..F4 [N] if allocation is on.
    pub rotor_thrusts: Option<[f64; 4]>,
    /// Whether the allocation clipped the request.
    pub saturated: bool,
    pub diagnostics: Diagnostics,
}

/// Internal signals of the sample, for plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// The z the linearizing law used (z_meas for feedback, z* for feedforward).
    pub z: [f64; 14],
    /// Per channel x, y, z, ψ: s, ṡ, s̈, s⃛ (ψ: s, ṡ, 0, 0), Eq. (9); the yaw error is wrapped to (−π, π].
    pub sliding: [[f64; 4]; 4],
    /// v = v* + v_sm, Eq. (10).
    pub v: [f64; 4],
    /// ξ, ξ̇ at the start of the sample and the ξ̈ held over it.
    pub xi: f64,
    pub xi_dot: f64,
    pub xi_ddot: f64,
}

/// Differentiators of measured x, y, z and unwrapped ψ.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Estimators {
    channels: [Differentiator; 4],
    /// The last measured yaw, unwrapped (the differentiator must not see 2π jumps).
    yaw_unwrapped: f64,
}

impl Estimators {
    /// Sliding vectors, Eq. (9), from the current estimates and the reference.
    fn sliding(&self, jet: &[f64; 18]) -> [[f64; 4]; 4] {
        let mut s = [[0.0; 4]; 4];
        for c in 0..3 {
            let e = self.channels[c].estimates();
            for k in 0..4 {
                s[c][k] = e[k] - jet[5 * c + k];
            }
        }
        let e = self.channels[3].estimates();
        s[3][0] = wrap_angle(e[0] - jet[15]);
        s[3][1] = e[1] - jet[16];
        s
    }
}

/// State carried between samples (present after a successful reset).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Memory {
    extension: Extension,
    estimators: Option<Estimators>,
}

/// The flatness-based HOSM controller (see the crate documentation).
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    params: [f64; 5],
    laws: [SlidingLaw; 4],
    guards: Guards,
    memory: Option<Memory>,
}

/// Wrap an angle to (−π, π].
fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    // Within ±3 rad, `a / TAU` rounds to ±0, so the general formula gives `a − (±0)`, i.e. `a + 0`
    // (which maps −0 to +0, as that formula does): the same bits without the rounding call.
    if libm::fabs(a) < 3.0 {
        return a + 0.0;
    }
    let w = a - TAU * libm::round(a / TAU);
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// z* from the reference jet: the flat-output derivatives below the highest (Eq. 8 layout).
fn reference_z(jet: &[f64; 18]) -> [f64; 14] {
    let mut z = [0.0; 14];
    for c in 0..3 {
        z[4 * c..4 * c + 4].copy_from_slice(&jet[5 * c..5 * c + 4]);
    }
    z[12] = jet[15];
    z[13] = jet[16];
    z
}

/// Sliding vectors, Eq. (9), from a flat-state estimate z (layout of Eq. 8) and the reference.
fn sliding_from_z(z: &[f64; 14], jet: &[f64; 18]) -> [[f64; 4]; 4] {
    let mut s = [[0.0; 4]; 4];
    for c in 0..3 {
        for k in 0..4 {
            s[c][k] = z[4 * c + k] - jet[5 * c + k];
        }
    }
    s[3][0] = wrap_angle(z[12] - jet[15]);
    s[3][1] = z[13] - jet[16];
    s
}

impl Controller {
    /// Validate the configuration and build the laws; call [`Controller::reset`] before stepping.
    pub fn new(config: ControllerConfig) -> Result<Self, crate::ConfigError> {
        config.validate()?;
        let h = &config.hosm;
        let position = |i: usize| match h.position_law {
            PositionLaw::Nested => {
                SlidingLaw::nested(h.gains[i], h.time_scales[i], h.nested_coefficients)
            }
            PositionLaw::QuasiContinuous => SlidingLaw::quasi_continuous(
                h.gains[i],
                h.time_scales[i],
                h.quasi_continuous_coefficients,
            ),
        };
        let laws = [
            position(0),
            position(1),
            position(2),
            SlidingLaw::second_order(h.gains[3], h.time_scales[3], h.yaw_coefficient),
        ];
        Ok(Controller {
            params: config.nominal.to_array(),
            guards: Guards::new(config.guards, &config.nominal),
            laws,
            config,
            memory: None,
        })
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Initialise the dynamic extension from the reference's thrust and its rate
    /// (`ξ = u1*`, `ξ̇ = u̇1*`, Eq. 5 via `flat_to_input`) and, with the differentiator source, the
    /// estimates from the inverse map at the measured state (orders beyond z: the reference's
    /// x⁗ / ψ̈, then 0). `t` is checked for finiteness only.
    pub fn reset(
        &mut self,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
    ) -> Result<(), ControlError> {
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        self.guards.reference(reference)?;
        let input = maps::flat_to_input(reference, &self.params);
        let extension = Extension {
            xi: input.u1,
            xi_dot: input.u1_dot,
        };
        finite("initial estimate", &[extension.xi, extension.xi_dot])?;
        self.guards.state(chi, extension.xi)?;
        let estimators = match &self.config.derivative_source {
            DerivativeSource::Model => None,
            DerivativeSource::Differentiator(d) => {
                let z = maps::state_to_flat(chi, extension.xi, extension.xi_dot, &self.params).z;
                finite("initial estimate", &z)?;
                let ts = self.config.sample_time;
                let mut channels = [Differentiator::new(d.position_order, d.lipschitz[0], ts); 4];
                for c in 0..3 {
                    channels[c] = Differentiator::new(d.position_order, d.lipschitz[c], ts);
                    let mut init = [0.0; MAX_ORDER + 1];
                    init[..4].copy_from_slice(&z[4 * c..4 * c + 4]);
                    init[4] = reference[5 * c + 4];
                    channels[c].set(&init);
                }
                channels[3] = Differentiator::new(d.yaw_order, d.lipschitz[3], ts);
                let mut init = [0.0; MAX_ORDER + 1];
                init[0] = chi[5];
                init[1] = z[13];
                init[2] = reference[17];
                channels[3].set(&init);
                Some(Estimators {
                    channels,
                    yaw_unwrapped: chi[5],
                })
            }
        };
        self.memory = Some(Memory {
            extension,
            estimators,
        });
        Ok(())
    }

    /// One sample at time t (checked for finiteness only; the controller assumes it is called
    /// every Ts). On error the internal state is left unchanged.
    pub fn step(
        &mut self,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
    ) -> Result<Command, ControlError> {
        let mut command = Command::default();
        self.step_into(t, chi, reference, &mut command)?;
        Ok(command)
    }

    /// [`Controller::step`] writing the command into `command` (no copy of the ~300-byte
    /// result per sample: a loop keeps one `Command` and reads it after each call). On error the
    /// internal state is left unchanged and `command`'s contents are unspecified.
    pub fn step_into(
        &mut self,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
        command: &mut Command,
    ) -> Result<(), ControlError> {
        let memory = self.memory.as_ref().ok_or(ControlError::NotReset)?;
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        self.guards.reference(reference)?;
        let ext = memory.extension;
        self.guards.state(chi, ext.xi)?;

        let feedback = self.config.linearization == Linearization::Feedback;
        // Built in place: the z the law uses, the sliding vectors, v, and the extension's ξ̈
        // (every field is written below).
        let d = &mut command.diagnostics;
        d.xi = ext.xi;
        d.xi_dot = ext.xi_dot;
        // z_meas, needed by the feedback law and by model-based sliding variables.
        if feedback || memory.estimators.is_none() {
            d.z = maps::state_to_flat(chi, ext.xi, ext.xi_dot, &self.params).z;
            finite("flat state", &d.z)?;
        }
        d.sliding = match &memory.estimators {
            Some(est) => est.sliding(reference),
            None => sliding_from_z(&d.z, reference),
        };
        if !feedback {
            d.z = reference_z(reference);
        }
        let v_star = [reference[4], reference[9], reference[14], reference[17]];
        for i in 0..4 {
            d.v[i] = v_star[i] + self.laws[i].control(&d.sliding[i]);
        }
        let law = maps::linearizing_law(&d.z, &d.v, &self.params);
        d.xi_ddot = law.xi_ddot;
        let (u1, u2) = (ext.xi, law.u2);
        finite("command", &[law.xi_ddot, u2[0], u2[1], u2[2]])?;
        (
            command.u1,
            command.u2,
            command.rotor_thrusts,
            command.saturated,
        ) = match &self.config.allocation {
            None => (u1, u2, None, false),
            Some(a) => {
                let alloc = allocate(u1, &u2, a);
                (
                    alloc.u1,
                    alloc.u2,
                    Some(alloc.rotor_thrusts),
                    alloc.saturated,
                )
            }
        };

        // Commit (nothing failed): advance the extension exactly over Ts, feed the differentiators.
        let ts = self.config.sample_time;
        if let Some(memory) = &mut self.memory {
            memory.extension = ext.advanced(law.xi_ddot, ts);
            if let Some(est) = &mut memory.estimators {
                for c in 0..3 {
                    est.channels[c].update(chi[c]);
                }
                est.yaw_unwrapped += wrap_angle(chi[5] - est.yaw_unwrapped);
                est.channels[3].update(est.yaw_unwrapped);
            }
        }
        Ok(())
    }
}
