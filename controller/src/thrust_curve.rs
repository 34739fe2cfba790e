//! A rotor's thrust curve and its exact inverse within the speed limits (issue 20): the one place
//! that turns a rotor thrust into the rotor speed that gives it.
//!
//! `F(ω) = k₂ ω² + k₁ ω` (RotorPy: `k₂ = k_eta`, `k₁ = 0`; a linear term for identified
//! propellers). For `F ≥ 0` the speed is the non-negative root,
//! `ω = 2F / (k₁ + √(k₁² + 4 k₂ F))` (the form without cancellation), which for `k₁ = 0` is
//! `√(F / k₂)`, computed as such (RotorPy's own `sqrt(F / k_eta)`, bit for bit); a negative
//! thrust, which a rotor spinning one way cannot give, maps to `−√(|F| / k₂)` for `k₁ = 0`
//! (RotorPy's signed root) and to 0 otherwise, and the speed limits then clip it like any other.

/// `F(ω) = quadratic · ω² + linear · ω` \[N\], ω in rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustCurve {
    /// k₂ \[N/(rad/s)²\], > 0.
    pub quadratic: f64,
    /// k₁ \[N/(rad/s)\], ≥ 0.
    pub linear: f64,
}

/// A rotor speed command and whether the limits clipped it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedCommand {
    /// \[rad/s\], within the limits.
    pub speed: f64,
    /// Whether the speed that gives the thrust was outside them.
    pub saturated: bool,
}

impl ThrustCurve {
    /// The thrust at speed `speed`.
    pub fn thrust(&self, speed: f64) -> f64 {
        self.quadratic * speed * speed + self.linear * speed
    }

    /// The speed that gives `thrust` (module doc), unclipped.
    pub fn speed(&self, thrust: f64) -> f64 {
        if self.linear == 0.0 {
            let s = thrust / self.quadratic;
            let root = libm::sqrt(libm::fabs(s));
            if s < 0.0 {
                -root
            } else {
                root
            }
        } else if thrust > 0.0 {
            let k1 = self.linear;
            2.0 * thrust / (k1 + libm::sqrt(k1 * k1 + 4.0 * self.quadratic * thrust))
        } else {
            0.0
        }
    }

    /// [`ThrustCurve::speed`] clipped to `[low, high]` rad/s, with whether it was clipped.
    pub fn speed_within(&self, thrust: f64, [low, high]: [f64; 2]) -> SpeedCommand {
        let wanted = self.speed(thrust);
        let speed = wanted.clamp(low, high);
        SpeedCommand {
            speed,
            saturated: speed != wanted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_is_exact_on_both_curves() {
        let rotorpy = ThrustCurve {
            quadratic: 2.3e-8,
            linear: 0.0,
        };
        let identified = ThrustCurve {
            quadratic: 1.8e-8,
            linear: 3.5e-6,
        };
        for curve in [rotorpy, identified] {
            for speed in [0.0, 1.0, 250.0, 1789.5, 2500.0] {
                let back = curve.speed(curve.thrust(speed));
                approx::assert_relative_eq!(back, speed, epsilon = 1e-12, max_relative = 1e-14);
            }
        }
        // RotorPy's own expression for k₁ = 0, including its signed root.
        for thrust in [0.0736, 0.14375, -0.01] {
            let s: f64 = thrust / 2.3e-8;
            assert_eq!(rotorpy.speed(thrust), s.signum() * s.abs().sqrt());
        }
        assert_eq!(identified.speed(-0.01), 0.0);
    }

    #[test]
    fn limits_clip_and_report() {
        let curve = ThrustCurve {
            quadratic: 2.3e-8,
            linear: 0.0,
        };
        let limits = [0.0, 2500.0];
        let inside = curve.speed_within(0.0736, limits);
        assert!(!inside.saturated && inside.speed > 1788.0 && inside.speed < 1790.0);
        assert_eq!(
            curve.speed_within(0.2, limits),
            SpeedCommand {
                speed: 2500.0,
                saturated: true
            }
        );
        assert_eq!(
            curve.speed_within(-0.01, limits),
            SpeedCommand {
                speed: 0.0,
                saturated: true
            }
        );
    }
}
