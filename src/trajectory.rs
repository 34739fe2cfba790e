//! Flat-output trajectories with analytic derivatives: the reference of Section V.

use crate::maps::layout::jet;

/// The helix of Section V: x* = cx + R cos(ω τ), y* = cy + R sin(ω τ), z* = z0 + νz τ,
/// ψ* = ψ0 + ψ̇ τ, with τ = t − start_time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Helix {
    /// Start time of the helix \[s\] (paper: 5).
    pub start_time: f64,
    /// Centre of the gyration circle in the horizontal plane \[m\] (paper: the origin).
    pub center: [f64; 2],
    /// Radius R \[m\] (paper: 5).
    pub radius: f64,
    /// Angular velocity ω [rad/s] (paper: 0.4π).
    pub angular_rate: f64,
    /// Ascensional velocity νz [m/s] (paper: 0.2).
    pub climb_rate: f64,
    /// Altitude at the helix start \[m\] (paper: z̄ = 4).
    pub altitude: f64,
    /// Yaw at the helix start \[rad\] (paper: ψ̄ = π/2).
    pub yaw: f64,
    /// Yaw rate [rad/s] (paper: ω, "so that the quadrotor faces the helix rotation axis").
    pub yaw_rate: f64,
}

impl Helix {
    /// The helix of Section V: R = 5 m, ω = 0.4π rad/s, νz = 0.2 m/s, from t = 5 s at
    /// z̄ = 4 m, ψ̄ = π/2, centred on the origin, yaw rate ω.
    pub const PAPER: Helix = Helix {
        start_time: 5.0,
        center: [0.0, 0.0],
        radius: 5.0,
        angular_rate: 0.4 * core::f64::consts::PI,
        climb_rate: 0.2,
        altitude: 4.0,
        yaw: core::f64::consts::FRAC_PI_2,
        yaw_rate: 0.4 * core::f64::consts::PI,
    };

    /// The jet of the helix at time `t` (the helix formula is used for any `t`, also before
    /// its start), in the layout [`jet`].
    pub fn jet(&self, t: f64) -> [f64; jet::LEN] {
        let tau = t - self.start_time;
        let (r, w) = (self.radius, self.angular_rate);
        // libm's sincos: one argument reduction (≈ 90 instructions against glibc's ≈ 125).
        let (s, c) = libm::sincos(w * tau);
        let (w2, w3, w4) = (w * w, w * w * w, w * w * w * w);
        let x = [
            self.center[0] + r * c,
            -r * w * s,
            -r * w2 * c,
            r * w3 * s,
            r * w4 * c,
        ];
        let y = [
            self.center[1] + r * s,
            r * w * c,
            -r * w2 * s,
            -r * w3 * c,
            r * w4 * s,
        ];
        let mut out = [0.0; jet::LEN];
        out[jet::X..=jet::X_D4].copy_from_slice(&x);
        out[jet::Y..=jet::Y_D4].copy_from_slice(&y);
        out[jet::Z] = self.altitude + self.climb_rate * tau;
        out[jet::Z_D1] = self.climb_rate;
        out[jet::PSI] = self.yaw + self.yaw_rate * tau;
        out[jet::PSI_D1] = self.yaw_rate;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent check of the analytic derivatives: each entry of the jet against a central
    /// difference of the entry below it (h = 1e-5, truncation ~h² ω³ R ≈ 1e-8, rounding
    /// ~ε |x| / h ≈ 1e-10).
    #[test]
    fn each_derivative_is_the_rate_of_the_one_below() {
        let helix = Helix {
            center: [1.0, -2.0],
            ..Helix::PAPER
        };
        let h = 1e-5;
        for t in [0.0, 3.3, 5.0, 11.7] {
            let (before, now, after) = (helix.jet(t - h), helix.jet(t), helix.jet(t + h));
            for c in 0..4 {
                for k in 1..jet::CHAIN_LEN[c] {
                    let i = jet::CHAIN_START[c] + k;
                    let rate = (after[i - 1] - before[i - 1]) / (2.0 * h);
                    approx::assert_abs_diff_eq!(
                        now[i],
                        rate,
                        epsilon = 1e-6 * (1.0 + now[i].abs())
                    );
                }
            }
        }
        let start = Helix::PAPER.jet(5.0);
        assert_eq!(
            [start[jet::X], start[jet::Y], start[jet::Z], start[jet::PSI]],
            [5.0, 0.0, 4.0, core::f64::consts::FRAC_PI_2]
        );
    }
}
