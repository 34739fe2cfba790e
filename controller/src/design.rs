//! The design rule of issue 8: a working [`ControllerConfig`] from a vehicle's authority alone
//! (docs/ROTORPY_DESIGN.md, "Default configuration rule"; `quadflat.design` in Python reads
//! RotorPy's `quad_params` into a [`VehicleAuthority`] and calls [`design`]).
//!
//! In the controller's terms (`v_sm = −γ λ^ρ U(s, ṡ/λ, …)`, [`crate::hosm`], `|U| ≤ 1`):
//!
//! 1. **Authority.** `α_i = τ_i / I_i` per body axis from the hover torque authority τ
//!    ([`VehicleAuthority::torque`]); since x⁗ ≈ g θ̈ near hover (Eq. 1 differentiated twice),
//!    the snap authority of the horizontal channels is `g · min(α_x, α_y)`.
//! 2. **Amplitude and motor lag.** `A = γ λ⁴` of x, y, z is the smaller of `authority_fraction`
//!    of the snap authority and `lag_accuracy / τ_m⁴` (a sign-based 4-SMC behind a lag τ_m
//!    chatters with an amplitude of order `A τ_m⁴` in s). Yaw: `γ_4` (λ_4 = 1) is the smaller of
//!    `yaw_authority_fraction · α_z` and `yaw_lag_accuracy / τ_m²` (ρ = 2). With τ_m = 0 only
//!    the authority bounds apply.
//!
//!    With [`DesignRule::lag_compensation`] (an option, off by default: on RotorPy's Crazyflie
//!    at 500 Hz it misses the design study's goal on one flight the default meets,
//!    docs/ROTORPY_DESIGN.md; docs/VEHICLES.md) the actuators are driven through
//!    [`crate::lag`]'s compensator, which makes them respond with `τ_c ≤ τ_m` at the price of
//!    multiplying the law's switching by `τ_m / τ_c` on its way to the rotors. Both prices are
//!    bounded by the constants above: the lag chattering `A τ_c⁴ ≤ lag_accuracy`, and the
//!    amplified switching `A τ_m / τ_c ≤ authority_fraction · snap authority` (what the rotors
//!    see stays within the fraction of their authority the law is given). The largest A under
//!    both is at `τ_c⁵ = lag_accuracy · τ_m / (authority_fraction · snap)` when that is below
//!    τ_m (else `τ_c = τ_m`: no compensation, and A as without it), so
//!    `A = min(authority_fraction · snap · τ_c / τ_m, lag_accuracy / τ_c⁴)` in every case; yaw
//!    `γ_4 = min(yaw_authority_fraction · α_z · τ_c / τ_m, yaw_lag_accuracy / τ_c²)`. The
//!    configuration's [`ControllerConfig::motor_lag`] carries (τ_m, τ_c) when τ_c < τ_m.
//! 3. **Time scale.** `λ = (A / normalized_gain)^(1/4)`, with γ = `normalized_gain` on x, y, z.
//! 4. **Differentiator.** Levant's differentiator of order 3 on x, y, z (order 1 on ψ) with
//!    `L = 2 A + snap_bound` (`L_ψ = γ_4`); model-aided ([`DesignRule::model_aided`]: told the
//!    law's v as the known x⁗, ψ̈) with `L = unmodelled_snap` instead, a bound of `|x⁗ − v|`.
//! 5. **Law.** The position law of [`DesignRule::position_law`] (quasi-continuous by default), the
//!    SOSM of Eq. (11) on ψ.
//! 6. **Bounds.** With the rotors' thrust range ([`VehicleAuthority::rotor_thrust`]) the
//!    extension ξ is kept within the collective range `4 [F_min, F_max]`
//!    ([`ControllerConfig::thrust_range`]) and the reference is checked every sample against
//!    `|x*⁗| ≤ 2A + snap_bound`, the differentiator's L (a reference snap beyond it, e.g. 311 m/s⁴
//!    against the 132 of a lag-bound A = 56, makes the estimates lag: docs/VEHICLES.md; the
//!    worst case `|x*⁗| + A ≤ L` is not required: raising L to it made the Hummingbird's 1-s step
//!    worse, 33 → 160 mm RMS) and the torque left after the sliding term's share
//!    (`authority_fraction · τ_i`, [`crate::feasibility`]), the torque at the reference's
//!    attitude with the sliding term's most, and, between samples, the lag within the amplitude,
//!    `(τ + Ts) |x*⁽⁵⁾| ≤ A` and `(τ + Ts) |dψ̈*/dt| ≤ γ_4` (τ = τ_c with the compensation:
//!    [`ReferenceBounds::lag_delay`]); without it, the snap and the lag only.
//! 7. **Feedforward.** v* of Eq. (10) from [`DesignRule::feedforward`]: by default
//!    [`FeedforwardSource::ReferenceRate`], the rate of the reference's x⃛*, ψ̇* over the last
//!    sample, which follows the reference's own snap within `Ts/2 · max|x*⁽⁵⁾|` on a consistent
//!    reference and is 0 where a reference holds still (x⃛* ≡ 0) but reports a snap (RotorPy's
//!    `MinSnap` after its end: docs/ROTORPY_DESIGN.md).
use core::fmt;

use crate::config::{
    ControllerConfig, DerivativeSource, DifferentiatorConfig, FeedforwardSource, GuardConfig,
    HosmConfig, Linearization, Params, PositionLaw,
};
use crate::feasibility::ReferenceBounds;
use crate::lag::MotorLag;

/// What the rule needs to know of a vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleAuthority {
    /// m, g, I: the controller's nominal model and the rule's `α_i = τ_i / I_i`, `g · α`.
    pub params: Params,
    /// Largest torque per body axis x, y, z \[N m\] that keeps the hover thrust (for RotorPy:
    /// `Σ_r |a_ri| ΔF`, `ΔF = min(F_max − F_h, F_h − F_min)`, computed by `quadflat.design`).
    pub torque: [f64; 3],
    /// Motor time constant τ_m \[s\] (0: no lag bound).
    pub motor_time_constant: f64,
    /// Per-rotor thrust range [F_min, F_max] \[N\] of the four rotors (RotorPy: `k_eta ·
    /// rotor_speed_{min,max}²`), from which `torque` was computed; `None`: unknown (no thrust
    /// range and no thrust or torque bounds of the reference, rule step 6).
    pub rotor_thrust: Option<[f64; 2]>,
}

impl VehicleAuthority {
    /// Angular acceleration authority `α_i = τ_i / I_i` \[rad/s²\].
    pub fn angular_acceleration(&self) -> [f64; 3] {
        let [ix, iy, iz] = self.params.inertia;
        [
            self.torque[0] / ix,
            self.torque[1] / iy,
            self.torque[2] / iz,
        ]
    }

    /// Snap authority of the horizontal channels `g · min(α_x, α_y)` \[m/s⁴\].
    pub fn snap(&self) -> f64 {
        let a = self.angular_acceleration();
        self.params.gravity * a[0].min(a[1])
    }
}

/// The rule's constants and the choices it leaves to the user (defaults: [`DesignRule::DEFAULT`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignRule {
    /// Ts \[s\].
    pub sample_time: f64,
    pub linearization: Linearization,
    /// Levant differentiators on the measured outputs (`true`) or model-based derivatives.
    pub differentiator: bool,
    /// The differentiators told the law's v as the known x⁗, ψ̈
    /// ([`DifferentiatorConfig::model_input`]); L of x, y, z is then `unmodelled_snap`.
    pub model_aided: bool,
    /// Bound \[m/s⁴\] of `|x⁗ − v|`, the snap the model does not predict (model-aided L).
    pub unmodelled_snap: f64,
    /// With model-based derivatives: the disturbance observer's bandwidth ω \[rad/s\]
    /// ([`ControllerConfig::disturbance_bandwidth`]).
    pub disturbance_bandwidth: Option<f64>,
    pub position_law: PositionLaw,
    /// v* of Eq. (10).
    pub feedforward: FeedforwardSource,
    /// Fraction (0, 1] of the snap authority given to the sliding term of x, y, z.
    pub authority_fraction: f64,
    /// Fraction (0, 1] of the yaw angular acceleration authority given to γ_4.
    pub yaw_authority_fraction: f64,
    /// Bound \[m\] of the lag chattering `A τ_m⁴` of the position channels.
    pub lag_accuracy: f64,
    /// Bound \[rad\] of the lag chattering `γ_4 τ_m²` of ψ.
    pub yaw_lag_accuracy: f64,
    /// γ of x, y, z in the time `λ t` (50: issue 7).
    pub normalized_gain: f64,
    /// Bound \[m/s⁴\] of the reference's |x*⁗|.
    pub snap_bound: f64,
    /// Drive the lagged actuators through [`crate::lag`]'s compensator (rule step 2; default
    /// false).
    pub lag_compensation: bool,
}

impl DesignRule {
    /// The study's defaults (docs/ROTORPY_DESIGN.md): Ts = 1 ms, feedback, differentiators on
    /// the measured positions (the configuration that meets the goal on every noise-free flight
    /// of the study, held-out vehicles included; with position noise it fails, where
    /// `differentiator: false` with a drag model holds), quasi-continuous law, reference-rate
    /// feedforward, 0.15, 0.1, 1.5 mm, 10 mrad, γ = 50, 20 m/s⁴, no lag compensation (the
    /// option of docs/VEHICLES.md; the default until it missed a goal flight at 500 Hz).
    pub const DEFAULT: DesignRule = DesignRule {
        sample_time: 1e-3,
        linearization: Linearization::Feedback,
        differentiator: true,
        model_aided: false,
        unmodelled_snap: 20.0,
        disturbance_bandwidth: None,
        position_law: PositionLaw::QuasiContinuous,
        feedforward: FeedforwardSource::ReferenceRate,
        authority_fraction: 0.15,
        yaw_authority_fraction: 0.1,
        lag_accuracy: 1.5e-3,
        yaw_lag_accuracy: 1e-2,
        normalized_gain: 50.0,
        snap_bound: 20.0,
        lag_compensation: false,
    };

    fn validate(&self) -> Result<(), DesignError> {
        fraction("authority_fraction", self.authority_fraction)?;
        positive("normalized_gain", self.normalized_gain)?;
        positive("snap_bound", self.snap_bound)?;
        positive("unmodelled_snap", self.unmodelled_snap)?;
        positive("lag_accuracy", self.lag_accuracy)?;
        positive("yaw_lag_accuracy", self.yaw_lag_accuracy)?;
        fraction("yaw_authority_fraction", self.yaw_authority_fraction)?;
        if let Some(w) = self.disturbance_bandwidth {
            positive("disturbance_bandwidth", w)?;
        }
        positive("sample_time", self.sample_time)
    }
}

/// An input of the rule outside its admissible set (the field is named as in `quadflat.design`'s
/// options and [`VehicleAuthority`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignError {
    pub field: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let DesignError {
            field,
            value,
            expected,
        } = self;
        write!(f, "{field} = {value}: expected {expected}")
    }
}

impl core::error::Error for DesignError {}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), DesignError> {
    if ok {
        Ok(())
    } else {
        Err(DesignError {
            field,
            value,
            expected,
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), DesignError> {
    check(
        field,
        value,
        value.is_finite() && value > 0.0,
        "a finite value > 0",
    )
}

fn fraction(field: &'static str, value: f64) -> Result<(), DesignError> {
    positive(field, value)?;
    check(field, value, value <= 1.0, "a value in (0, 1]")
}

/// The rule (module doc) for `vehicle`: nominal model = `vehicle.params`, no allocation, default
/// guards. Every input is validated; the result passes [`ControllerConfig::validate`] (a
/// non-finite or non-positive derived gain, e.g. from an overflow, is an error, never a NaN).
pub fn design(
    vehicle: &VehicleAuthority,
    rule: &DesignRule,
) -> Result<ControllerConfig, DesignError> {
    rule.validate()?;
    positive("mass", vehicle.params.mass)?;
    positive("gravity", vehicle.params.gravity)?;
    const INERTIA: [&str; 3] = ["inertia[0]", "inertia[1]", "inertia[2]"];
    const TORQUE: [&str; 3] = ["torque[0]", "torque[1]", "torque[2]"];
    for i in 0..3 {
        positive(INERTIA[i], vehicle.params.inertia[i])?;
        positive(TORQUE[i], vehicle.torque[i])?;
    }
    let tau = vehicle.motor_time_constant;
    check(
        "motor_time_constant",
        tau,
        tau.is_finite() && tau >= 0.0,
        "a finite value >= 0",
    )?;
    if let Some([low, high]) = vehicle.rotor_thrust {
        check(
            "rotor_thrust[0]",
            low,
            low.is_finite() && low >= 0.0,
            "a finite value >= 0",
        )?;
        let hover = 0.25 * vehicle.params.mass * vehicle.params.gravity;
        check(
            "rotor_thrust[1]",
            high,
            high.is_finite() && high > hover && low < hover,
            "a finite value above the hover thrust per rotor, with rotor_thrust[0] below it",
        )?;
    }
    let authority = rule.authority_fraction * vehicle.snap();
    let yaw_authority = rule.yaw_authority_fraction * vehicle.angular_acceleration()[2];
    let mut amplitude = authority;
    let mut yaw_amplitude = yaw_authority;
    let mut motor_lag = None;
    if tau > 0.0 {
        // Step 2: τ_c at the intersection of the two bounds, at most τ_m (no compensation).
        let compensated = if rule.lag_compensation {
            libm::pow(rule.lag_accuracy * tau / authority, 0.2).min(tau)
        } else {
            tau
        };
        let ratio = compensated / tau;
        amplitude = (authority * ratio).min(rule.lag_accuracy / libm::pow(compensated, 4.0));
        yaw_amplitude =
            (yaw_authority * ratio).min(rule.yaw_lag_accuracy / (compensated * compensated));
        if compensated < tau {
            motor_lag = Some(MotorLag {
                time_constant: tau,
                compensated_time_constant: compensated,
            });
        }
    }
    positive("amplitude", amplitude)?;
    positive("yaw_amplitude", yaw_amplitude)?;
    let scale = libm::pow(amplitude / rule.normalized_gain, 0.25);
    positive("time_scale", scale)?;
    let gain = rule.normalized_gain;
    let derivative_source = if rule.differentiator {
        let lipschitz = if rule.model_aided {
            rule.unmodelled_snap
        } else {
            2.0 * amplitude + rule.snap_bound
        };
        positive("differentiator_lipschitz", lipschitz)?;
        DerivativeSource::Differentiator(DifferentiatorConfig {
            lipschitz: [lipschitz, lipschitz, lipschitz, yaw_amplitude],
            position_order: 3,
            yaw_order: 1,
            model_input: rule.model_aided,
        })
    } else {
        DerivativeSource::Model
    };
    let torque = vehicle.torque;
    let reference_bounds = ReferenceBounds {
        // The reference's own snap within the differentiator's L = 2A + snap_bound.
        snap: 2.0 * amplitude + rule.snap_bound,
        rotor_thrust: vehicle.rotor_thrust,
        // τ_i was computed at the hover margin ΔF_h: arm_i = τ_i / ΔF_h.
        torque_arm: match vehicle.rotor_thrust {
            Some([low, high]) => {
                let hover = 0.25 * vehicle.params.mass * vehicle.params.gravity;
                let margin = (high - hover).min(hover - low);
                torque.map(|t| t / margin)
            }
            None => [1.0; 3],
        },
        torque_reserve: [
            rule.authority_fraction * torque[0],
            rule.authority_fraction * torque[1],
            rule.yaw_authority_fraction * torque[2],
        ],
        // The motors as the design drives them (τ_c, else τ_m) and one sample.
        lag_delay: motor_lag.map_or(tau, |l| l.compensated_time_constant) + rule.sample_time,
    };
    Ok(ControllerConfig {
        linearization: rule.linearization,
        sample_time: rule.sample_time,
        nominal: vehicle.params,
        nominal_drag: None,
        hosm: HosmConfig {
            position_law: rule.position_law,
            gains: [gain, gain, gain, yaw_amplitude],
            time_scales: [scale, scale, scale, 1.0],
            ..HosmConfig::PAPER
        },
        derivative_source,
        disturbance_bandwidth: rule.disturbance_bandwidth,
        feedforward: rule.feedforward,
        allocation: None,
        guards: GuardConfig::DEFAULT,
        motor_lag,
        thrust_range: vehicle
            .rotor_thrust
            .map(|[low, high]| [4.0 * low, 4.0 * high]),
        reference_bounds: Some(reference_bounds),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Controller;

    /// α = [10, 5, 1] rad/s², snap authority g · min(α_x, α_y) = 10 · 5 = 50 m/s⁴.
    fn vehicle(motor_time_constant: f64) -> VehicleAuthority {
        VehicleAuthority {
            params: Params {
                mass: 0.5,
                gravity: 10.0,
                inertia: [0.002, 0.004, 0.01],
            },
            torque: [0.02, 0.02, 0.01],
            motor_time_constant,
            rotor_thrust: None,
        }
    }

    /// Model-aided: L of x, y, z is `unmodelled_snap`, not 2 A + snap_bound.
    #[test]
    fn model_aided_differentiator() {
        let rule = DesignRule {
            model_aided: true,
            unmodelled_snap: 3.0,
            ..DesignRule::DEFAULT
        };
        let c = design(&vehicle(0.01), &rule).unwrap();
        let DerivativeSource::Differentiator(d) = c.derivative_source else {
            panic!("expected differentiators");
        };
        assert!(d.model_input);
        assert_eq!(d.lipschitz[..3], [3.0; 3]);
        assert!(close(d.lipschitz[3], 0.1));
        assert!(Controller::new(c).is_ok());
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs()
    }

    fn lipschitz(c: &ControllerConfig) -> [f64; 4] {
        match c.derivative_source {
            DerivativeSource::Differentiator(d) => d.lipschitz,
            _ => panic!("expected differentiators"),
        }
    }

    #[test]
    fn authority_limited() {
        // τ_m = 10 ms: lag bounds 1.5e-3 / 1e-8 = 1.5e5 and 1e-2 / 1e-4 = 100 are far above
        // A = 0.15 · 50 = 7.5 and γ_4 = 0.1 · 1 = 0.1.
        let v = vehicle(0.01);
        assert_eq!(v.angular_acceleration(), [10.0, 5.0, 1.0]);
        assert_eq!(v.snap(), 50.0);
        let c = design(&v, &DesignRule::DEFAULT).unwrap();
        // λ = (7.5 / 50)^(1/4) = 0.15^(1/4) = 0.6223329772884784.
        assert!(close(c.hosm.time_scales[0], 0.622_332_977_288_478_4));
        assert_eq!(
            c.hosm.time_scales[1..],
            [c.hosm.time_scales[0], c.hosm.time_scales[0], 1.0]
        );
        assert_eq!(c.hosm.gains[..3], [50.0; 3]);
        assert!(close(c.hosm.gains[3], 0.1));
        let l = lipschitz(&c);
        assert!(close(l[0], 2.0 * 7.5 + 20.0));
        assert!(close(l[3], 0.1));
        assert_eq!(c.hosm.position_law, PositionLaw::QuasiContinuous);
        assert_eq!(c.feedforward, FeedforwardSource::ReferenceRate);
        assert_eq!(c.sample_time, 1e-3);
        assert_eq!(c.nominal, v.params);
        assert!(Controller::new(c).is_ok());
    }

    #[test]
    fn motor_lag_limited() {
        // τ_m = 0.5 s without compensation (the default): A = min(7.5, 1.5e-3 / 0.0625 =
        // 0.024), γ_4 = min(0.1, 1e-2 / 0.25 = 0.04).
        const { assert!(!DesignRule::DEFAULT.lag_compensation) };
        let c = design(&vehicle(0.5), &DesignRule::DEFAULT).unwrap();
        assert_eq!(c.motor_lag, None);
        // λ = (0.024 / 50)^(1/4) = √√4.8e-4 = 0.14801656089845705.
        assert!(close(c.hosm.time_scales[0], 0.148_016_560_898_457_05));
        assert!(close(c.hosm.gains[3], 0.04));
        let l = lipschitz(&c);
        assert!(close(l[0], 2.0 * 0.024 + 20.0));
        assert!(close(l[3], 0.04));
        // Without lag only the authority binds.
        let free = design(&vehicle(0.0), &DesignRule::DEFAULT).unwrap();
        assert!(close(free.hosm.time_scales[0], 0.622_332_977_288_478_4));
        assert_eq!(free.motor_lag, None);
    }

    /// Rule step 2 with the compensation: τ_c⁵ = 1.5e-3 · 0.5 / 7.5 = 1e-4, τ_c = 10^(−0.8);
    /// then both bounds hold with equality, A τ_c⁴ = lag_accuracy and A τ_m / τ_c = 7.5, and
    /// γ_4 = min(0.1 · 1 · τ_c / τ_m, 1e-2 / τ_c² = 0.398) = 0.2 τ_c.
    #[test]
    fn motor_lag_compensated() {
        let compensated = DesignRule {
            lag_compensation: true,
            ..DesignRule::DEFAULT
        };
        let c = design(&vehicle(0.5), &compensated).unwrap();
        let lag = c.motor_lag.expect("compensated");
        let tau_c = libm::pow(10.0, -0.8);
        assert_eq!(lag.time_constant, 0.5);
        assert!(close(lag.compensated_time_constant, tau_c));
        let amplitude = 50.0 * libm::pow(c.hosm.time_scales[0], 4.0);
        assert!((amplitude * libm::pow(tau_c, 4.0) - 1.5e-3).abs() < 1e-15);
        assert!((amplitude * 0.5 / tau_c - 7.5).abs() < 1e-12);
        assert!(close(c.hosm.gains[3], 0.2 * tau_c));
        assert!(close(lipschitz(&c)[0], 2.0 * 15.0 * tau_c + 20.0));
        // The compensated motors respond with τ_c: the lag bound's delay is τ_c + Ts.
        assert!(close(c.reference_bounds.unwrap().lag_delay, tau_c + 1e-3));
        // A fast motor (the bounds' intersection beyond τ_m) is not compensated, and the
        // configuration is the uncompensated rule's, bit for bit.
        let fast = design(&vehicle(0.01), &compensated).unwrap();
        assert_eq!(fast, design(&vehicle(0.01), &DesignRule::DEFAULT).unwrap());
        assert_eq!(fast.motor_lag, None);
    }

    /// With the rotors' thrust range: the extension's range is four rotors', the reference
    /// bounds carry the torque per unit margin (τ_i / ΔF_h) and the sliding term's reserve.
    #[test]
    fn rotor_thrust_range_bounds() {
        let mut v = vehicle(0.01);
        // Hover 1.25 N per rotor; margin min(3 − 1.25, 1.25 − 0.25) = 1 N.
        v.rotor_thrust = Some([0.25, 3.0]);
        let c = design(&v, &DesignRule::DEFAULT).unwrap();
        assert_eq!(c.thrust_range, Some([1.0, 12.0]));
        let b = c.reference_bounds.unwrap();
        // L = 2A + snap_bound = 2 · 0.15 · 50 + 20.
        assert!(close(b.snap, 2.0 * 7.5 + 20.0));
        assert_eq!(b.snap, lipschitz(&c)[0]);
        assert_eq!(b.torque_arm, [0.02, 0.02, 0.01]);
        assert!(close(b.torque_reserve[0], 0.15 * 0.02) && close(b.torque_reserve[2], 0.1 * 0.01));
        // τ_m + Ts: 10 ms motors, uncompensated, at 1 kHz.
        assert!(close(b.lag_delay, 0.01 + 1e-3));
        assert!(Controller::new(c).is_ok());
        v.rotor_thrust = Some([1.5, 3.0]);
        assert_eq!(
            design(&v, &DesignRule::DEFAULT).unwrap_err().field,
            "rotor_thrust[1]"
        );
        v.rotor_thrust = Some([-1.0, 3.0]);
        assert_eq!(
            design(&v, &DesignRule::DEFAULT).unwrap_err().field,
            "rotor_thrust[0]"
        );
    }

    #[test]
    fn model_derivatives_and_options() {
        let rule = DesignRule {
            differentiator: false,
            position_law: PositionLaw::Nested,
            linearization: Linearization::Feedforward,
            feedforward: FeedforwardSource::Reference,
            sample_time: 2e-3,
            ..DesignRule::DEFAULT
        };
        let c = design(&vehicle(0.01), &rule).unwrap();
        assert_eq!(c.feedforward, FeedforwardSource::Reference);
        assert_eq!(c.derivative_source, DerivativeSource::Model);
        assert_eq!(c.hosm.position_law, PositionLaw::Nested);
        assert_eq!(c.linearization, Linearization::Feedforward);
        assert_eq!(c.sample_time, 2e-3);
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let field = |v: &VehicleAuthority, r: &DesignRule| design(v, r).unwrap_err().field;
        let d = DesignRule::DEFAULT;
        let v = vehicle(0.01);
        let rule = |f: fn(&mut DesignRule)| {
            let mut r = d;
            f(&mut r);
            r
        };
        assert_eq!(
            field(&v, &rule(|r| r.authority_fraction = 1.5)),
            "authority_fraction"
        );
        assert_eq!(
            field(&v, &rule(|r| r.normalized_gain = -1.0)),
            "normalized_gain"
        );
        assert_eq!(field(&v, &rule(|r| r.snap_bound = f64::NAN)), "snap_bound");
        assert_eq!(
            field(&v, &rule(|r| r.yaw_authority_fraction = 0.0)),
            "yaw_authority_fraction"
        );
        assert_eq!(
            field(&v, &rule(|r| r.sample_time = f64::INFINITY)),
            "sample_time"
        );
        assert_eq!(field(&vehicle(-1.0), &d), "motor_time_constant");
        assert_eq!(field(&vehicle(f64::NAN), &d), "motor_time_constant");
        let mut no_torque = v;
        no_torque.torque[1] = 0.0;
        assert_eq!(field(&no_torque, &d), "torque[1]");
        let mut no_inertia = v;
        no_inertia.params.inertia[2] = f64::NAN;
        assert_eq!(field(&no_inertia, &d), "inertia[2]");
        // A lag so long that τ_m⁴ overflows: the bound underflows to 0, an error, not λ = 0.
        assert_eq!(field(&vehicle(1e100), &d), "amplitude");
        // Compensated, A = 7.5 τ_c / τ_m stays positive (a vanishing but valid λ).
        let compensated = rule(|r| r.lag_compensation = true);
        assert!(design(&vehicle(1e100), &compensated).is_ok());
        let e = design(&v, &rule(|r| r.authority_fraction = 1.5)).unwrap_err();
        assert_eq!(
            std::format!("{e}"),
            "authority_fraction = 1.5: expected a value in (0, 1]"
        );
    }
}
