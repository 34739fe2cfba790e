//! One controller sample: sliding variables (Eq. 9), HOSM virtual input (Eq. 10–11), linearizing
//! law (Eq. 7) on the feedback (Fig. 2) or feedforward (Fig. 3) state, dynamic extension,
//! optional allocation.
//!
//! The controller's model is model (1) (the paper's maps) or model (1) with linear rotor drag
//! (quadflat's `drag_*` maps, [`ControllerConfig::nominal_drag`]): `reset` and `step` dispatch
//! once per call on it (the private trait `FlatModel`), so each model has its own straight-line
//! step and the paper's costs one test more than before (callgrind, `fb_nominal`: 1,797
//! instructions per `step_into` against 1,795; BENCHMARKS.md).
//!
//! The controller runs in the scalar `R` of [`Controller<R>`] (`f64` by default, or `f32`):
//! measurements, reference, command and every internal state are `R`; the maps are the
//! scalar's own (`R::state_to_flat`, quadflat's `maps::Scalar`); what the configuration (`f64`)
//! determines is rounded to `R` once, when the controller is built (`Controller::<R>::try_from`).
use quadflat::maps;
use quadflat::maps::layout::{chi, drag, jet, params, v, z};

use crate::allocation::Allocator;
use crate::config::{
    ControllerConfig, DerivativeSource, FeedforwardSource, Linearization, PositionLaw,
};
use crate::differentiator::{Differentiator, MAX_ORDER};
use crate::estimator::EstimatorConfig;
use crate::estimator::{Estimator, Filter, KnownInput};
use crate::extension::Extension;
use crate::feasibility::ReferenceExcess;
use crate::guards::{finite, ControlError, Guards};
use crate::hosm::SlidingLaw;
use crate::observer::DisturbanceObserver;
use crate::real::{array_from_f64, Real};

/// What to apply during the next Ts, and how it was obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command<R = f64> {
    /// Total thrust \[N\]: ξ at the start of the sample (after allocation clipping if allocation is on).
    pub u1: R,
    /// Body torques [N m] from Eq. (7) (after allocation clipping if allocation is on).
    pub u2: [R; 3],
    /// F1..F4 \[N\] if allocation is on.
    pub rotor_thrusts: Option<[R; 4]>,
    /// Whether the allocation clipped the request.
    pub saturated: bool,
    /// The first of the design's bounds the sample's reference exceeds
    /// ([`ControllerConfig::reference_bounds`]; `None` within them or without bounds). The
    /// sample is still computed: refusing is [`Controller::check_reference`]'s.
    pub reference_excess: Option<ReferenceExcess>,
    pub diagnostics: Diagnostics<R>,
}

/// Internal signals of the sample, for plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics<R = f64> {
    /// The z the linearizing law used (z_meas for feedback, z* for feedforward).
    pub z: [R; 14],
    /// Per channel x, y, z, ψ: s, ṡ, s̈, s⃛ (ψ: s, ṡ, 0, 0), Eq. (9); the yaw error is wrapped to (−π, π].
    pub sliding: [[R; 4]; 4],
    /// v = v* + v_sm, Eq. (10).
    pub v: [R; 4],
    /// ξ, ξ̇ at the start of the sample and the ξ̈ held over it.
    pub xi: R,
    pub xi_dot: R,
    pub xi_ddot: R,
}

impl<R: Real> Command<R> {
    /// The command in `f64` (every value exactly: `f32` widens without rounding).
    pub fn to_f64(&self) -> Command<f64> {
        Command {
            u1: self.u1.to_f64(),
            u2: self.u2.map(R::to_f64),
            rotor_thrusts: self.rotor_thrusts.map(|f| f.map(R::to_f64)),
            saturated: self.saturated,
            reference_excess: self.reference_excess,
            diagnostics: self.diagnostics.to_f64(),
        }
    }
}

impl<R: Real> Diagnostics<R> {
    /// The diagnostics in `f64` (exactly).
    pub fn to_f64(&self) -> Diagnostics<f64> {
        Diagnostics {
            z: self.z.map(R::to_f64),
            sliding: self.sliding.map(|s| s.map(R::to_f64)),
            v: self.v.map(R::to_f64),
            xi: self.xi.to_f64(),
            xi_dot: self.xi_dot.to_f64(),
            xi_ddot: self.xi_ddot.to_f64(),
        }
    }
}

/// Differentiators of measured x, y, z and unwrapped ψ.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Estimators<R> {
    channels: [Differentiator<R>; 4],
    /// The last measured yaw, unwrapped (the differentiator must not see 2π jumps).
    yaw_unwrapped: R,
}

impl<R: Real> Estimators<R> {
    /// Sliding vectors, Eq. (9), from the current estimates and the reference.
    fn sliding(&self, reference: &[R; 18]) -> [[R; 4]; 4] {
        sliding(reference, |c, k| self.channels[c].estimates()[k])
    }
}

/// The state of the [`DerivativeSource`] (and the estimator's constants): one of the three, so
/// they share one storage (the `f32` controller of a microcontroller holds the largest, not their
/// sum). Its state is meaningful after a successful reset (the controller's `memory`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Derivatives<R: Real> {
    /// The model at the measured state, with the disturbance observers per axis x, y, z
    /// ([`ControllerConfig::disturbance_bandwidth`], a model-only option) if configured.
    Model(Option<[DisturbanceObserver<R>; 3]>),
    /// The differentiators of the measured x, y, z, ψ.
    Differentiators(Estimators<R>),
    /// The estimator ([`crate::estimator`]): its constants (from the configuration, kept
    /// across resets) and its state.
    Estimator(Filter<R>, Estimator<R>),
}

/// State carried between samples (present after a successful reset).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Memory<R: Real> {
    extension: Extension<R>,
    /// [x⃛* y⃛* z⃛* ψ̇*] of the last successful step's reference, for
    /// [`FeedforwardSource::ReferenceRate`] (none right after a reset).
    previous_rates: Option<[R; 4]>,
}

/// The reference's derivatives one below v*: [x⃛* y⃛* z⃛* ψ̇*].
fn feedforward_rates<R: Real>(reference: &[R; 18]) -> [R; 4] {
    // Written out (not `[…].map(|i| reference[i])`, which the optimiser may leave as a call
    // with four bounds checks): constant indices.
    [
        reference[jet::X_D3],
        reference[jet::Y_D3],
        reference[jet::Z_D3],
        reference[jet::PSI_D1],
    ]
}

/// The reference's highest derivatives, v* of Eq. (10): [x⁗* y⁗* z⁗* ψ̈*].
fn highest_derivatives<R: Real>(reference: &[R; 18]) -> [R; 4] {
    [
        reference[jet::X_D4],
        reference[jet::Y_D4],
        reference[jet::Z_D4],
        reference[jet::PSI_D2],
    ]
}

/// The maps of the controller's model, and its reference guard.
trait FlatModel<R: Real> {
    /// (u1, u̇1) of the reference jet (Eq. 5).
    fn thrust_and_rate(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, R);
    /// (u1, u2) of the reference jet (Eq. 5–6).
    fn inputs(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, [R; 3]);
    /// The inverse map: z from χ and the dynamic extension (ξ, ξ̇).
    fn flat_state(
        &self,
        chi: &[R; chi::LEN],
        xi: R,
        xi_dot: R,
        params: &[R; params::LEN],
    ) -> [R; z::LEN];
    /// (ξ̈, u2) of the linearizing law, Eq. (7), as the paper map's output struct.
    fn law(
        &self,
        z: &[R; z::LEN],
        v: &[R; v::LEN],
        params: &[R; params::LEN],
    ) -> maps::LinearizingLaw<R>;
    /// The guard of the reference jet (its thrust and attitude).
    fn guard_reference(&self, guards: &Guards<R>, jet: &[R; jet::LEN]) -> Result<(), ControlError>;
}

/// Model (1): the paper's maps.
struct Paper;

impl<R: Real> FlatModel<R> for Paper {
    #[inline(always)]
    fn thrust_and_rate(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, R) {
        let input = R::flat_to_input(jet, params);
        (input.u1, input.u1_dot)
    }
    #[inline(always)]
    fn inputs(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, [R; 3]) {
        let input = R::flat_to_input(jet, params);
        (input.u1, input.u2)
    }
    #[inline(always)]
    fn flat_state(
        &self,
        chi: &[R; chi::LEN],
        xi: R,
        xi_dot: R,
        params: &[R; params::LEN],
    ) -> [R; z::LEN] {
        R::state_to_flat(chi, xi, xi_dot, params).z
    }
    #[inline(always)]
    fn law(
        &self,
        z: &[R; z::LEN],
        v: &[R; v::LEN],
        params: &[R; params::LEN],
    ) -> maps::LinearizingLaw<R> {
        R::linearizing_law(z, v, params)
    }
    #[inline(always)]
    fn guard_reference(&self, guards: &Guards<R>, jet: &[R; jet::LEN]) -> Result<(), ControlError> {
        guards.reference(jet)
    }
}

/// Model (1) with linear rotor drag: the `drag_*` maps with `drag = [d_xy, d_z]`.
struct WithDrag<R> {
    drag: [R; drag::LEN],
}

impl<R: Real> FlatModel<R> for WithDrag<R> {
    #[inline(always)]
    fn thrust_and_rate(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, R) {
        let input = R::drag_flat_to_input(jet, params, &self.drag);
        (input.u1, input.u1_dot)
    }
    #[inline(always)]
    fn inputs(&self, jet: &[R; jet::LEN], params: &[R; params::LEN]) -> (R, [R; 3]) {
        let input = R::drag_flat_to_input(jet, params, &self.drag);
        (input.u1, input.u2)
    }
    #[inline(always)]
    fn flat_state(
        &self,
        chi: &[R; chi::LEN],
        xi: R,
        xi_dot: R,
        params: &[R; params::LEN],
    ) -> [R; z::LEN] {
        R::drag_state_to_flat(chi, xi, xi_dot, params, &self.drag).z
    }
    #[inline(always)]
    fn law(
        &self,
        z: &[R; z::LEN],
        v: &[R; v::LEN],
        params: &[R; params::LEN],
    ) -> maps::LinearizingLaw<R> {
        let law = R::drag_linearizing_law(z, v, params, &self.drag);
        maps::LinearizingLaw {
            xi_ddot: law.xi_ddot,
            u2: law.u2,
        }
    }
    #[inline(always)]
    fn guard_reference(&self, guards: &Guards<R>, jet: &[R; jet::LEN]) -> Result<(), ControlError> {
        guards.reference_with_drag(jet, &self.drag)
    }
}

/// The flatness-based HOSM controller (see the crate documentation), computing in `R` (`f64`,
/// the default, or `f32`). `Controller::new(config)` builds the `f64` one;
/// `Controller::<f32>::try_from(config)` (or `Controller::<R>::try_from`) either.
#[derive(Clone, Debug)]
pub struct Controller<R: Real = f64> {
    config: ControllerConfig,
    /// The configuration's numbers the step reads, in `R`.
    params: [R; 5],
    sample_time: R,
    nominal_drag: Option<[R; drag::LEN]>,
    /// [`ControllerConfig::thrust_range`] in `R`.
    thrust_range: Option<[R; 2]>,
    allocator: Option<Allocator<R>>,
    laws: [SlidingLaw<R>; 4],
    guards: Guards<R>,
    /// The derivative source's state (its constants with the estimator).
    derivatives: Derivatives<R>,
    memory: Option<Memory<R>>,
}

/// Wrap an angle to (−π, π].
#[inline(always)]
fn wrap_angle<R: Real>(a: R) -> R {
    // Within ±3 rad, `a / TAU` rounds to ±0, so the general formula gives `a − (±0)`, i.e. `a + 0`
    // (which maps −0 to +0, as that formula does): the same bits without the rounding call.
    if a.abs() < R::from_f64(3.0) {
        return a + R::ZERO;
    }
    let w = a - R::TAU * (a / R::TAU).round();
    if w <= -R::PI {
        w + R::TAU
    } else {
        w
    }
}

/// Sliding vectors, Eq. (9): `estimate(c, k)` (derivative k of flat output c = x, y, z, ψ, for
/// k below the order of the chain's z, `z::CHAIN_LEN[c]`) minus the reference; the yaw error
/// wrapped. Written out per chain length (4 for x, y, z; 2 for ψ) so that it compiles to
/// straight-line code.
#[inline(always)]
fn sliding<R: Real>(reference: &[R; 18], estimate: impl Fn(usize, usize) -> R) -> [[R; 4]; 4] {
    const _: () = assert!(z::CHAIN_LEN[0] == 4 && z::CHAIN_LEN[3] == 2);
    let mut s = [[R::ZERO; 4]; 4];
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
fn sliding_from_z<R: Real>(flat: &[R; 14], reference: &[R; 18]) -> [[R; 4]; 4] {
    sliding(reference, |c, k| flat[z::CHAIN_START[c] + k])
}

/// Measured position x, y, z in χ, by channel.
const POSITION: [usize; 3] = [chi::X, chi::Y, chi::Z];

/// Measured velocity ẋ, ẏ, ż in χ, by channel.
const VELOCITY: [usize; 3] = [chi::X_D1, chi::Y_D1, chi::Z_D1];

impl Controller {
    /// Validate the configuration and build the laws of the `f64` controller; call
    /// [`Controller::reset`] before stepping. (Any scalar: `Controller::<R>::try_from(config)`.)
    pub fn new(config: ControllerConfig) -> Result<Self, crate::ConfigError> {
        Self::try_from(config)
    }
}

/// The estimator's constants for `config`, computed in `f64` and rounded to `R` once, and a
/// state (P∞ at zero) until the reset. Not inlined, as [`estimator_at_reset`].
#[inline(never)]
fn estimator_filter<R: Real>(e: &EstimatorConfig, config: &ControllerConfig) -> Derivatives<R> {
    let model = [
        config.nominal.gravity,
        config.nominal.mass,
        config.nominal_drag.map_or(0.0, |d| d.horizontal),
    ];
    // Built where the filter is rounded (`Filter::new_into`): not a temporary of this frame,
    // which P∞'s recursion runs below.
    Filter::new_into(e, config.sample_time, model, |filter| {
        let zero = [R::ZERO; 3];
        Derivatives::Estimator(filter, Estimator::reset(&filter, zero, zero, R::ZERO))
    })
}

/// The estimator with `filter` reset at the measured state `chi` and the thrust `xi`. Not
/// inlined: its temporaries (the filter's `f64` ones in [`estimator_filter`]) stay out of the
/// stack frames of [`Controller::try_from`] and [`Controller::reset`] without an estimator, the
/// microcontroller's peak RAM.
#[inline(never)]
fn estimator_at_reset<R: Real>(filter: &Filter<R>, chi: &[R; 12], xi: R) -> Derivatives<R> {
    Derivatives::Estimator(
        *filter,
        Estimator::reset(
            filter,
            POSITION.map(|i| chi[i]),
            VELOCITY.map(|i| chi[i]),
            xi,
        ),
    )
}

impl<R: Real> TryFrom<ControllerConfig> for Controller<R> {
    type Error = crate::ConfigError;

    /// Validate the configuration and build the laws in `R` (what the step needs of the
    /// configuration computed in `f64` and rounded to `R` once); call [`Controller::reset`]
    /// before stepping.
    fn try_from(config: ControllerConfig) -> Result<Self, crate::ConfigError> {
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
        // The estimator's constants now, its state at the reset (until then: P∞ at zero).
        let derivatives = match &config.derivative_source {
            DerivativeSource::Estimator(e) => estimator_filter(e, &config),
            _ => Derivatives::Model(None),
        };
        Ok(Controller {
            params: array_from_f64(&config.nominal.to_array()),
            sample_time: R::from_f64(config.sample_time),
            nominal_drag: config.nominal_drag.map(|d| array_from_f64(&d.to_array())),
            thrust_range: config.thrust_range.map(|r| r.map(R::from_f64)),
            allocator: config.allocation.as_ref().map(Allocator::new),
            guards: Guards::new(config.guards, &config.nominal),
            laws,
            derivatives,
            config,
            memory: None,
        })
    }
}

impl<R: Real> Controller<R> {
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The extension within [`ControllerConfig::thrust_range`] (unchanged without one).
    fn bounded(&self, extension: Extension<R>) -> Extension<R> {
        match self.thrust_range {
            Some(range) => extension.within(range),
            None => extension,
        }
    }

    /// Whether the controller can fly the reference sample `reference`: finite, within the flat
    /// maps' domain (the reference guards of [`Controller::step`]) and within the design's
    /// [`ControllerConfig::reference_bounds`] ([`ControlError::ReferenceBeyondBounds`]). For a
    /// check over a whole reference before flying; it changes nothing.
    pub fn check_reference(&self, reference: &[R; 18]) -> Result<(), ControlError> {
        finite("reference", reference)?;
        match self.nominal_drag {
            None => self.check_reference_with(&Paper, reference),
            Some(drag) => self.check_reference_with(&WithDrag { drag }, reference),
        }
    }

    fn check_reference_with(
        &self,
        model: &impl FlatModel<R>,
        reference: &[R; 18],
    ) -> Result<(), ControlError> {
        model.guard_reference(&self.guards, reference)?;
        // Then the torque at the reference's attitude: four more input maps, so here and not
        // in a step ([`crate::feasibility::attitude_torque_excess`]).
        let torques = |jet: &[R; 18]| model.inputs(jet, &self.params);
        let excess = self.reference_excess(model, reference).or_else(|| {
            let bounds = self.config.reference_bounds.as_ref()?;
            crate::feasibility::attitude_torque_excess(
                bounds,
                &self.config.hosm,
                reference,
                torques,
            )
        });
        match excess {
            Some(excess) => Err(ControlError::ReferenceBeyondBounds(excess)),
            None => Ok(()),
        }
    }

    /// The first design bound the (guarded) reference exceeds ([`crate::feasibility`], in `f64`:
    /// the reference's snap and inputs widened exactly).
    #[inline(always)]
    fn reference_excess(
        &self,
        model: &impl FlatModel<R>,
        reference: &[R; 18],
    ) -> Option<ReferenceExcess> {
        let bounds = self.config.reference_bounds.as_ref()?;
        let snap = [jet::X_D4, jet::Y_D4, jet::Z_D4].map(|i| reference[i].to_f64());
        let (u1, u2) = model.inputs(reference, &self.params);
        bounds.excess(&snap, u1.to_f64(), &u2.map(R::to_f64))
    }

    /// Initialise the dynamic extension from the reference's thrust and its rate
    /// (`ξ = u1*`, `ξ̇ = u̇1*`, Eq. 5 via `flat_to_input`) and, with the differentiator source, the
    /// estimates from the inverse map at the measured state (orders beyond z: the reference's
    /// x⁗ / ψ̈, then 0, with either [`FeedforwardSource`]: one reference gives no rate). It
    /// forgets the previous reference, so the first step's v* is the reference's own x⁗*, ψ̈*
    /// with either source. `t` is checked for finiteness only.
    pub fn reset(&mut self, t: R, chi: &[R; 12], reference: &[R; 18]) -> Result<(), ControlError> {
        R::reset(self, t, chi, reference)
    }

    /// [`Controller::reset`], compiled by the scalar's [`sealed::Compiled`].
    #[inline(always)]
    fn reset_any(&mut self, t: R, chi: &[R; 12], reference: &[R; 18]) -> Result<(), ControlError> {
        match self.nominal_drag {
            None => self.reset_with(&Paper, t, chi, reference),
            Some(drag) => self.reset_with(&WithDrag { drag }, t, chi, reference),
        }
    }

    fn reset_with(
        &mut self,
        model: &impl FlatModel<R>,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
    ) -> Result<(), ControlError> {
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        model.guard_reference(&self.guards, reference)?;
        let (xi, xi_dot) = model.thrust_and_rate(reference, &self.params);
        let extension = self.bounded(Extension { xi, xi_dot });
        finite("initial estimate", &[extension.xi, extension.xi_dot])?;
        self.guards.state(chi, reference, extension.xi)?;
        let ts = self.config.sample_time;
        // The estimator's constants are there with its source only (`try_from`).
        let derivatives = match (&self.config.derivative_source, &self.derivatives) {
            (_, Derivatives::Estimator(filter, _)) => estimator_at_reset(filter, chi, extension.xi),
            (DerivativeSource::Model | DerivativeSource::Estimator(_), _) => {
                Derivatives::Model(self.config.disturbance_bandwidth.map(|w| {
                    core::array::from_fn(|c| {
                        DisturbanceObserver::new(w, ts, chi[POSITION[c]], chi[VELOCITY[c]])
                    })
                }))
            }
            (DerivativeSource::Differentiator(d), _) => {
                let flat = model.flat_state(chi, extension.xi, extension.xi_dot, &self.params);
                finite("initial estimate", &flat)?;
                let (_, v_star) = maps::split_jet(reference);
                let channels = core::array::from_fn(|c| {
                    let order = if c < 3 { d.position_order } else { d.yaw_order };
                    let mut channel = Differentiator::new(order, d.lipschitz[c], ts);
                    // z's derivatives of the chain, then the reference's highest one, then 0.
                    let (start, len) = (z::CHAIN_START[c], z::CHAIN_LEN[c]);
                    let mut init = [R::ZERO; MAX_ORDER + 1];
                    init[..len].copy_from_slice(&flat[start..start + len]);
                    init[len] = v_star[c];
                    if c == 3 {
                        // The measured yaw itself (z's ψ is the same value).
                        init[0] = chi[chi::PSI];
                    }
                    channel.set(&init);
                    channel
                });
                Derivatives::Differentiators(Estimators {
                    channels,
                    yaw_unwrapped: chi[chi::PSI],
                })
            }
        };
        self.derivatives = derivatives;
        self.memory = Some(Memory {
            extension,
            previous_rates: None,
        });
        Ok(())
    }

    /// A specific force `f` \[m/s²\] in the body frame (an accelerometer's sample) measured at
    /// the sample of the last step (or of the reset, before the first step), for the estimator:
    /// the next step uses it (E6–E7 of [`crate::estimator`]); a second call before that step
    /// replaces it.
    ///
    /// # Errors
    /// [`ControlError::NotReset`] before a reset; [`ControlError::NoAccelerometer`] without an
    /// estimator with an accelerometer ([`crate::SensorNoise::accelerometer`]);
    /// [`ControlError::NonFinite`] (`"accelerometer"`) for a non-finite entry. The controller is
    /// unchanged on error.
    pub fn accelerometer(&mut self, f: &[R; 3]) -> Result<(), ControlError> {
        self.memory.as_ref().ok_or(ControlError::NotReset)?;
        let has_accelerometer = matches!(
            &self.config.derivative_source,
            DerivativeSource::Estimator(e) if e.sensors.accelerometer.is_some()
        );
        let estimator = match (&mut self.derivatives, has_accelerometer) {
            (Derivatives::Estimator(_, estimator), true) => estimator,
            _ => return Err(ControlError::NoAccelerometer),
        };
        finite("accelerometer", f)?;
        estimator.set_accelerometer(*f);
        Ok(())
    }

    /// The estimator's state after the last step (or reset), with [`DerivativeSource::Estimator`].
    pub fn estimate(&self) -> Option<&Estimator<R>> {
        self.memory.as_ref()?;
        match &self.derivatives {
            Derivatives::Estimator(_, e) => Some(e),
            _ => None,
        }
    }

    /// One sample at time t (checked for finiteness only; the controller assumes it is called
    /// every Ts). On error the internal state is left unchanged.
    pub fn step(
        &mut self,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
    ) -> Result<Command<R>, ControlError> {
        let mut command = Command::default();
        self.step_into(t, chi, reference, &mut command)?;
        Ok(command)
    }

    /// [`Controller::step`] writing the command into `command` (no copy of the ~300-byte
    /// result per sample: a loop keeps one `Command` and reads it after each call). On error the
    /// internal state is left unchanged and `command`'s contents are unspecified.
    #[inline(always)]
    pub fn step_into(
        &mut self,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
        command: &mut Command<R>,
    ) -> Result<(), ControlError> {
        R::step_into(self, t, chi, reference, command)
    }

    /// [`Controller::step_into`], compiled by the scalar's [`sealed::Compiled`].
    #[inline(always)]
    fn step_into_any(
        &mut self,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
        command: &mut Command<R>,
    ) -> Result<(), ControlError> {
        // The drag model's step is a function of its own, so that this one compiles to the
        // paper's step plus one test (measured: the same instructions per sample as before).
        match self.nominal_drag {
            None => self.step_with(&Paper, t, chi, reference, command),
            Some(drag) => {
                let (d_xy, d_z) = (drag[drag::D_XY], drag[drag::D_Z]);
                self.step_with_drag(d_xy, d_z, t, chi, reference, command)
            }
        }
    }

    /// [`Controller::step_into`] for the model with linear rotor drag `[d_xy, d_z]` (passed as
    /// two scalars, in registers: as an array, in memory, it cost 14 instructions per step more,
    /// callgrind on `fb_nominal` with `rotor_drag`).
    #[inline(never)]
    fn step_with_drag(
        &mut self,
        d_xy: R,
        d_z: R,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
        command: &mut Command<R>,
    ) -> Result<(), ControlError> {
        let mut coefficients = [R::ZERO; drag::LEN];
        coefficients[drag::D_XY] = d_xy;
        coefficients[drag::D_Z] = d_z;
        let model = WithDrag { drag: coefficients };
        self.step_with(&model, t, chi, reference, command)
    }

    /// [`Controller::step_into`] for the controller's model `model`.
    #[inline(always)]
    fn step_with(
        &mut self,
        model: &impl FlatModel<R>,
        t: R,
        chi: &[R; 12],
        reference: &[R; 18],
        command: &mut Command<R>,
    ) -> Result<(), ControlError> {
        let memory = self.memory.as_ref().ok_or(ControlError::NotReset)?;
        finite("t", &[t])?;
        finite("state", chi)?;
        finite("reference", reference)?;
        model.guard_reference(&self.guards, reference)?;
        let ext = memory.extension;
        self.guards.state(chi, reference, ext.xi)?;
        command.reference_excess = self.reference_excess(model, reference);

        let feedback = self.config.linearization == Linearization::Feedback;
        // The estimator advanced to this sample (on a copy: committed below), and the state with
        // its position and velocity in place of the measured ones.
        let estimator = match &self.derivatives {
            Derivatives::Estimator(filter, e) => {
                let mut e = *e;
                e.advance(filter, &POSITION.map(|i| chi[i]), &VELOCITY.map(|i| chi[i]));
                // Per axis, one sum of p̂, v̂, d̂, r̂: finite only if they are (or so large that
                // the sum overflows, then reported as the overflow it nearly is): 3 checks for 12
                // (60 instructions of the f32 step on the MCU).
                finite("estimate", &e.axes().map(|[p, v, d, r]| p + v + d + r))?;
                Some(e)
            }
            _ => None,
        };
        let estimated = estimator.as_ref().map(|e| {
            let mut estimated = *chi;
            for c in 0..3 {
                let [p, v, _, _] = e.axis(c);
                estimated[POSITION[c]] = p;
                estimated[VELOCITY[c]] = v;
            }
            estimated
        });
        let state = estimated.as_ref().unwrap_or(chi);
        // Built in place: the z the law uses, the sliding vectors, v, and the extension's ξ̈
        // (every field is written below).
        let d = &mut command.diagnostics;
        d.xi = ext.xi;
        d.xi_dot = ext.xi_dot;
        // z_meas, needed by the feedback law and by model-based sliding variables.
        let differentiators = match &self.derivatives {
            Derivatives::Differentiators(est) => Some(est),
            _ => None,
        };
        if feedback || differentiators.is_none() {
            d.z = model.flat_state(state, ext.xi, ext.xi_dot, &self.params);
            finite("flat state", &d.z)?;
        }
        d.sliding = match differentiators {
            Some(est) => est.sliding(reference),
            None => sliding_from_z(&d.z, reference),
        };
        // The model's acceleration at the measured state (the observers' known input), and
        // their estimate of what it misses added to s̈.
        let model_acceleration: [R; 3] = core::array::from_fn(|c| d.z[z::CHAIN_START[c] + 2]);
        if let Derivatives::Model(Some(observers)) = &self.derivatives {
            for (s, o) in d.sliding.iter_mut().zip(observers) {
                s[2] += o.disturbance();
            }
        }
        // The estimator's: the model's acceleration and jerk at the estimated state with the
        // lagged thrust (E9 of `estimator`; the next prediction's known input), plus d̂ and r̂.
        let mut known_input = None;
        if let (Some(e), Derivatives::Estimator(filter, _)) = (&estimator, &self.derivatives) {
            let at = |k: usize| -> [R; 3] { core::array::from_fn(|c| d.z[z::CHAIN_START[c] + k]) };
            let (velocity, acceleration, jerk) = (at(1), at(2), at(3));
            let (lagged, lagged_jerk) =
                e.lagged(filter, acceleration, jerk, velocity, ext.xi, ext.xi_dot);
            for c in 0..3 {
                let [_, _, disturbance, rate] = e.axis(c);
                d.sliding[c][2] += lagged[c] - acceleration[c] + disturbance;
                d.sliding[c][3] += lagged_jerk[c] - jerk[c] + rate;
            }
            known_input = Some(KnownInput {
                acceleration: lagged,
                jerk: lagged_jerk,
                attitude: [chi[chi::PHI], chi[chi::THETA], chi[chi::PSI]],
                thrust: [ext.xi, ext.xi_dot],
            });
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
                let ts = self.sample_time;
                core::array::from_fn(|i| (rates[i] - previous[i]) / ts)
            }
            // Eq. (10), and the first sample after a reset of the rate source.
            _ => highest_derivatives(reference),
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
        ) = match &self.allocator {
            None => (u1, u2, None, false),
            Some(a) => {
                let alloc = a.allocate(u1, &u2);
                (
                    alloc.u1,
                    alloc.u2,
                    Some(alloc.rotor_thrusts),
                    alloc.saturated,
                )
            }
        };

        // Commit (nothing failed): advance the extension exactly over Ts, feed the differentiators.
        let ts = self.sample_time;
        if let Some(memory) = &mut self.memory {
            memory.extension = match self.thrust_range {
                Some(range) => ext.advanced(law.xi_ddot, ts).within(range),
                None => ext.advanced(law.xi_ddot, ts),
            };
            memory.previous_rates = Some(rates);
            match &mut self.derivatives {
                Derivatives::Estimator(_, slot) => {
                    if let (Some(mut e), Some(input)) = (estimator, known_input) {
                        e.set_input(input);
                        *slot = e;
                    }
                }
                Derivatives::Model(Some(observers)) => {
                    for ((o, index), a) in
                        observers.iter_mut().zip(POSITION).zip(model_acceleration)
                    {
                        o.update(chi[index], a);
                    }
                }
                Derivatives::Model(None) => {}
                Derivatives::Differentiators(est) => {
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
        }
        Ok(())
    }
}

pub(crate) mod sealed {
    use super::{Command, ControlError, Controller};

    /// The controller's `reset` and `step_into`, compiled in this crate for each scalar: a
    /// supertrait of [`crate::Real`], implemented for `f64` and `f32` only (so `Real` is sealed).
    ///
    /// [`Controller<R>`]'s methods are generic, and a generic function is compiled anew in each
    /// crate that calls it (quadsim, the Python binding, the benchmarks, firmware), optimised
    /// with that crate's code around it. These non-generic impls compile the step of each
    /// scalar once, here — as quadflat compiles the maps once per scalar — so every caller runs
    /// the same machine code, the one the callgrind counts of BENCHMARKS.md measure.
    pub trait Compiled: Sized {
        fn reset(
            controller: &mut Controller<Self>,
            t: Self,
            chi: &[Self; 12],
            reference: &[Self; 18],
        ) -> Result<(), ControlError>
        where
            Self: crate::Real;
        fn step_into(
            controller: &mut Controller<Self>,
            t: Self,
            chi: &[Self; 12],
            reference: &[Self; 18],
            command: &mut Command<Self>,
        ) -> Result<(), ControlError>
        where
            Self: crate::Real;
    }

    /// `Compiled` for each scalar: the same two calls, monomorphic.
    macro_rules! compiled {
        ($($scalar:ty),*) => {$(
            impl Compiled for $scalar {
                fn reset(
                    controller: &mut Controller<$scalar>,
                    t: $scalar,
                    chi: &[$scalar; 12],
                    reference: &[$scalar; 18],
                ) -> Result<(), ControlError> {
                    controller.reset_any(t, chi, reference)
                }
                fn step_into(
                    controller: &mut Controller<$scalar>,
                    t: $scalar,
                    chi: &[$scalar; 12],
                    reference: &[$scalar; 18],
                    command: &mut Command<$scalar>,
                ) -> Result<(), ControlError> {
                    controller.step_into_any(t, chi, reference, command)
                }
            }
        )*};
    }
    compiled!(f64, f32);
}
