//! Controller configuration: the paper's defaults and validation on construction.
use core::fmt;

use crate::differentiator::MAX_ORDER;
use crate::estimator::EstimatorConfig;
use crate::feasibility::ReferenceBounds;
use crate::lag::MotorLag;
pub use quadflat::model::{Params, RotorDrag};

/// Which state the linearizing law (7) is evaluated on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Linearization {
    /// Fig. 2: z from the measured state χ and the extension (ξ, ξ̇) through the inverse map.
    Feedback,
    /// Fig. 3: z = z*, the reference's flat-output derivatives.
    Feedforward,
}

impl Linearization {
    /// Its name in files and results: `"feedback"`, `"feedforward"` (equal to the serde name).
    pub const fn name(self) -> &'static str {
        match self {
            Linearization::Feedback => "feedback",
            Linearization::Feedforward => "feedforward",
        }
    }
}

/// Law of the three position channels x, y, z (ρ = 4). ψ always uses the SOSM of Eq. (11).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum PositionLaw {
    /// Levant's nested 4-SMC, Eq. (11).
    Nested,
    /// Levant's quasi-continuous 4-SMC (IEEE TAC 2005).
    QuasiContinuous,
}

/// Where the feedforward v* of Eq. (10) comes from (the feedforward linearization's z* is the
/// reference's in both cases).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum FeedforwardSource {
    /// Eq. (10): v* = σ*⁽⁴⁾ = [x⁗* y⁗* z⁗* ψ̈*], the reference's own highest derivatives.
    Reference,
    /// The rate of the reference's next-lower derivatives over the last sample:
    /// `v*_k = (x⃛*_k − x⃛*_{k−1}) / Ts` per position axis and `(ψ̇*_k − ψ̇*_{k−1}) / Ts` for ψ.
    /// For a consistent reference (x⃛* the integral of x⁗*) this is the mean of x⁗* over
    /// [t_{k−1}, t_k], so it differs from x⁗*(t_k) by at most `Ts/2 · max|x*⁽⁵⁾|` (ψ:
    /// `Ts/2 · max|ψ*⁽³⁾|`); for a reference that is not a trajectory (e.g. RotorPy's `MinSnap`
    /// after its end: x⃛* ≡ 0 with a constant x⁗* ≠ 0) it is the feedforward the lower
    /// derivatives imply (there 0). The first sample after [`crate::Controller::reset`] has no
    /// previous reference and uses the reference's own x⁗*, ψ̈*. It assumes a new reference
    /// every Ts: stepping several samples on one reference gives v* = 0 after the first.
    ReferenceRate,
}

impl FeedforwardSource {
    /// Its name in files and results: `"reference"`, `"reference_rate"` (equal to the serde name).
    pub const fn name(self) -> &'static str {
        match self {
            FeedforwardSource::Reference => "reference",
            FeedforwardSource::ReferenceRate => "reference_rate",
        }
    }
}

/// Levant differentiators fed by the measured x, y, z and (unwrapped) ψ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DifferentiatorConfig {
    /// Lipschitz constant L of the highest estimated derivative's derivative, i.e. a bound on
    /// `|f^(n+1)|`, per channel x, y, z, ψ (SI units: m/s^(n+1), rad/s^(n+1)).
    pub lipschitz: [f64; 4],
    /// Differentiator order n for x, y, z (3..=5; 3 gives s, ṡ, s̈, s⃛ with `|x⁗| ≤ L`).
    pub position_order: usize,
    /// Differentiator order n for ψ (1..=5; 1 gives s, ṡ with `|ψ̈| ≤ L`).
    pub yaw_order: usize,
    /// Model-aided: each channel's differentiator is told the law's v of the sample as the known
    /// part of `f^(n+1)` (x⁗ = v, ψ̈ = v_ψ under the controller's model with the feedback law;
    /// orders 3 and 1), so L bounds only what the model does not predict, `|x⁗ − v|`
    /// (drag left over, wind, motor lag), and the measurement noise reaches the estimates scaled
    /// by that smaller L (`crate::differentiator`, "Known input"). `false`: L bounds |x⁗| itself.
    pub model_input: bool,
}

impl DifferentiatorConfig {
    /// Orders 3 (positions) and 1 (ψ): the lowest that deliver the derivatives the laws need, so L
    /// bounds v itself. With the paper's gains (|v_sm| = 800, 400) plus reference and disturbance
    /// terms, L = 1000 m/s⁴ and 500 rad/s² bound |x⁗| and |ψ̈|.
    pub const PAPER: DifferentiatorConfig = DifferentiatorConfig {
        lipschitz: [1000.0, 1000.0, 1000.0, 500.0],
        position_order: 3,
        yaw_order: 1,
        model_input: false,
    };
}

/// Where the sliding variables' derivatives come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DerivativeSource {
    /// z_meas = state_to_flat(χ, ξ, ξ̇; nominal) minus z* (the paper's reading).
    Model,
    /// Levant differentiators on measured x, y, z, ψ, minus the reference's derivatives.
    Differentiator(DifferentiatorConfig),
    /// The Kalman filter of [`crate::estimator`] on the measured position and velocity (and an
    /// accelerometer, if fed): s, ṡ from its p̂, v̂; s̈ and s⃛ from the model at the estimated
    /// state plus its d̂ and r̂ (Eq. E0 there); ψ as with [`DerivativeSource::Model`].
    Estimator(EstimatorConfig),
}

/// The HOSM battery, Eq. (10)–(11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HosmConfig {
    pub position_law: PositionLaw,
    /// γ1..γ4 (paper: 800, 800, 800, 400).
    pub gains: [f64; 4],
    /// Time scale λ per channel x, y, z, ψ (paper: 1); see [`crate::hosm`] for its exact meaning:
    /// the law becomes `−γ λ^ρ U(s, ṡ/λ, …)` and converges λ times faster.
    pub time_scales: [f64; 4],
    /// β1..β3 of the nested law, Eq. (11) (paper: ½, 1, 3).
    pub nested_coefficients: [f64; 3],
    /// β1..β3 of the quasi-continuous law (Levant 2005: ½, 1, 3).
    pub quasi_continuous_coefficients: [f64; 3],
    /// β of the ψ SOSM, Eq. (11) (paper: 1).
    pub yaw_coefficient: f64,
}

impl HosmConfig {
    /// Eq. (11) with the paper's gains and λ = 1.
    pub const PAPER: HosmConfig = HosmConfig {
        position_law: PositionLaw::Nested,
        gains: [800.0, 800.0, 800.0, 400.0],
        time_scales: [1.0; 4],
        nested_coefficients: [0.5, 1.0, 3.0],
        quasi_continuous_coefficients: [0.5, 1.0, 3.0],
        yaw_coefficient: 1.0,
    };
}

/// Rotor layout and limits for the allocation `u1 = ΣFi`,
/// `u2 = [L(F2 − F4), L(F3 − F1), k(F1 + F3 − F2 − F4)]` (Mi = k Fi).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationConfig {
    /// L \[m\] (paper, Table I: 8.84e-2).
    pub arm_length: f64,
    /// k \[m\]: rotor reaction moment per unit thrust (not given in the paper).
    pub yaw_moment_coefficient: f64,
    /// Per-rotor thrust limits \[N\], `0 ≤ min < max`.
    pub min_rotor_thrust: f64,
    pub max_rotor_thrust: f64,
}

/// Domain guards of the flat maps and bounds of the measured state (see [`crate::guards`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardConfig {
    /// Smallest admissible thrust \[N\], for the reference's `m|α*|` and for ξ.
    pub min_thrust: f64,
    /// Largest admissible |φ|, |θ| \[rad\], of the measured state and of the reference.
    pub max_tilt: f64,
    /// Largest admissible distance \[m\] of the measured position from the reference's, per
    /// axis: beyond it the measurement is an error, not a (saturated) command.
    pub max_position_error: f64,
    /// Largest admissible |v − v*| \[m/s\] per axis of the measured velocity.
    pub max_velocity_error: f64,
    /// Largest admissible |p|, |q|, |r| \[rad/s\] of the measured body rates.
    pub max_body_rate: f64,
}

impl GuardConfig {
    /// 1 % of the paper's hover thrust (0.049 N) and 85°; and, for the measured state, bounds
    /// an order of magnitude beyond anything a quadrotor does, so a value beyond them is a
    /// broken sensor, a unit or frame mix-up or an already diverged simulation, never a state to
    /// command from: 10 km from the reference (a motion-capture volume is metres, a local GNSS
    /// frame kilometres), 1000 m/s from the reference's velocity (three times the speed of
    /// sound; racing quadrotors reach 50 m/s), 1000 rad/s of body rate (ten times RotorPy's own
    /// safety exit, `simulate.safety_exit`; a flip peaks at 20–30 rad/s). They are not
    /// divergence detectors: the paper's diverging runs pass 100 m/s before their 20 m
    /// tracking bound, and are reported by the simulator, as before.
    pub const DEFAULT: GuardConfig = GuardConfig {
        min_thrust: 0.01 * 0.5 * 9.81,
        max_tilt: 85.0 * core::f64::consts::PI / 180.0,
        max_position_error: 1e4,
        max_velocity_error: 1e3,
        max_body_rate: 1e3,
    };
}

/// Everything the controller needs; validated by [`crate::Controller::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    pub linearization: Linearization,
    /// Ts \[s\]: the controller is called every Ts; the differentiators and the extension use it.
    pub sample_time: f64,
    /// The controller's model (may differ from the plant's).
    pub nominal: Params,
    /// Linear rotor drag of the controller's model, D = diag(d_xy, d_xy, d_z) \[1/s\]
    /// (Faessler, Franchi, Scaramuzza, RA-L 2018): with it, reset and step evaluate quadflat's
    /// `drag_*` maps instead of the paper's (the rotational dynamics are model (1)'s); `None`:
    /// model (1), the paper's maps.
    pub nominal_drag: Option<RotorDrag>,
    pub hosm: HosmConfig,
    pub derivative_source: DerivativeSource,
    /// With [`DerivativeSource::Model`] only: the bandwidth ω \[rad/s\] of a disturbance
    /// observer per axis whose estimate of the unmodelled acceleration is added to the model's
    /// s̈ ([`crate::observer`]); `None`: none (the paper).
    pub disturbance_bandwidth: Option<f64>,
    /// v* of Eq. (10) (paper: [`FeedforwardSource::Reference`]).
    pub feedforward: FeedforwardSource,
    pub allocation: Option<AllocationConfig>,
    pub guards: GuardConfig,
    /// The actuators' first-order lag and the compensation the design assumes
    /// ([`crate::lag`]): the commands are the inputs the law wants *applied*; whoever drives the
    /// actuators applies a [`crate::lag::LagCompensator`] with it in the lagged variable (rotor
    /// speeds in `quadflat.rotorpy`, the inputs in quadsim). `None`: no compensation (the paper).
    pub motor_lag: Option<MotorLag>,
    /// The collective thrust \[N\] the rotors can apply, `[min, max]`: the dynamic extension ξ
    /// is kept within it (ξ̇ stopped at a limit), so it does not wind up against saturated rotors.
    /// `None`: unbounded (the paper).
    pub thrust_range: Option<[f64; 2]>,
    /// What the design assumes of the reference ([`crate::feasibility`]): checked every sample
    /// and reported in [`crate::Command::reference_excess`]; [`crate::Controller::check_reference`]
    /// refuses a sample beyond them. `None`: no check (the paper).
    pub reference_bounds: Option<ReferenceBounds>,
}

impl ControllerConfig {
    /// The paper's controller: Table I parameters, Eq. (11) gains, model-based derivatives, no
    /// allocation, v* = σ*⁽⁴⁾ (Eq. 10), Ts = 1e-4 s (the paper does not state Ts).
    pub fn paper(linearization: Linearization) -> Self {
        ControllerConfig {
            linearization,
            sample_time: 1e-4,
            nominal: Params::PAPER,
            nominal_drag: None,
            hosm: HosmConfig::PAPER,
            derivative_source: DerivativeSource::Model,
            disturbance_bandwidth: None,
            feedforward: FeedforwardSource::Reference,
            allocation: None,
            guards: GuardConfig::DEFAULT,
            motor_lag: None,
            thrust_range: None,
            reference_bounds: None,
        }
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("sample_time", self.sample_time)?;
        positive("nominal.mass", self.nominal.mass)?;
        positive("nominal.gravity", self.nominal.gravity)?;
        const INERTIA: [&str; 3] = [
            "nominal.inertia[0]",
            "nominal.inertia[1]",
            "nominal.inertia[2]",
        ];
        for (name, &value) in INERTIA.iter().zip(&self.nominal.inertia) {
            positive(name, value)?;
        }
        if let Some(w) = self.disturbance_bandwidth {
            positive("disturbance_bandwidth", w)?;
            if self.derivative_source != DerivativeSource::Model {
                return Err(invalid(
                    "disturbance_bandwidth",
                    w,
                    "no value with differentiators or the estimator (it corrects the model-based s̈)",
                ));
            }
        }
        if let Some(drag) = &self.nominal_drag {
            non_negative("nominal_drag.horizontal", drag.horizontal)?;
            non_negative("nominal_drag.vertical", drag.vertical)?;
        }
        const GAINS: [&str; 4] = [
            "hosm.gains[0]",
            "hosm.gains[1]",
            "hosm.gains[2]",
            "hosm.gains[3]",
        ];
        const SCALES: [&str; 4] = [
            "hosm.time_scales[0]",
            "hosm.time_scales[1]",
            "hosm.time_scales[2]",
            "hosm.time_scales[3]",
        ];
        for i in 0..4 {
            positive(GAINS[i], self.hosm.gains[i])?;
            positive(SCALES[i], self.hosm.time_scales[i])?;
        }
        const NESTED: [&str; 3] = [
            "hosm.nested_coefficients[0]",
            "hosm.nested_coefficients[1]",
            "hosm.nested_coefficients[2]",
        ];
        const QC: [&str; 3] = [
            "hosm.quasi_continuous_coefficients[0]",
            "hosm.quasi_continuous_coefficients[1]",
            "hosm.quasi_continuous_coefficients[2]",
        ];
        for i in 0..3 {
            positive(NESTED[i], self.hosm.nested_coefficients[i])?;
            positive(QC[i], self.hosm.quasi_continuous_coefficients[i])?;
        }
        positive("hosm.yaw_coefficient", self.hosm.yaw_coefficient)?;
        if let DerivativeSource::Differentiator(d) = &self.derivative_source {
            const LIP: [&str; 4] = [
                "derivative_source.lipschitz[0]",
                "derivative_source.lipschitz[1]",
                "derivative_source.lipschitz[2]",
                "derivative_source.lipschitz[3]",
            ];
            for (name, &value) in LIP.iter().zip(&d.lipschitz) {
                positive(name, value)?;
            }
            order(
                "derivative_source.position_order",
                d.position_order,
                3,
                "an integer in 3..=5",
            )?;
            order(
                "derivative_source.yaw_order",
                d.yaw_order,
                1,
                "an integer in 1..=5",
            )?;
            // v is x⁗ and ψ̈ of the model: the known input of orders 3 and 1 only.
            if d.model_input {
                if d.position_order != 3 {
                    return Err(ConfigError::InvalidOrder {
                        field: "derivative_source.position_order",
                        value: d.position_order,
                        expected: "3 with model_input (v is x⁗)",
                    });
                }
                if d.yaw_order != 1 {
                    return Err(ConfigError::InvalidOrder {
                        field: "derivative_source.yaw_order",
                        value: d.yaw_order,
                        expected: "1 with model_input (v_ψ is ψ̈)",
                    });
                }
            }
        }
        if let DerivativeSource::Estimator(e) = &self.derivative_source {
            e.validate(self.sample_time)?;
        }
        if let Some(a) = &self.allocation {
            positive("allocation.arm_length", a.arm_length)?;
            positive(
                "allocation.yaw_moment_coefficient",
                a.yaw_moment_coefficient,
            )?;
            if !(a.min_rotor_thrust.is_finite() && a.min_rotor_thrust >= 0.0) {
                return Err(invalid(
                    "allocation.min_rotor_thrust",
                    a.min_rotor_thrust,
                    "a finite value >= 0",
                ));
            }
            if !(a.max_rotor_thrust.is_finite() && a.max_rotor_thrust > a.min_rotor_thrust) {
                return Err(invalid(
                    "allocation.max_rotor_thrust",
                    a.max_rotor_thrust,
                    "a finite value > allocation.min_rotor_thrust",
                ));
            }
        }
        if let Some(lag) = &self.motor_lag {
            lag.validate()?;
        }
        if let Some([low, high]) = self.thrust_range {
            non_negative("thrust_range[0]", low)?;
            if !(high.is_finite() && high > low) {
                return Err(invalid(
                    "thrust_range[1]",
                    high,
                    "a finite value > thrust_range[0]",
                ));
            }
        }
        if let Some(b) = &self.reference_bounds {
            positive("reference_bounds.snap", b.snap)?;
            if let Some([low, high]) = b.rotor_thrust {
                non_negative("reference_bounds.rotor_thrust[0]", low)?;
                if !(high.is_finite() && high > low) {
                    return Err(invalid(
                        "reference_bounds.rotor_thrust[1]",
                        high,
                        "a finite value > reference_bounds.rotor_thrust[0]",
                    ));
                }
            }
            const ARM: [&str; 3] = [
                "reference_bounds.torque_arm[0]",
                "reference_bounds.torque_arm[1]",
                "reference_bounds.torque_arm[2]",
            ];
            const RESERVE: [&str; 3] = [
                "reference_bounds.torque_reserve[0]",
                "reference_bounds.torque_reserve[1]",
                "reference_bounds.torque_reserve[2]",
            ];
            for i in 0..3 {
                positive(ARM[i], b.torque_arm[i])?;
                non_negative(RESERVE[i], b.torque_reserve[i])?;
            }
            non_negative("reference_bounds.lag_delay", b.lag_delay)?;
        }
        positive("guards.min_thrust", self.guards.min_thrust)?;
        positive("guards.max_position_error", self.guards.max_position_error)?;
        positive("guards.max_velocity_error", self.guards.max_velocity_error)?;
        positive("guards.max_body_rate", self.guards.max_body_rate)?;
        let t = self.guards.max_tilt;
        if !(t > 0.0 && t < core::f64::consts::FRAC_PI_2) {
            return Err(invalid("guards.max_tilt", t, "an angle in (0, π/2) rad"));
        }
        Ok(())
    }
}

fn invalid(field: &'static str, value: f64, expected: &'static str) -> ConfigError {
    ConfigError::InvalidValue {
        field,
        value,
        expected,
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "a finite value > 0"))
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, value, "a finite value >= 0"))
    }
}

fn order(
    field: &'static str,
    value: usize,
    min: usize,
    expected: &'static str,
) -> Result<(), ConfigError> {
    if (min..=MAX_ORDER).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::InvalidOrder {
            field,
            value,
            expected,
        })
    }
}

/// A configuration field outside its admissible set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConfigError {
    InvalidValue {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    InvalidOrder {
        field: &'static str,
        value: usize,
        expected: &'static str,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::InvalidValue {
                field,
                value,
                expected,
            } => {
                write!(
                    f,
                    "invalid controller configuration: {field} = {value}, expected {expected}"
                )
            }
            ConfigError::InvalidOrder {
                field,
                value,
                expected,
            } => {
                write!(
                    f,
                    "invalid controller configuration: {field} = {value}, expected {expected}"
                )
            }
        }
    }
}

impl core::error::Error for ConfigError {}

#[cfg(test)]
mod tests {
    use super::*;
    use std::format;
    use std::string::ToString;

    #[test]
    fn paper_configs_are_valid() {
        for lin in [Linearization::Feedback, Linearization::Feedforward] {
            let mut c = ControllerConfig::paper(lin);
            assert_eq!(c.validate(), Ok(()));
            c.derivative_source = DerivativeSource::Differentiator(DifferentiatorConfig::PAPER);
            // Zero drag is the paper's model and allowed, as is any finite drag >= 0.
            c.nominal_drag = Some(RotorDrag {
                horizontal: 0.0,
                vertical: 0.7,
            });
            c.allocation = Some(AllocationConfig {
                arm_length: 8.84e-2,
                yaw_moment_coefficient: 0.016,
                min_rotor_thrust: 0.0,
                max_rotor_thrust: 3.0,
            });
            assert_eq!(c.validate(), Ok(()));
        }
    }

    fn rejected(edit: impl FnOnce(&mut ControllerConfig)) -> ConfigError {
        let mut c = ControllerConfig::paper(Linearization::Feedback);
        c.derivative_source = DerivativeSource::Differentiator(DifferentiatorConfig::PAPER);
        c.allocation = Some(AllocationConfig {
            arm_length: 0.1,
            yaw_moment_coefficient: 0.01,
            min_rotor_thrust: 0.0,
            max_rotor_thrust: 3.0,
        });
        edit(&mut c);
        c.validate().expect_err("configuration should be rejected")
    }

    #[test]
    fn each_invalid_field_is_named_with_value_and_expectation() {
        // The full texts of a few, one per kind of check.
        let texts: [(Edit, &str); 4] = [
            (
                |c| c.sample_time = 0.0,
                "sample_time = 0, expected a finite value > 0",
            ),
            (
                |c| differentiator(c).position_order = 2,
                "derivative_source.position_order = 2, expected an integer in 3..=5",
            ),
            (
                |c| allocation(c).max_rotor_thrust = 0.0,
                "allocation.max_rotor_thrust = 0, expected a finite value > allocation.min_rotor_thrust",
            ),
            (
                |c| c.nominal_drag = drag(-0.1, 0.2),
                "nominal_drag.horizontal = -0.1, expected a finite value >= 0",
            ),
        ];
        for (edit, text) in texts {
            assert_eq!(
                rejected(edit).to_string(),
                format!("invalid controller configuration: {text}")
            );
        }
        let e = rejected(|c| c.nominal.mass = -0.5);
        assert_eq!(e, invalid("nominal.mass", -0.5, "a finite value > 0"));
        // The field each check names.
        let fields: [(Edit, &str); 21] = [
            (|c| c.sample_time = f64::NAN, "sample_time"),
            (|c| c.nominal.gravity = 0.0, "nominal.gravity"),
            (|c| c.nominal.inertia[2] = 0.0, "nominal.inertia[2]"),
            (|c| c.hosm.gains[3] = -1.0, "hosm.gains[3]"),
            (|c| c.hosm.time_scales[1] = 0.0, "hosm.time_scales[1]"),
            (
                |c| c.hosm.nested_coefficients[0] = 0.0,
                "hosm.nested_coefficients[0]",
            ),
            (
                |c| c.hosm.yaw_coefficient = f64::INFINITY,
                "hosm.yaw_coefficient",
            ),
            (
                |c| differentiator(c).position_order = 6,
                "derivative_source.position_order",
            ),
            (
                |c| differentiator(c).yaw_order = 6,
                "derivative_source.yaw_order",
            ),
            // The known input v is x⁗ and ψ̈: model_input only with orders 3 and 1.
            (
                |c| {
                    let d = differentiator(c);
                    d.model_input = true;
                    d.position_order = 4;
                },
                "derivative_source.position_order",
            ),
            (
                |c| {
                    let d = differentiator(c);
                    d.model_input = true;
                    d.yaw_order = 2;
                },
                "derivative_source.yaw_order",
            ),
            // The observer corrects the model-based s̈ only, and needs ω > 0.
            (
                |c| c.disturbance_bandwidth = Some(30.0),
                "disturbance_bandwidth",
            ),
            (
                |c| {
                    c.derivative_source = DerivativeSource::Model;
                    c.disturbance_bandwidth = Some(f64::NAN);
                },
                "disturbance_bandwidth",
            ),
            (
                |c| differentiator(c).lipschitz[3] = 0.0,
                "derivative_source.lipschitz[3]",
            ),
            (
                |c| allocation(c).min_rotor_thrust = -1.0,
                "allocation.min_rotor_thrust",
            ),
            (|c| allocation(c).arm_length = 0.0, "allocation.arm_length"),
            (
                |c| c.nominal_drag = drag(0.1, f64::NAN),
                "nominal_drag.vertical",
            ),
            (|c| c.guards.max_tilt = 1.6, "guards.max_tilt"),
            (|c| c.guards.min_thrust = 0.0, "guards.min_thrust"),
            (
                |c| differentiator(c).position_order = 2,
                "derivative_source.position_order",
            ),
            (
                |c| c.nominal_drag = drag(-0.1, 0.2),
                "nominal_drag.horizontal",
            ),
        ];
        for (edit, field) in fields {
            let e = rejected(edit);
            let named = match e {
                ConfigError::InvalidValue { field, .. }
                | ConfigError::InvalidOrder { field, .. } => field,
            };
            assert_eq!(named, field, "{e}");
        }
    }

    /// An edit of [`rejected`]'s configuration.
    type Edit = fn(&mut ControllerConfig);

    /// The differentiators of [`rejected`]'s configuration.
    fn differentiator(c: &mut ControllerConfig) -> &mut DifferentiatorConfig {
        match &mut c.derivative_source {
            DerivativeSource::Differentiator(d) => d,
            _ => unreachable!("rejected's configuration has differentiators"),
        }
    }

    /// The allocation of [`rejected`]'s configuration.
    fn allocation(c: &mut ControllerConfig) -> &mut AllocationConfig {
        c.allocation
            .as_mut()
            .expect("rejected's configuration has an allocation")
    }

    fn drag(horizontal: f64, vertical: f64) -> Option<RotorDrag> {
        Some(RotorDrag {
            horizontal,
            vertical,
        })
    }
}
