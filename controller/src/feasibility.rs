//! The reference against the design's bounds (issue 20): what the rule assumed of the reference
//! jet, checked at every sample.
//!
//! The design rule ([`crate::design`](mod@crate::design)) sizes the law for references within the vehicle's
//! authority: the differentiator's Lipschitz constant `L = 2A + snap_bound` must at least bound
//! the reference's own snap (beyond, the estimates lag: docs/VEHICLES.md), and the law's
//! amplitude assumes the reference's own thrust and torques
//! leave it the authority fraction it was given. With per-rotor thrusts `F ∈ [F_min, F_max]`
//! and the reference's inputs (u1*, u2*) of Eq. (5)–(6), the rotors' mean thrust is u1*/4 and
//! the margin each has on both sides `m = min(F_max − u1*/4, u1*/4 − F_min)`; a torque about
//! body axis i then has the authority `arm_i · m` (`arm_i = Σ_r |a_ri|`, the torque per unit of
//! margin: RotorPy's allocation rows, [`crate::design::VehicleAuthority`]). The reference is
//! within the bounds when
//!
//! ```text
//! |x*⁗|, |y*⁗|, |z*⁗| ≤ snap,   m > 0,   |u2*_i| + reserve_i ≤ arm_i · m   (i = x, y, z),
//! ```
//!
//! `reserve_i` being the torque the design keeps for the sliding term. The torque test is per
//! axis (necessary, not sufficient, when axes share rotors); `quadflat.rotorpy` checks the
//! rotors one by one through RotorPy's allocation before a flight.

use core::fmt;

/// What the design assumes of the reference (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceBounds {
    /// Largest |x*⁗|, |y*⁗|, |z*⁗| \[m/s⁴\] (the rule's `2A + snap_bound`, its differentiators' L).
    pub snap: f64,
    /// Per-rotor thrust range [F_min, F_max] \[N\], or None: no thrust and torque bounds.
    pub rotor_thrust: Option<[f64; 2]>,
    /// Torque per unit of per-rotor thrust margin about body x, y, z \[m\].
    pub torque_arm: [f64; 3],
    /// Torque kept free for the sliding term about body x, y, z \[N m\].
    pub torque_reserve: [f64; 3],
}

/// Which bound a reference sample exceeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// |x*⁗| (0), |y*⁗| (1), |z*⁗| (2) against `snap`.
    Snap(usize),
    /// u1*/4 outside the rotors' thrust range (no margin left).
    Thrust,
    /// |u2*_i| + reserve_i against `arm_i · m`, body axis i.
    Torque(usize),
}

/// A reference sample beyond the design's bounds: the quantity, its value and its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceExcess {
    pub bound: Bound,
    /// The reference's value (snap m/s⁴; thrust N, the collective u1*; torque N m with the reserve).
    pub value: f64,
    /// Its limit (thrust: the collective range's violated end).
    pub limit: f64,
}

impl fmt::Display for ReferenceExcess {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const AXES: [&str; 3] = ["x", "y", "z"];
        let (value, limit) = (self.value, self.limit);
        match self.bound {
            Bound::Snap(i) => write!(
                f,
                "reference snap |{}*⁗| = {value:.4} m/s⁴ exceeds the design's bound {limit:.4} m/s⁴ \
                 (2A + snap_bound)",
                AXES[i]
            ),
            Bound::Thrust => write!(
                f,
                "reference thrust {value:.4} N is outside the rotors' range (limit {limit:.4} N)"
            ),
            Bound::Torque(i) => write!(
                f,
                "reference torque about body {} with the sliding term's reserve, {value:.4e} N m, \
                 exceeds the authority {limit:.4e} N m at the reference's thrust",
                AXES[i]
            ),
        }
    }
}

/// `value > limit`, or either is NaN.
fn exceeds(value: f64, limit: f64) -> bool {
    !matches!(
        value.partial_cmp(&limit),
        Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
    )
}

impl ReferenceBounds {
    /// The first bound (snap, thrust, torque, in that order) that the reference sample with snap
    /// `snap` = [x*⁗, y*⁗, z*⁗], thrust `u1` and torques `u2` exceeds, or None.
    pub fn excess(&self, snap: &[f64; 3], u1: f64, u2: &[f64; 3]) -> Option<ReferenceExcess> {
        for (i, s) in snap.iter().enumerate() {
            // A NaN exceeds too (a non-finite reference is refused before this).
            if exceeds(libm::fabs(*s), self.snap) {
                return Some(ReferenceExcess {
                    bound: Bound::Snap(i),
                    value: libm::fabs(*s),
                    limit: self.snap,
                });
            }
        }
        let [low, high] = self.rotor_thrust?;
        let mean = 0.25 * u1;
        let margin = (high - mean).min(mean - low);
        if exceeds(0.0, margin) || margin == 0.0 {
            let limit = if mean >= high { 4.0 * high } else { 4.0 * low };
            return Some(ReferenceExcess {
                bound: Bound::Thrust,
                value: u1,
                limit,
            });
        }
        for i in 0..3 {
            let demand = libm::fabs(u2[i]) + self.torque_reserve[i];
            let authority = self.torque_arm[i] * margin;
            if exceeds(demand, authority) {
                return Some(ReferenceExcess {
                    bound: Bound::Torque(i),
                    value: demand,
                    limit: authority,
                });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: ReferenceBounds = ReferenceBounds {
        snap: 50.0,
        rotor_thrust: Some([0.0, 1.0]),
        torque_arm: [0.1, 0.1, 0.02],
        torque_reserve: [0.005, 0.005, 0.001],
    };

    #[test]
    fn within_and_beyond_each_bound() {
        // Hover at 2 N: 0.5 N per rotor, margin 0.5 N, torque authority 0.05 N m (x, y).
        assert_eq!(
            BOUNDS.excess(&[10.0, -49.0, 0.0], 2.0, &[0.04, -0.04, 0.008]),
            None
        );
        let e = BOUNDS.excess(&[10.0, -51.0, 0.0], 2.0, &[0.0; 3]).unwrap();
        assert_eq!((e.bound, e.value, e.limit), (Bound::Snap(1), 51.0, 50.0));
        // 0.046 + 0.005 > 0.05.
        let e = BOUNDS.excess(&[0.0; 3], 2.0, &[0.0, -0.046, 0.0]).unwrap();
        assert_eq!(e.bound, Bound::Torque(1));
        approx::assert_abs_diff_eq!(e.value, 0.051, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(e.limit, 0.05, epsilon = 1e-15);
        // At 3.6 N the rotors are at 0.9 N: the margin is 0.1 N and 0.02 N m of roll is too much.
        let e = BOUNDS.excess(&[0.0; 3], 3.6, &[0.02, 0.0, 0.0]).unwrap();
        assert_eq!(e.bound, Bound::Torque(0));
        // Beyond the range, both ends.
        let e = BOUNDS.excess(&[0.0; 3], 4.0, &[0.0; 3]).unwrap();
        assert_eq!((e.bound, e.value, e.limit), (Bound::Thrust, 4.0, 4.0));
        let e = BOUNDS.excess(&[0.0; 3], -0.1, &[0.0; 3]).unwrap();
        assert_eq!((e.bound, e.limit), (Bound::Thrust, 0.0));
        // Without a rotor range only the snap is checked.
        let snap_only = ReferenceBounds {
            rotor_thrust: None,
            ..BOUNDS
        };
        assert_eq!(snap_only.excess(&[0.0; 3], 40.0, &[9.0; 3]), None);
        assert!(snap_only
            .excess(&[f64::NAN, 0.0, 0.0], 2.0, &[0.0; 3])
            .is_some());
    }

    #[test]
    fn the_message_names_the_quantity() {
        let e = BOUNDS.excess(&[0.0, 0.0, 311.3], 2.0, &[0.0; 3]).unwrap();
        assert_eq!(
            std::format!("{e}"),
            "reference snap |z*⁗| = 311.3000 m/s⁴ exceeds the design's bound 50.0000 m/s⁴ \
             (2A + snap_bound)"
        );
    }
}
