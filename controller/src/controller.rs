//! One controller sample: sliding variables (Eq. 9), HOSM virtual input (Eq. 10–11), linearizing
//! law (Eq. 7) on the feedback (Fig. 2) or feedforward (Fig. 3) state, dynamic extension,
//! optional allocation.
//!
//! The controller's model is model (1) (the paper's maps) or model (1) with linear rotor drag
//! (quadflat's `drag_*` maps, [`ControllerConfig::nominal_drag`]): `reset` and `step` dispatch
//! once per call on it (the private trait `FlatModel`), so each model has its own straight-line
//! step and the paper's costs one test more than before (callgrind, `fb_nominal`: 1,797
//! instructions per `step_into` against 1,795; BENCHMARKS.md).
use quadflat::maps;
use quadflat::maps::layout::{chi, drag, jet, params, v, z};

use crate::allocation::allocate;
use crate::config::{
    ControllerConfig, DerivativeSource, FeedforwardSource, Linearization, PositionLaw, RotorDrag,
};
use crate::differentiator::{Differentiator, MAX_ORDER};
use crate::extension::Extension;
use crate::feasibility::ReferenceExcess;
use crate::guards::{finite, ControlError, Guards};
use crate::hosm::SlidingLaw;
use crate::observer::DisturbanceObserver;

/// What to apply during the next Ts, and how it was obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Total thrust \[N\]: ξ at the start of the sample (after allocation clipping if allocation is on).
    pub u1: f64,
    /// Body torques [N m] from Eq. (7) (after allocation clipping if allocation is on).
    pub u2: [f64; 3],
    /// F1..F4 \[N\] if allocation is on.
    pub rotor_thrusts: Option<[f64; 4]>,
    /// Whether the allocation clipped the request.
    pub saturated: bool,
    /// The first of the design's bounds the sample's reference exceeds
    /// ([`ControllerConfig::reference_bounds`]; `None` within them or without bounds). The
    /// sample is still computed: refusing is [`Controller::check_reference`]'s.
    pub reference_excess: Option<ReferenceExcess>,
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
    fn sliding(&self, reference: &[f64; 18]) -> [[f64; 4]; 4] {
        sliding(reference, |c, k| self.channels[c].estimates()[k])
    }
}

/// State carried between samples (present after a successful reset).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Memory {
    extension: Extension,
    estimators: Option<Estimators>,
    /// Per axis x, y, z, with [`ControllerConfig::disturbance_bandwidth`].
    observers: Option<[DisturbanceObserver; 3]>,
    /// [x⃛* y⃛* z⃛* ψ̇*] of the last successful step's reference, for
    /// [`FeedforwardSource::ReferenceRate`] (none right after a reset).
    previous_rates: Option<[f64; 4]>,
}

/// The reference's derivatives one below v*: [x⃛* y⃛* z⃛* ψ̇*].
fn feedforward_rates(reference: &[f64; 18]) -> [f64; 4] {
    [jet::X_D3, jet::Y_D3, jet::Z_D3, jet::PSI_D1].map(|i| reference[i])
}

/// The maps of the controller's model, and its reference guard.
trait FlatModel {
    /// (u1, u̇1) of the reference jet (Eq. 5).
    fn thrust_and_rate(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, f64);
    /// (u1, u2) of the reference jet (Eq. 5–6).
    fn inputs(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, [f64; 3]);
    /// The inverse map: z from χ and the dynamic extension (ξ, ξ̇).
    fn flat_state(
        &self,
        chi: &[f64; chi::LEN],
        xi: f64,
        xi_dot: f64,
        params: &[f64; params::LEN],
    ) -> [f64; z::LEN];
    /// (ξ̈, u2) of the linearizing law, Eq. (7), as the paper map's output struct.
    fn law(
        &self,
        z: &[f64; z::LEN],
        v: &[f64; v::LEN],
        params: &[f64; params::LEN],
    ) -> maps::LinearizingLaw;
    /// The guard of the reference jet (its thrust and attitude).
    fn guard_reference(&self, guards: &Guards, jet: &[f64; jet::LEN]) -> Result<(), ControlError>;
}

/// Model (1): the paper's maps.
struct Paper;

impl FlatModel for Paper {
    #[inline(always)]
    fn thrust_and_rate(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, f64) {
        let input = maps::flat_to_input(jet, params);
        (input.u1, input.u1_dot)
    }
    #[inline(always)]
    fn inputs(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, [f64; 3]) {
        let input = maps::flat_to_input(jet, params);
        (input.u1, input.u2)
    }
    #[inline(always)]
    fn flat_state(
        &self,
        chi: &[f64; chi::LEN],
        xi: f64,
        xi_dot: f64,
        params: &[f64; params::LEN],
    ) -> [f64; z::LEN] {
        maps::state_to_flat(chi, xi, xi_dot, params).z
    }
    #[inline(always)]
    fn law(
        &self,
        z: &[f64; z::LEN],
        v: &[f64; v::LEN],
        params: &[f64; params::LEN],
    ) -> maps::LinearizingLaw {
        maps::linearizing_law(z, v, params)
    }
    #[inline(always)]
    fn guard_reference(&self, guards: &Guards, jet: &[f64; jet::LEN]) -> Result<(), ControlError> {
        guards.reference(jet)
    }
}

/// Model (1) with linear rotor drag: the `drag_*` maps with `drag = [d_xy, d_z]`.
struct WithDrag {
    drag: RotorDrag,
    array: [f64; drag::LEN],
}

impl FlatModel for WithDrag {
    #[inline(always)]
    fn thrust_and_rate(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, f64) {
        let input = maps::drag_flat_to_input(jet, params, &self.array);
        (input.u1, input.u1_dot)
    }
    #[inline(always)]
    fn inputs(&self, jet: &[f64; jet::LEN], params: &[f64; params::LEN]) -> (f64, [f64; 3]) {
        let input = maps::drag_flat_to_input(jet, params, &self.array);
        (input.u1, input.u2)
    }
    #[inline(always)]
    fn flat_state(
        &self,
        chi: &[f64; chi::LEN],
        xi: f64,
        xi_dot: f64,
        params: &[f64; params::LEN],
    ) -> [f64; z::LEN] {
        maps::drag_state_to_flat(chi, xi, xi_dot, params, &self.array).z
    }
    #[inline(always)]
    fn law(
        &self,
        z: &[f64; z::LEN],
        v: &[f64; v::LEN],
        params: &[f64; params::LEN],
    ) -> maps::LinearizingLaw {
        let law = maps::drag_linearizing_law(z, v, params, &self.array);
        maps::LinearizingLaw {
            xi_ddot: law.xi_ddot,
            u2: law.u2,
        }
    }
    #[inline(always)]
    fn guard_reference(&self, guards: &Guards, jet: &[f64; jet::LEN]) -> Result<(), ControlError> {
        guards.reference_with_drag(jet, &self.drag)
    }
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

/// The drag model of `drag`, its map input built once per call.
#[inline(always)]
fn with_drag(drag: RotorDrag) -> WithDrag {
    WithDrag {
        drag,
        array: drag.to_array(),
    }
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

/// Sliding vectors, Eq. (9): `estimate(c, k)` (derivative k of flat output c = x, y, z, ψ, for
/// k below the order of the chain's z, `z::CHAIN_LEN[c]`) minus the reference; the yaw error
/// wrapped. Written out per chain length (4 for x, y, z; 2 for ψ) so that it compiles to
/// straight-line code.
#[inline(always)]
fn sliding(reference: &[f64; 18], estimate: impl Fn(usize, usize) -> f64) -> [[f64; 4]; 4] {
    const _: () = assert!(z::CHAIN_LEN[0] == 4 && z::CHAIN_LEN[3] == 2);
    let mut s = [[0.0; 4]; 4];
    for c in 0..3 {
        for k in 0..4 {
            s[c][k] = estimate(c, k) - reference[jet::CHAIN_START[c] + k];
        }
    }
    s[3][0] = wrap_angle(estimate(3, 0) - reference[jet::PSI]);
    s[3][1] = estimate(3, 1) - reference[jet::PSI_D1];
    s
}

/// Sliding vectors, Eq. (9), from a flat-state estimate z (layout of Eq. 8) and the reference.
fn sliding_from_z(flat: &[f64; 14], reference: &[f64; 18]) -> [[f64; 4]; 4] {
    sliding(reference, |c, k| flat[z::CHAIN_START[c] + k])
}

/// Measured position x, y, z in χ, by channel.
const POSITION: [usize; 3] = [chi::X, chi::Y, chi::Z];

/// Measured velocity ẋ, ẏ, ż in χ, by channel.
const VELOCITY: [usize; 3] = [chi::X_D1, chi::Y_D1, chi::Z_D1];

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

    /// The extension within [`ControllerConfig::thrust_range`] (unchanged without one).
    fn bounded(&self, extension: Extension) -> Extension {
        match self.config.thrust_range {
            Some(range) => extension.within(range),
            None => extension,
        }
    }

    /// Whether the controller can fly the reference sample `reference`: finite, within the flat
    /// maps' domain (the reference guards of [`Controller::step`]) and within the design's
    /// [`ControllerConfig::reference_bounds`] ([`ControlError::ReferenceBeyondBounds`]). For a
    /// check over a whole reference before flying; it changes nothing.
    pub fn check_reference(&self, reference: &[f64; 18]) -> Result<(), ControlError> {
        finite("reference", reference)?;
        match self.config.nominal_drag {
            None => self.check_reference_with(&Paper, reference),
            Some(drag) => self.check_reference_with(&with_drag(drag), reference),
        }
    }

    fn check_reference_with(
        &self,
        model: &impl FlatModel,
        reference: &[f64; 18],
    ) -> Result<(), ControlError> {
        model.guard_reference(&self.guards, reference)?;
        match self.reference_excess(model, reference) {
            Some(excess) => Err(ControlError::ReferenceBeyondBounds(excess)),
            None => Ok(()),
        }
    }

    /// The first design bound the (guarded) reference exceeds ([`crate::feasibility`]).
    #[inline(always)]
    fn reference_excess(
        &self,
        model: &impl FlatModel,
        reference: &[f64; 18],
    ) -> Option<ReferenceExcess> {
        let bounds = self.config.reference_bounds.as_ref()?;
        let snap = [jet::X_D4, jet::Y_D4, jet::Z_D4].map(|i| reference[i]);
        let (u1, u2) = model.inputs(reference, &self.params);
        bounds.excess(&snap, u1, &u2)
    }

    /// Initialise the dynamic extension from the reference's thrust and its rate
    /// (`ξ = u1*`, `ξ̇ = u̇1*`, Eq. 5 via `flat_to_input`) and, with the differentiator source, the
    /// estimates from the inverse map at the measured state (orders beyond z: the reference's
    /// x⁗ / ψ̈, then 0, with either [`FeedforwardSource`]: one reference gives no rate). It
    /// forgets the previous reference, so the first step's v* is the reference's own x⁗*, ψ̈*
    /// with either source. `t` is checked for finiteness only.
    pub fn reset(
        &mut self,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
    ) -> Result<(), ControlError> {
        match self.config.nominal_drag {
            None => self.reset_with(&Paper, t, chi, reference),
            Some(drag) => self.reset_with(&with_drag(drag), t, chi, reference),
        }
    }

    fn reset_with(
        &mut self,
        model: &impl FlatModel,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
    ) -> Result<(), ControlError> {
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        model.guard_reference(&self.guards, reference)?;
        let (xi, xi_dot) = model.thrust_and_rate(reference, &self.params);
        let extension = self.bounded(Extension { xi, xi_dot });
        finite("initial estimate", &[extension.xi, extension.xi_dot])?;
        self.guards.state(chi, extension.xi)?;
        let estimators = match &self.config.derivative_source {
            DerivativeSource::Model => None,
            DerivativeSource::Differentiator(d) => {
                let flat = model.flat_state(chi, extension.xi, extension.xi_dot, &self.params);
                finite("initial estimate", &flat)?;
                let ts = self.config.sample_time;
                let (_, v_star) = maps::split_jet(reference);
                let channels = core::array::from_fn(|c| {
                    let order = if c < 3 { d.position_order } else { d.yaw_order };
                    let mut channel = Differentiator::new(order, d.lipschitz[c], ts);
                    // z's derivatives of the chain, then the reference's highest one, then 0.
                    let (start, len) = (z::CHAIN_START[c], z::CHAIN_LEN[c]);
                    let mut init = [0.0; MAX_ORDER + 1];
                    init[..len].copy_from_slice(&flat[start..start + len]);
                    init[len] = v_star[c];
                    if c == 3 {
                        // The measured yaw itself (z's ψ is the same value).
                        init[0] = chi[chi::PSI];
                    }
                    channel.set(&init);
                    channel
                });
                Some(Estimators {
                    channels,
                    yaw_unwrapped: chi[chi::PSI],
                })
            }
        };
        let ts = self.config.sample_time;
        let observers = self.config.disturbance_bandwidth.map(|w| {
            core::array::from_fn(|c| {
                DisturbanceObserver::new(w, ts, chi[POSITION[c]], chi[VELOCITY[c]])
            })
        });
        self.memory = Some(Memory {
            extension,
            estimators,
            observers,
            previous_rates: None,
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
        // The drag model's step is a function of its own, so that this one compiles to the
        // paper's step plus one test (measured: the same instructions per sample as before).
        match self.config.nominal_drag {
            None => self.step_with(&Paper, t, chi, reference, command),
            Some(drag) => self.step_with_drag(drag, t, chi, reference, command),
        }
    }

    /// [`Controller::step_into`] for the model with linear rotor drag `drag`.
    #[inline(never)]
    fn step_with_drag(
        &mut self,
        drag: RotorDrag,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
        command: &mut Command,
    ) -> Result<(), ControlError> {
        self.step_with(&with_drag(drag), t, chi, reference, command)
    }

    /// [`Controller::step_into`] for the controller's model `model`.
    #[inline(always)]
    fn step_with(
        &mut self,
        model: &impl FlatModel,
        t: f64,
        chi: &[f64; 12],
        reference: &[f64; 18],
        command: &mut Command,
    ) -> Result<(), ControlError> {
        let memory = self.memory.as_ref().ok_or(ControlError::NotReset)?;
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        model.guard_reference(&self.guards, reference)?;
        let ext = memory.extension;
        self.guards.state(chi, ext.xi)?;
        command.reference_excess = self.reference_excess(model, reference);

        let feedback = self.config.linearization == Linearization::Feedback;
        // Built in place: the z the law uses, the sliding vectors, v, and the extension's ξ̈
        // (every field is written below).
        let d = &mut command.diagnostics;
        d.xi = ext.xi;
        d.xi_dot = ext.xi_dot;
        // z_meas, needed by the feedback law and by model-based sliding variables.
        if feedback || memory.estimators.is_none() {
            d.z = model.flat_state(chi, ext.xi, ext.xi_dot, &self.params);
            finite("flat state", &d.z)?;
        }
        d.sliding = match &memory.estimators {
            Some(est) => est.sliding(reference),
            None => sliding_from_z(&d.z, reference),
        };
        // The model's acceleration at the measured state (the observers' known input), and
        // their estimate of what it misses added to s̈.
        let model_acceleration: [f64; 3] = core::array::from_fn(|c| d.z[z::CHAIN_START[c] + 2]);
        if let Some(observers) = &memory.observers {
            for (s, o) in d.sliding.iter_mut().zip(observers) {
                s[2] += o.disturbance();
            }
        }
        // Finite inputs far apart (|χ − jet*| beyond 1e308) overflow here. One sum per channel
        // is finite only if its terms are (or themselves beyond 4e307, which is then reported
        // as the overflow it nearly is): 4 checks instead of 16.
        finite(
            "sliding variable",
            &d.sliding.map(|s| s[0] + s[1] + s[2] + s[3]),
        )?;
        // v* (Eq. 10; `FeedforwardSource`) and, for the feedforward law, z* of the reference jet.
        let rates = feedforward_rates(reference);
        let v_star = match (self.config.feedforward, memory.previous_rates) {
            (FeedforwardSource::ReferenceRate, Some(previous)) => {
                let ts = self.config.sample_time;
                core::array::from_fn(|i| (rates[i] - previous[i]) / ts)
            }
            // Eq. (10), and the first sample after a reset of the rate source.
            _ => [jet::X_D4, jet::Y_D4, jet::Z_D4, jet::PSI_D2].map(|i| reference[i]),
        };
        if !feedback {
            d.z = maps::split_jet(reference).0;
        }
        for i in 0..4 {
            d.v[i] = v_star[i] + self.laws[i].control(&d.sliding[i]);
        }
        let law = model.law(&d.z, &d.v, &self.params);
        d.xi_ddot = law.xi_ddot;
        let (u1, u2) = (ext.xi, law.u2);
        // ξ too: advanced by a huge but finite ξ̈, it may have overflowed.
        finite("command", &[u1, law.xi_ddot, u2[0], u2[1], u2[2]])?;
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
            memory.extension = match self.config.thrust_range {
                Some(range) => ext.advanced(law.xi_ddot, ts).within(range),
                None => ext.advanced(law.xi_ddot, ts),
            };
            memory.previous_rates = Some(rates);
            if let Some(observers) = &mut memory.observers {
                for ((o, index), a) in observers.iter_mut().zip(POSITION).zip(model_acceleration) {
                    o.update(chi[index], a);
                }
            }
            if let Some(est) = &mut memory.estimators {
                est.yaw_unwrapped += wrap_angle(chi[chi::PSI] - est.yaw_unwrapped);
                let measured = POSITION.map(|i| chi[i]);
                let measured = [measured[0], measured[1], measured[2], est.yaw_unwrapped];
                match self.config.derivative_source {
                    // Model-aided: the law's v is the known x⁗, ψ̈ of the sample.
                    DerivativeSource::Differentiator(c) if c.model_input => {
                        let v = command.diagnostics.v;
                        for ((channel, f), u) in est.channels.iter_mut().zip(measured).zip(v) {
                            channel.update_with_input(f, u);
                        }
                    }
                    _ => {
                        for (channel, f) in est.channels.iter_mut().zip(measured) {
                            channel.update(f);
                        }
                    }
                }
            }
        }
        Ok(())
    }
}
