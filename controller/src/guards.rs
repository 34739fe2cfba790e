//! Domain checks: the flat maps are valid only for positive thrust and |φ|, |θ| < 90° (Section
//! III), and contain no guards themselves. Every check here turns a would-be NaN command into a
//! typed [`ControlError`]; so does a measured state beyond the bounds of [`GuardConfig`] (a
//! position or velocity absurdly far from the reference's, a body rate no vehicle reaches),
//! which the sliding laws would otherwise answer with a finite, saturated command. The checks run in the controller's scalar [`Real`]; an error reports
//! its values as `f64` (exactly) and its limits as configured.
use core::fmt;

use crate::config::{GuardConfig, Params};
use crate::feasibility::ReferenceExcess;
use crate::real::Real;
use quadflat::maps::layout::{chi, drag, jet};

/// What a domain error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subject {
    /// The reference jet (its thrust `m|α*|` and the attitude it implies, Eq. 4–5).
    Reference,
    /// The measured state χ.
    State,
    /// The dynamic extension ξ (the thrust command u1 = ξ).
    Extension,
}

/// A measured quantity beyond its bound ([`GuardConfig`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measured {
    /// |x − x*|, |y − y*|, |z − z*| \[m\] (`guards.max_position_error`).
    PositionError,
    /// |ẋ − ẋ*|, … \[m/s\] (`guards.max_velocity_error`).
    VelocityError,
    /// |p|, |q|, |r| \[rad/s\] (`guards.max_body_rate`).
    BodyRate,
}

/// Which Euler angle left the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tilt {
    Roll,
    Pitch,
}

/// Why a controller call produced no command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlError {
    /// [`crate::Controller::step`] before a successful [`crate::Controller::reset`].
    NotReset,
    /// [`crate::Controller::accelerometer`] on a controller whose derivative source is not an
    /// estimator with an accelerometer.
    NoAccelerometer,
    /// A non-finite input (`"t"`, `"state"`, `"reference"`) or result (`"command"`,
    /// `"initial estimate"`, `"flat state"`, `"sliding variable"`, `"accelerometer"`,
    /// `"estimate"` (the estimator's p̂, v̂, d̂, r̂); with a drag model also
    /// `"reference thrust"`, undefined at α* = 0 or beyond overflow).
    NonFinite { what: &'static str },
    /// Thrust at or below `guards.min_thrust` \[N\].
    ThrustNotPositive {
        subject: Subject,
        thrust: f64,
        min: f64,
    },
    /// |φ| or |θ| at or beyond `guards.max_tilt` \[rad\].
    TiltOutOfDomain {
        subject: Subject,
        tilt: Tilt,
        angle: f64,
        limit: f64,
    },
    /// The reference is beyond the design's bounds ([`crate::feasibility`]; from
    /// [`crate::Controller::check_reference`] only: a step reports it instead).
    ReferenceBeyondBounds(ReferenceExcess),
    /// A measured quantity beyond its bound (its largest component, signed).
    MeasurementOutOfRange {
        quantity: Measured,
        value: f64,
        limit: f64,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::NotReset => write!(f, "controller stepped before reset"),
            ControlError::NoAccelerometer => write!(
                f,
                "accelerometer sample given to a controller without an estimator with an \
                 accelerometer (controller.estimator.accelerometer_noise_density)"
            ),
            ControlError::NonFinite { what } => write!(f, "non-finite {what}"),
            ControlError::ThrustNotPositive {
                subject,
                thrust,
                min,
            } => {
                write!(
                    f,
                    "{subject:?} thrust {thrust} N is not above the minimum {min} N"
                )
            }
            ControlError::TiltOutOfDomain {
                subject,
                tilt,
                angle,
                limit,
            } => write!(
                f,
                "{subject:?} {tilt:?} angle {:.3}° is outside ±{:.3}°",
                angle.to_degrees(),
                limit.to_degrees()
            ),
            ControlError::ReferenceBeyondBounds(excess) => write!(f, "{excess}"),
            ControlError::MeasurementOutOfRange {
                quantity,
                value,
                limit,
            } => {
                let (what, unit, key) = match quantity {
                    Measured::PositionError => ("position error", "m", "guards.max_position_error"),
                    Measured::VelocityError => {
                        ("velocity error", "m/s", "guards.max_velocity_error")
                    }
                    Measured::BodyRate => ("body rate", "rad/s", "guards.max_body_rate"),
                };
                write!(
                    f,
                    "measured {what} {value:e} {unit} is beyond ±{limit} {unit} ({key}): not a \
                     state to command from"
                )
            }
        }
    }
}

impl core::error::Error for ControlError {}

/// `NonFinite { what }` unless every value is finite.
pub fn finite<R: Real>(what: &'static str, values: &[R]) -> Result<(), ControlError> {
    // A fold without short-circuit: on fixed-size inputs it compiles to a few vector compares.
    if values.iter().fold(true, |ok, v| ok & v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::NonFinite { what })
    }
}

/// The domain checks with their constants precomputed in `R` (the limits, `tan φmax` and its
/// square, the nominal m and g; computed in `f64` and rounded once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guards<R = f64> {
    /// The limits as configured, for the errors.
    limits: GuardConfig,
    min_thrust: R,
    max_tilt: R,
    tan_max_tilt: R,
    tan_max_tilt_squared: R,
    max_position_error: R,
    max_velocity_error: R,
    max_body_rate: R,
    mass: R,
    gravity: R,
}

impl<R: Real> Guards<R> {
    pub fn new(limits: GuardConfig, nominal: &Params) -> Self {
        let tan_max_tilt = libm::tan(limits.max_tilt);
        Guards {
            limits,
            min_thrust: R::from_f64(limits.min_thrust),
            max_tilt: R::from_f64(limits.max_tilt),
            tan_max_tilt: R::from_f64(tan_max_tilt),
            tan_max_tilt_squared: R::from_f64(tan_max_tilt * tan_max_tilt),
            max_position_error: R::from_f64(limits.max_position_error),
            max_velocity_error: R::from_f64(limits.max_velocity_error),
            max_body_rate: R::from_f64(limits.max_body_rate),
            mass: R::from_f64(nominal.mass),
            gravity: R::from_f64(nominal.gravity),
        }
    }

    fn thrust_above(&self, subject: Subject, thrust: R) -> Result<(), ControlError> {
        if thrust > self.min_thrust {
            Ok(())
        } else {
            Err(ControlError::ThrustNotPositive {
                subject,
                thrust: thrust.to_f64(),
                min: self.limits.min_thrust,
            })
        }
    }

    fn tilt_error(&self, subject: Subject, tilt: Tilt, angle: R) -> ControlError {
        ControlError::TiltOutOfDomain {
            subject,
            tilt,
            angle: angle.to_f64(),
            limit: self.limits.max_tilt,
        }
    }

    /// The measured state χ against the reference jet (position and velocity errors, body
    /// rates within their bounds; attitude: roll φ, pitch θ within the domain) and the
    /// extension's thrust ξ.
    pub fn state(&self, chi: &[R; 12], reference: &[R; 18], xi: R) -> Result<(), ControlError> {
        let position = [chi::X, chi::Y, chi::Z].map(|i| chi[i]);
        let velocity = [chi::X_D1, chi::Y_D1, chi::Z_D1].map(|i| chi[i]);
        let rates = [chi::P, chi::Q, chi::R].map(|i| chi[i]);
        let wanted = [jet::X, jet::Y, jet::Z].map(|i| reference[i]);
        let wanted_velocity = [jet::X_D1, jet::Y_D1, jet::Z_D1].map(|i| reference[i]);
        for (quantity, values, limit) in [
            (
                Measured::PositionError,
                core::array::from_fn(|k| position[k] - wanted[k]),
                self.max_position_error,
            ),
            (
                Measured::VelocityError,
                core::array::from_fn(|k| velocity[k] - wanted_velocity[k]),
                self.max_velocity_error,
            ),
            (Measured::BodyRate, rates, self.max_body_rate),
        ] {
            self.within(quantity, values, limit)?;
        }
        for (tilt, angle) in [(Tilt::Roll, chi[chi::PHI]), (Tilt::Pitch, chi[chi::THETA])] {
            if angle.abs() >= self.max_tilt {
                return Err(self.tilt_error(Subject::State, tilt, angle));
            }
        }
        self.thrust_above(Subject::Extension, xi)
    }

    /// `|values[k]| ≤ limit` for every k (finite inputs: their differences may overflow to ±∞,
    /// which is beyond any limit).
    #[inline(always)]
    fn within(&self, quantity: Measured, values: [R; 3], limit: R) -> Result<(), ControlError> {
        // Accepted only when |v| ≤ limit holds (a NaN difference fails it too).
        match values
            .iter()
            .find(|v| v.abs().partial_cmp(&limit).is_none_or(|o| o.is_gt()))
        {
            None => Ok(()),
            Some(v) => Err(ControlError::MeasurementOutOfRange {
                quantity,
                value: v.to_f64(),
                limit: match quantity {
                    Measured::PositionError => self.limits.max_position_error,
                    Measured::VelocityError => self.limits.max_velocity_error,
                    Measured::BodyRate => self.limits.max_body_rate,
                },
            }),
        }
    }

    /// The reference's thrust `m|α*|` (Eq. 5) and attitude (Eq. 4), α* = [ẍ*, ÿ*, z̈* + g].
    /// With `h1 = sψ α1 − cψ α2` and `h2 = cψ α1 + sψ α2` (α in the heading frame), Eq. (4) reads
    /// `φ = atan2(h1, α3)`, `θ = atan2(h2, √(α3² + h1²))`, so
    /// `|φ| < φmax ⇔ α3 > 0 ∧ |h1| < tan(φmax) α3` and `|θ| < θmax ⇔ |h2| < tan(θmax) √(α3² + h1²)`:
    /// no arctangent on the accepting path.
    ///
    /// Since `h1² + h2² = α1² + α2²` whatever ψ, `α1² + α2² < tan²(φmax) α3²` with `α3 > 0` implies
    /// both conditions (`|h2| < tan(φmax) α3 ≤ tan(φmax) √(α3² + h1²)`): this cone test accepts
    /// without ψ's sine and cosine; only a reference tilted beyond φmax in total needs the split.
    pub fn reference(&self, jet: &[R; 18]) -> Result<(), ControlError> {
        let alpha = [
            jet[jet::X_D2],
            jet[jet::Y_D2],
            jet[jet::Z_D2] + self.gravity,
        ];
        self.reference_thrust_axis(jet, alpha, |norm| Ok(self.mass * norm))
    }

    /// [`Guards::reference`] for the model with linear rotor drag `drag` = [d_xy, d_z] (the
    /// `drag` input of quadflat's `drag_*` maps): α* = [ẍ*, ÿ*, z̈* + g] + d_xy q̇* and the
    /// thrust m (|α*| + (d_z − d_xy) α*·q̇*/|α*|).
    #[inline]
    pub fn reference_with_drag(
        &self,
        jet: &[R; 18],
        drag: &[R; drag::LEN],
    ) -> Result<(), ControlError> {
        let velocity = [jet[jet::X_D1], jet[jet::Y_D1], jet[jet::Z_D1]];
        let d_xy = drag[drag::D_XY];
        let alpha = [
            jet[jet::X_D2] + d_xy * velocity[0],
            jet[jet::Y_D2] + d_xy * velocity[1],
            jet[jet::Z_D2] + self.gravity + d_xy * velocity[2],
        ];
        let along = alpha[0] * velocity[0] + alpha[1] * velocity[1] + alpha[2] * velocity[2];
        let extra = drag[drag::D_Z] - d_xy;
        self.reference_thrust_axis(jet, alpha, |norm| {
            // 0/0 at α* = 0 (no thrust direction) or ∞/∞ past overflow: no thrust to report.
            let thrust = self.mass * (norm + extra * along / norm);
            if thrust.is_nan() {
                Err(ControlError::NonFinite {
                    what: "reference thrust",
                })
            } else {
                Ok(thrust)
            }
        })
    }

    /// The checks of [`Guards::reference`] on the thrust axis α (any model) with the thrust
    /// `thrust(|α|)` (an error if the model has none there).
    #[inline(always)]
    fn reference_thrust_axis(
        &self,
        jet: &[R; 18],
        alpha: [R; 3],
        thrust: impl Fn(R) -> Result<R, ControlError>,
    ) -> Result<(), ControlError> {
        let horizontal = alpha[0] * alpha[0] + alpha[1] * alpha[1];
        let vertical_squared = alpha[2] * alpha[2];
        let norm = (horizontal + vertical_squared).sqrt();
        self.thrust_above(Subject::Reference, thrust(norm)?)?;
        if alpha[2] > R::ZERO && horizontal < self.tan_max_tilt_squared * vertical_squared {
            return Ok(());
        }
        // Beyond |α| ≈ 1e154 the squares overflow (and the cone test above fails); the angles do
        // not depend on |α|, so decide them on α scaled to at most 1 in magnitude.
        let alpha = if norm.is_finite() {
            alpha
        } else {
            let largest = alpha.iter().fold(R::ZERO, |m: R, a| m.max(a.abs()));
            alpha.map(|a| a / largest)
        };
        let (s, c) = jet[jet::PSI].sincos();
        let h1 = s * alpha[0] - c * alpha[1];
        let h2 = c * alpha[0] + s * alpha[1];
        if !(alpha[2] > R::ZERO && h1.abs() < self.tan_max_tilt * alpha[2]) {
            return Err(self.tilt_error(Subject::Reference, Tilt::Roll, h1.atan2(alpha[2])));
        }
        let vertical = (alpha[2] * alpha[2] + h1 * h1).sqrt();
        if h2.abs() >= self.tan_max_tilt * vertical {
            return Err(self.tilt_error(Subject::Reference, Tilt::Pitch, h2.atan2(vertical)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RotorDrag;
    use quadflat::maps::flat_to_state;

    /// The cone shortcut of [`Guards::reference`] never changes its verdict: over headings, tilt
    /// directions and magnitudes up to and beyond the limit, the reference is accepted exactly
    /// when the attitude of the generated flat map (Eq. 3–4, an independent evaluation with
    /// arctangents) has |φ|, |θ| below the limit. Cases within 1e-9 rad of the limit are
    /// skipped: there rounding may decide either way.
    #[test]
    fn reference_tilt_verdict_matches_the_flat_map_attitude() {
        let config = GuardConfig::DEFAULT;
        let guards = Guards::new(config, &Params::PAPER);
        let params = Params::PAPER.to_array();
        let g = Params::PAPER.gravity;
        let mut checked = [0usize; 2];
        for psi in [-7.0, -3.0, 0.0, 0.3, 2.0, 5.0, 40.0] {
            for direction in 0..16 {
                let delta = f64::from(direction) * core::f64::consts::TAU / 16.0 + 0.1;
                for tilt_deg in [
                    0.0, 10.0, 45.0, 80.0, 84.0, 84.9, 85.1, 86.0, 89.0, 95.0, 120.0, 179.0,
                ] {
                    let tilt = f64::to_radians(tilt_deg);
                    let a = 2.0 * g;
                    let alpha = [
                        a * tilt.sin() * delta.cos(),
                        a * tilt.sin() * delta.sin(),
                        a * tilt.cos(),
                    ];
                    let mut jet = [0.0; jet::LEN];
                    jet[jet::X_D2] = alpha[0];
                    jet[jet::Y_D2] = alpha[1];
                    jet[jet::Z_D2] = alpha[2] - g;
                    jet[jet::PSI] = psi;
                    let chi = flat_to_state(&jet, &params).chi;
                    let (phi, theta) = (chi[chi::PHI], chi[chi::THETA]);
                    let margin = [phi, theta]
                        .map(|angle| (angle.abs() - config.max_tilt).abs())
                        .into_iter()
                        .fold(f64::INFINITY, f64::min);
                    if margin < 1e-9 {
                        continue;
                    }
                    let inside = phi.abs() < config.max_tilt && theta.abs() < config.max_tilt;
                    let verdict = guards.reference(&jet);
                    assert_eq!(
                        verdict.is_ok(),
                        inside,
                        "ψ {psi}, δ {delta}, tilt {tilt_deg}°: φ {phi}, θ {theta}, {verdict:?}"
                    );
                    checked[usize::from(inside)] += 1;
                }
            }
        }
        assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
    }

    /// A finite but huge reference acceleration (its squares overflow) gets the verdict and the
    /// angle of its direction: 88° of pitch is rejected as 88°, 10° accepted, at |α| = 1e200 as
    /// at |α| = 20 (found by the property test: the unscaled test compared ∞ with ∞).
    #[test]
    fn huge_reference_accelerations_are_judged_by_their_direction() {
        let guards = Guards::new(GuardConfig::DEFAULT, &Params::PAPER);
        let g = Params::PAPER.gravity;
        for size in [20.0, 1e200, f64::MAX] {
            for (degrees, inside) in [(10.0_f64, true), (88.0, false)] {
                let tilt = degrees.to_radians();
                let mut jet = [0.0; jet::LEN];
                jet[jet::X_D2] = size * tilt.sin();
                jet[jet::Z_D2] = size * tilt.cos() - g;
                match guards.reference(&jet) {
                    Ok(()) => assert!(inside, "{size:e}: {degrees}° accepted"),
                    Err(ControlError::TiltOutOfDomain {
                        tilt: Tilt::Pitch,
                        angle,
                        ..
                    }) => {
                        assert!(!inside, "{size:e}: {degrees}° rejected");
                        approx::assert_abs_diff_eq!(angle.to_degrees(), degrees, epsilon = 1e-9);
                    }
                    Err(other) => panic!("{size:e}, {degrees}°: {other}"),
                }
            }
        }
    }

    /// With a drag model the reference's thrust is the drag map's: descending at 5 m/s with
    /// d_z = 2 1/s at zero acceleration, the drag alone (10 m/s²) exceeds g, so
    /// u1 = m (g − 2 · 5) < 0: refused, with the drag map's u1, where model (1) (u1 = m g) accepts.
    /// The same state at rest is accepted by both; α* = 0 has no thrust to report.
    #[test]
    fn the_drag_models_reference_thrust_is_the_drag_maps() {
        use quadflat::maps::drag_flat_to_input;
        let params = Params::PAPER;
        let guards = Guards::new(GuardConfig::DEFAULT, &params);
        let drag = RotorDrag {
            horizontal: 0.0,
            vertical: 2.0,
        };
        let drag = drag.to_array();
        let mut jet = [0.0; 18];
        jet[jet::Z_D1] = -5.0;
        assert_eq!(guards.reference(&jet), Ok(()));
        let u1 = drag_flat_to_input(&jet, &params.to_array(), &drag).u1;
        assert_eq!(
            guards.reference_with_drag(&jet, &drag),
            Err(ControlError::ThrustNotPositive {
                subject: Subject::Reference,
                thrust: u1,
                min: GuardConfig::DEFAULT.min_thrust,
            })
        );
        assert!(u1 < 0.0);
        jet[jet::Z_D1] = 0.0;
        assert_eq!(guards.reference_with_drag(&jet, &drag), Ok(()));
        jet[jet::Z_D2] = -params.gravity;
        assert_eq!(
            guards.reference_with_drag(&jet, &drag),
            Err(ControlError::NonFinite {
                what: "reference thrust"
            })
        );
    }
}
