//! Actuator allocation: (u1, u2) ↔ rotor thrusts F1..F4 with per-rotor limits.
//!
//! Input definition of Section II-A: `u1 = F1 + F2 + F3 + F4`,
//! `u2 = [L(F2 − F4), L(F3 − F1), M1 + M3 − M2 − M4]` with `Mi = k Fi`. Its inverse, with
//! `a = F1 + F3 = (u1 + u23/k)/2` and `b = F2 + F4 = (u1 − u23/k)/2`:
//! `F1 = (a − u22/L)/2`, `F3 = (a + u22/L)/2`, `F2 = (b + u21/L)/2`, `F4 = (b − u21/L)/2`.
//!
//! Priority rule when a rotor limit `[Fmin, Fmax]` would be violated:
//! 1. thrust: u1 is clipped to `[4 Fmin, 4 Fmax]`;
//! 2. roll/pitch: with zero yaw moment, the pair differences `F2 − F4 = u21/L` and
//!    `F3 − F1 = u22/L` are scaled down *together* (the roll/pitch torque keeps its direction)
//!    until both pairs fit around their mean u1/4;
//! 3. yaw: the remaining range of `a − b = u23/k` that keeps every rotor within limits (it always
//!    contains 0) clips u23.
//!
//! The applied (u1, u2) is recomputed from the clipped thrusts.
//!
//! The allocation runs in the controller's scalar [`Real`], with the configuration's numbers
//! rounded to it once ([`Allocator::new`]).
use crate::config::AllocationConfig;
use crate::real::Real;

/// Rotor thrusts and the (u1, u2) they produce.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation<R = f64> {
    pub rotor_thrusts: [R; 4],
    pub u1: R,
    pub u2: [R; 3],
    /// Whether any clipping changed the request.
    pub saturated: bool,
}

/// The rotor layout and limits of an [`AllocationConfig`] in the scalar `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocator<R = f64> {
    arm_length: R,
    yaw_moment_coefficient: R,
    min_rotor_thrust: R,
    max_rotor_thrust: R,
}

impl<R: Real> Allocator<R> {
    pub fn new(config: &AllocationConfig) -> Self {
        Allocator {
            arm_length: R::from_f64(config.arm_length),
            yaw_moment_coefficient: R::from_f64(config.yaw_moment_coefficient),
            min_rotor_thrust: R::from_f64(config.min_rotor_thrust),
            max_rotor_thrust: R::from_f64(config.max_rotor_thrust),
        }
    }

    /// `(u1, u2)` produced by rotor thrusts `f` (the input definition above).
    pub fn inputs_from_thrusts(&self, f: &[R; 4]) -> (R, [R; 3]) {
        let l = self.arm_length;
        let k = self.yaw_moment_coefficient;
        (
            f[0] + f[1] + f[2] + f[3],
            [
                l * (f[1] - f[3]),
                l * (f[2] - f[0]),
                k * (f[0] + f[2] - f[1] - f[3]),
            ],
        )
    }

    /// Allocate `(u1, u2)` to the rotors with the priority rule of the module doc.
    pub fn allocate(&self, u1: R, u2: &[R; 3]) -> Allocation<R> {
        let (lo, hi) = (self.min_rotor_thrust, self.max_rotor_thrust);
        let [two, four, half, quarter] = [2.0, 4.0, 0.5, 0.25].map(R::from_f64);
        let thrust = u1.clamp(four * lo, four * hi);
        // Each pair (sum 2·mean, difference d) fits iff |d| ≤ room = 2·min(mean − lo, hi − mean).
        let room_rp = two * (quarter * thrust - lo).min(hi - quarter * thrust);
        let d_roll = u2[0] / self.arm_length; // F2 − F4
        let d_pitch = u2[1] / self.arm_length; // F3 − F1
        let largest = d_roll.abs().max(d_pitch.abs());
        let scale = if largest > room_rp {
            room_rp / largest
        } else {
            R::ONE
        };
        let (d_roll, d_pitch) = (d_roll * scale, d_pitch * scale);
        // Pair sums a = F1 + F3 = (thrust + e)/2 and b = F2 + F4 = (thrust − e)/2 must satisfy
        // 2lo + |d| ≤ sum ≤ 2hi − |d| for their own difference d.
        let e_request = u2[2] / self.yaw_moment_coefficient;
        let e_min = (two * (two * lo + d_pitch.abs()) - thrust)
            .max(thrust - two * (two * hi - d_roll.abs()));
        let e_max = (two * (two * hi - d_pitch.abs()) - thrust)
            .min(thrust - two * (two * lo + d_roll.abs()));
        let e = e_request.clamp(e_min.min(R::ZERO), e_max.max(R::ZERO));
        let a = half * (thrust + e);
        let b = half * (thrust - e);
        // The final clamp only absorbs rounding at the limits.
        let rotor_thrusts = [
            (half * (a - d_pitch)).clamp(lo, hi),
            (half * (b + d_roll)).clamp(lo, hi),
            (half * (a + d_pitch)).clamp(lo, hi),
            (half * (b - d_roll)).clamp(lo, hi),
        ];
        let (u1_applied, u2_applied) = self.inputs_from_thrusts(&rotor_thrusts);
        Allocation {
            rotor_thrusts,
            u1: u1_applied,
            u2: u2_applied,
            saturated: thrust != u1 || scale != R::ONE || e != e_request,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: AllocationConfig = AllocationConfig {
        arm_length: 8.84e-2,
        yaw_moment_coefficient: 0.016,
        min_rotor_thrust: 0.1,
        max_rotor_thrust: 3.0,
    };

    fn allocate(u1: f64, u2: &[f64; 3], config: &AllocationConfig) -> Allocation {
        Allocator::new(config).allocate(u1, u2)
    }

    fn inputs_from_thrusts(f: &[f64; 4], config: &AllocationConfig) -> (f64, [f64; 3]) {
        Allocator::new(config).inputs_from_thrusts(f)
    }

    fn close(a: f64, b: f64) -> bool {
        // Rounding of a handful of operations on O(1) N values.
        approx::abs_diff_eq!(a, b, epsilon = 1e-12)
    }

    #[test]
    fn feasible_request_round_trips_through_the_input_definition() {
        // Thrusts chosen first, so the request is feasible by construction.
        let f = [1.0, 1.5, 0.7, 2.2];
        let (u1, u2) = inputs_from_thrusts(&f, &CONFIG);
        let a = allocate(u1, &u2, &CONFIG);
        assert!(!a.saturated);
        for i in 0..4 {
            assert!(close(a.rotor_thrusts[i], f[i]), "{a:?}");
        }
        assert!(close(a.u1, u1) && (0..3).all(|i| close(a.u2[i], u2[i])));
        // The input definition itself: u21 = L(F2 − F4), u22 = L(F3 − F1), u23 = k(F1+F3−F2−F4).
        assert!(close(u2[0], 8.84e-2 * (1.5 - 2.2)) && close(u2[1], 8.84e-2 * (0.7 - 1.0)));
        assert!(close(u2[2], 0.016 * (1.0 + 0.7 - 1.5 - 2.2)));
    }

    #[test]
    fn yaw_is_sacrificed_before_roll_pitch_and_thrust() {
        // Hover thrust 4.9 N with a modest roll torque and a yaw request no rotor can give.
        let u2 = [0.02, -0.01, 0.5];
        let a = allocate(4.9, &u2, &CONFIG);
        assert!(a.saturated);
        assert!(
            close(a.u1, 4.9) && close(a.u2[0], u2[0]) && close(a.u2[1], u2[1]),
            "{a:?}"
        );
        assert!(a.u2[2] > 0.0 && a.u2[2] < u2[2], "{a:?}");
        // Maximal: one pair's rotor touches a limit.
        let touching = a
            .rotor_thrusts
            .iter()
            .any(|&f| close(f, 0.1) || close(f, 3.0));
        assert!(touching, "{a:?}");
    }

    #[test]
    fn roll_pitch_scaled_together_and_thrust_clipped() {
        let a = allocate(4.0, &[1.0, 0.5, 0.0], &CONFIG);
        assert!(a.saturated && close(a.u1, 4.0));
        // Direction kept: the applied ratio u21/u22 is the requested one.
        assert!(close(a.u2[0] / a.u2[1], 2.0), "{a:?}");
        assert!(a.u2[0] < 1.0);
        let a = allocate(20.0, &[0.0, 0.0, 0.0], &CONFIG);
        assert!(a.saturated && close(a.u1, 12.0) && a.rotor_thrusts == [3.0; 4]);
        let a = allocate(-1.0, &[0.0, 0.0, 0.1], &CONFIG);
        assert!(
            a.saturated && close(a.u1, 0.4) && a.rotor_thrusts == [0.1; 4],
            "{a:?}"
        );
    }

    #[test]
    fn every_rotor_stays_within_limits_on_a_grid_of_requests() {
        for &u1 in &[-1.0, 0.3, 2.0, 4.9, 8.0, 11.9, 15.0] {
            for &r in &[-2.0, -0.1, 0.0, 0.05, 1.0] {
                for &p in &[-1.0, 0.0, 0.2] {
                    for &y in &[-1.0, -0.01, 0.0, 0.03, 2.0] {
                        let a = allocate(u1, &[r, p, y], &CONFIG);
                        assert!(
                            a.rotor_thrusts.iter().all(|&f| (0.1..=3.0).contains(&f)),
                            "{a:?}"
                        );
                        let (u1b, u2b) = inputs_from_thrusts(&a.rotor_thrusts, &CONFIG);
                        assert!(u1b == a.u1 && u2b == a.u2);
                    }
                }
            }
        }
    }
}
