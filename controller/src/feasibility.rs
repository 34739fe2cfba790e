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
//!
//! Two more bounds (issue 20: the default must refuse what it cannot fly), on the sliding term
//! `v_sm = −γ λ^ρ U`, `|U| ≤ 1` (Eq. 10–11, [`crate::hosm`]), whose amplitude per channel is
//! `A_j = γ_j λ_j^ρ_j` (ρ = 4 for x, y, z, 2 for ψ: [`sliding_amplitudes`]):
//!
//! - **the lag within the amplitude** ([`ReferenceBounds::lag_excess`]): the motors (time
//!   constant τ, τ_c where the design compensates them: [`crate::lag`]) and the sample apply the
//!   law's highest derivatives about `d = τ + Ts` late ([`ReferenceBounds::lag_delay`]). What the
//!   feedforward then misses, `d |x*⁽⁵⁾|` of x⁗ per position axis and `d |dψ̈*/dt|` of ψ̈, is left
//!   to the sliding term, which rejects a disturbance of its channel's highest derivative only
//!   within its amplitude, so `d |x*⁽⁵⁾| ≤ A` (the `|x⁗ − v| ≤ A` that the differentiators'
//!   `L = 2A + snap_bound` assumes) and `d |dψ̈*/dt| ≤ γ_4` (the 2-sliding law's condition). The
//!   yaw term is the body's angular acceleration applied late seen in ψ̈: Eq. (4)'s Euler rates
//!   solved for ψ̇ give `δψ̈ = (cos θ δω̇_3 − sin θ δω̇_1) / cos φ`, with `ω̇* = I⁻¹ (u2* − ω* × I ω*)`
//!   (Eq. 6). The rates are differences over one sample (to first order in d);
//! - **the torque at the reference's attitude** ([`sliding_torque_reserve`]): the reference's
//!   torque plus the most the sliding term can ask on top of it, `Σ_j |∂u2/∂v_j| A_j` over
//!   v = (x⁗, y⁗, z⁗, ψ̈), within the authority `arm_i · m` at the reference's thrust. Eq. (6) is
//!   affine in v, so `|u2(jet + A_j e_j) − u2(jet)|` is `|∂u2/∂v_j| A_j` exactly. Near hover it is
//!   the design's `torque_reserve` (x⁗ ≈ g θ̈); tilted by θ, a roll acceleration needs tan θ as
//!   much body yaw acceleration (Eq. 4), which binds on a vehicle with little yaw authority.
//!
//! [`crate::Controller::check_reference`] checks one sample against every per-sample bound (the
//! torque at the attitude included); [`check_sampled_reference`] checks a whole sampled reference
//! before flying (quadsim before a scenario, `quadflat.rotorpy.HosmController.for_reference`),
//! the lag bound between its samples too. A step reports the first three bounds only
//! ([`crate::Command::reference_excess`]): the torque at the attitude costs four more
//! evaluations of Eq. (6), about 1,000 instructions of an `f32` step whose budget on the
//! Cortex-M4 is 6,000 (at 5,357: BENCHMARKS.md), and the lag bound needs the previous sample.

use core::fmt;

use quadflat::maps::layout::{chi, jet};

use crate::config::HosmConfig;
use crate::guards::ControlError;
use crate::real::Real;
use crate::Controller;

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
    /// `d = τ + Ts` \[s\]: how late the law's highest derivatives reach the vehicle (the motors'
    /// time constant as the design drives them, τ_c with the lag compensation, else τ_m, and one
    /// sample: the zero-order hold's Ts/2 and the reference-rate feedforward's Ts/2); 0: no lag
    /// bound.
    pub lag_delay: f64,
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
    /// `d |x*⁽⁵⁾|` (channels 0, 1, 2: x, y, z) or `d |dψ̈*/dt|` (3) against the channel's
    /// sliding amplitude ([`ReferenceBounds::lag_excess`]).
    Lag(usize),
    /// |u2*_i| + the sliding term's most at the reference's attitude against `arm_i · m`, body
    /// axis i ([`sliding_torque_reserve`]).
    SlidingTorque(usize),
}

/// A reference sample beyond the design's bounds: the quantity, its value and its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceExcess {
    pub bound: Bound,
    /// The reference's value (snap m/s⁴; thrust N, the collective u1*; torque N m with the
    /// reserve; lag residual m/s⁴ or, for ψ, rad/s²).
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
            Bound::Lag(3) => write!(
                f,
                "reference yaw lag residual (τ + Ts)|dψ̈*/dt| = {value:.4} rad/s² exceeds the \
                 sliding term's amplitude γ4 = {limit:.4} rad/s² (the motor lag and the sample \
                 apply the law's ψ̈ late: reference_bounds.lag_delay)"
            ),
            Bound::Lag(i) => write!(
                f,
                "reference lag residual (τ + Ts)|{}*⁽⁵⁾| = {value:.4} m/s⁴ exceeds the sliding \
                 term's amplitude A = {limit:.4} m/s⁴ (the motor lag and the sample apply the \
                 law's {}⁗ late: reference_bounds.lag_delay)",
                AXES[i], AXES[i]
            ),
            Bound::SlidingTorque(i) => write!(
                f,
                "reference torque about body {} with the sliding term's most at the reference's \
                 attitude, {value:.4e} N m, exceeds the authority {limit:.4e} N m at the \
                 reference's thrust",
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

/// The sliding term's amplitude `A_j = γ_j λ_j^ρ_j` per channel x, y, z, ψ (ρ = 4, 4, 4, 2:
/// `v_sm = −γ λ^ρ U`, `|U| ≤ 1`, Eq. 10–11 with [`crate::hosm`]'s time scale) \[m/s⁴ ×3, rad/s²\].
pub fn sliding_amplitudes(hosm: &HosmConfig) -> [f64; 4] {
    core::array::from_fn(|c| {
        let (gain, scale) = (hosm.gains[c], hosm.time_scales[c]);
        let square = scale * scale;
        gain * if c == 3 { square } else { square * square }
    })
}

/// The largest |u2 − u2*| per body axis \[N m\] the sliding term can ask at the reference
/// sample `reference`: `Σ_j |u2(jet + A_j e_j) − u2(jet)|` over v's channels j (x⁗, y⁗, z⁗, ψ̈;
/// `amplitude` = [`sliding_amplitudes`]), `torques` being Eq. (6)'s u2 of a jet (the
/// controller's model). Exact, since u2 is affine in v.
pub fn sliding_torque_reserve<R: Real>(
    reference: &[R; jet::LEN],
    amplitude: &[f64; 4],
    torques: impl Fn(&[R; jet::LEN]) -> [R; 3],
) -> [f64; 3] {
    let base = torques(reference);
    let mut reserve = [0.0; 3];
    for (index, a) in [jet::X_D4, jet::Y_D4, jet::Z_D4, jet::PSI_D2]
        .into_iter()
        .zip(amplitude)
    {
        let mut moved = *reference;
        moved[index] += R::from_f64(*a);
        let u2 = torques(&moved);
        for i in 0..3 {
            reserve[i] += libm::fabs((u2[i] - base[i]).to_f64());
        }
    }
    reserve
}

/// The torque at the reference's attitude (module doc): the first body axis where the
/// reference's |u2*_i| plus the sliding term's most there ([`sliding_torque_reserve`], the
/// amplitudes of `hosm`) exceeds the authority `arm_i · m` at its thrust, or None (always
/// without a rotor thrust range, and where the thrust is outside it: [`ReferenceBounds::excess`]
/// reports that). `inputs` is Eq. (5)–(6)'s (u1, u2) of a jet (the controller's model). Four
/// evaluations of it more than the per-sample bounds: [`crate::Controller::check_reference`]
/// and [`check_sampled_reference`] check it, a step does not (the `f32` step's budget on the
/// Cortex-M4, BENCHMARKS.md).
pub fn attitude_torque_excess<R: Real>(
    bounds: &ReferenceBounds,
    hosm: &HosmConfig,
    reference: &[R; jet::LEN],
    inputs: impl Fn(&[R; jet::LEN]) -> (R, [R; 3]),
) -> Option<ReferenceExcess> {
    let [low, high] = bounds.rotor_thrust?;
    let (u1, u2) = inputs(reference);
    let mean = 0.25 * u1.to_f64();
    let margin = (high - mean).min(mean - low);
    if margin.is_nan() || margin <= 0.0 {
        return None;
    }
    let reserve = sliding_torque_reserve(reference, &sliding_amplitudes(hosm), |jet| inputs(jet).1);
    bounds.torque_excess(margin, &u2.map(R::to_f64), &reserve, Bound::SlidingTorque)
}

/// What the lag bound compares between consecutive reference samples (model (1)'s maps, in
/// `f64`): the snaps and the body's angular acceleration with the attitude it is seen from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LagSample {
    /// [x*⁗, y*⁗, z*⁗] \[m/s⁴\].
    pub snap: [f64; 3],
    /// `ω̇* = I⁻¹ (u2* − ω* × I ω*)` (Eq. 6) \[rad/s²\].
    pub angular_acceleration: [f64; 3],
    /// φ*, θ* \[rad\] (Eq. 3–4).
    pub roll: f64,
    pub pitch: f64,
}

impl LagSample {
    /// The lag sample of the jet `reference` for the vehicle `params` ([m g Ixx Iyy Izz]).
    pub fn new(reference: &[f64; jet::LEN], params: &[f64; 5]) -> LagSample {
        let state = quadflat::maps::flat_to_state(reference, params).chi;
        let u2 = quadflat::maps::flat_to_input(reference, params).u2;
        let inertia = [params[2], params[3], params[4]];
        let w = [state[chi::P], state[chi::Q], state[chi::R]];
        let iw = [inertia[0] * w[0], inertia[1] * w[1], inertia[2] * w[2]];
        let gyro = [
            w[1] * iw[2] - w[2] * iw[1],
            w[2] * iw[0] - w[0] * iw[2],
            w[0] * iw[1] - w[1] * iw[0],
        ];
        LagSample {
            snap: [jet::X_D4, jet::Y_D4, jet::Z_D4].map(|i| reference[i]),
            angular_acceleration: core::array::from_fn(|i| (u2[i] - gyro[i]) / inertia[i]),
            roll: state[chi::PHI],
            pitch: state[chi::THETA],
        }
    }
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
        self.torque_excess(margin, u2, &self.torque_reserve, Bound::Torque)
    }

    /// The first body axis i where |u2_i| + reserve_i exceeds `arm_i · margin`, as `bound(i)`.
    fn torque_excess(
        &self,
        margin: f64,
        u2: &[f64; 3],
        reserve: &[f64; 3],
        bound: fn(usize) -> Bound,
    ) -> Option<ReferenceExcess> {
        (0..3).find_map(|i| {
            let demand = libm::fabs(u2[i]) + reserve[i];
            let authority = self.torque_arm[i] * margin;
            exceeds(demand, authority).then_some(ReferenceExcess {
                bound: bound(i),
                value: demand,
                limit: authority,
            })
        })
    }

    /// The first channel (x, y, z, ψ) whose lag residual over the sample from `previous` to
    /// `current` (`sample_time` apart) exceeds its sliding amplitude (`amplitude` =
    /// [`sliding_amplitudes`]; module doc), or None (always without a [`Self::lag_delay`]).
    pub fn lag_excess(
        &self,
        amplitude: &[f64; 4],
        sample_time: f64,
        previous: &LagSample,
        current: &LagSample,
    ) -> Option<ReferenceExcess> {
        if self.lag_delay == 0.0 {
            return None;
        }
        let per_second = self.lag_delay / sample_time;
        let rate = |i: usize| current.angular_acceleration[i] - previous.angular_acceleration[i];
        let yaw = (libm::cos(current.pitch) * rate(2) - libm::sin(current.pitch) * rate(0))
            / libm::cos(current.roll);
        let residual: [f64; 4] = [
            current.snap[0] - previous.snap[0],
            current.snap[1] - previous.snap[1],
            current.snap[2] - previous.snap[2],
            yaw,
        ]
        .map(|change| per_second * libm::fabs(change));
        (0..4).find_map(|c| {
            exceeds(residual[c], amplitude[c]).then_some(ReferenceExcess {
                bound: Bound::Lag(c),
                value: residual[c],
                limit: amplitude[c],
            })
        })
    }
}

/// A reference sample refused before flying ([`check_sampled_reference`]): its time and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefusedSample {
    /// `k · Ts` \[s\] of the refused sample k.
    pub t: f64,
    pub error: ControlError,
}

impl fmt::Display for RefusedSample {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "reference at t = {:.4} s: {}", self.t, self.error)
    }
}

/// Checks a whole reference before flying it: `reference` yields its jets at t = 0, Ts, 2 Ts, …
/// (Ts = the controller's sample time). Each sample is checked as
/// [`Controller::check_reference`] does (finite, within the flat maps' domain, within the
/// design's per-sample bounds, the torque at its attitude included), and each pair of
/// consecutive samples against the lag bound ([`ReferenceBounds::lag_excess`]); the first
/// sample that fails is refused, with its time. No allocation: the samples are read once.
pub fn check_sampled_reference<R: Real>(
    controller: &Controller<R>,
    reference: impl IntoIterator<Item = [R; jet::LEN]>,
) -> Result<(), RefusedSample> {
    let config = controller.config();
    let (sample_time, params) = (config.sample_time, config.nominal.to_array());
    let amplitude = sliding_amplitudes(&config.hosm);
    let mut previous = None;
    for (k, sample) in reference.into_iter().enumerate() {
        let t = k as f64 * sample_time;
        let refuse = |error| RefusedSample { t, error };
        controller.check_reference(&sample).map_err(refuse)?;
        let Some(bounds) = config.reference_bounds.as_ref() else {
            continue;
        };
        let current = LagSample::new(&sample.map(R::to_f64), &params);
        if let Some(excess) = previous
            .and_then(|p: LagSample| bounds.lag_excess(&amplitude, sample_time, &p, &current))
        {
            return Err(refuse(ControlError::ReferenceBeyondBounds(excess)));
        }
        previous = Some(current);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: ReferenceBounds = ReferenceBounds {
        snap: 50.0,
        rotor_thrust: Some([0.0, 1.0]),
        torque_arm: [0.1, 0.1, 0.02],
        torque_reserve: [0.005, 0.005, 0.001],
        lag_delay: 0.0,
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

    /// The lag bound just within and just beyond, per channel, by hand: d = 0.05 s, Ts = 0.01 s,
    /// so a residual is 5 times the change of a snap (or of ψ̈) over the sample.
    #[test]
    fn the_lag_within_and_beyond_the_amplitude() {
        let bounds = ReferenceBounds {
            lag_delay: 0.05,
            ..BOUNDS
        };
        let amplitude = [56.0, 56.0, 56.0, 2.0];
        let level = LagSample {
            snap: [0.0; 3],
            angular_acceleration: [0.0; 3],
            roll: 0.0,
            pitch: 0.0,
        };
        let with = |snap: [f64; 3], angular_acceleration: [f64; 3], roll: f64, pitch: f64| {
            bounds.lag_excess(
                &amplitude,
                0.01,
                &level,
                &LagSample {
                    snap,
                    angular_acceleration,
                    roll,
                    pitch,
                },
            )
        };
        // 5 · 11.1 = 55.5 ≤ 56; 5 · 11.3 = 56.5 > 56.
        assert_eq!(with([11.1, -11.1, 11.1], [0.0; 3], 0.0, 0.0), None);
        let e = with([0.0, -11.3, 0.0], [0.0; 3], 0.0, 0.0).unwrap();
        assert_eq!(e.bound, Bound::Lag(1));
        approx::assert_abs_diff_eq!(e.value, 56.5, epsilon = 1e-12);
        assert_eq!(e.limit, 56.0);
        // Level, ψ̈ is ω̇3: 5 · 0.39 = 1.95 ≤ 2, 5 · 0.41 = 2.05 > 2.
        assert_eq!(with([0.0; 3], [0.0, 0.0, 0.39], 0.0, 0.0), None);
        let e = with([0.0; 3], [0.0, 0.0, -0.41], 0.0, 0.0).unwrap();
        assert_eq!(e.bound, Bound::Lag(3));
        approx::assert_abs_diff_eq!(e.value, 2.05, epsilon = 1e-12);
        // Rolled 60° and pitched 30°: δψ̈ = (cos 30° δω̇3 − sin 30° δω̇1) / cos 60° = −δω̇1
        // for δω̇3 = 0: 5 · 0.38 = 1.9 ≤ 2, 5 · 0.42 = 2.1 > 2.
        let (roll, pitch) = (core::f64::consts::FRAC_PI_3, core::f64::consts::FRAC_PI_6);
        assert_eq!(with([0.0; 3], [0.38, 0.0, 0.0], roll, pitch), None);
        let e = with([0.0; 3], [0.42, 0.0, 0.0], roll, pitch).unwrap();
        assert_eq!(e.bound, Bound::Lag(3));
        approx::assert_abs_diff_eq!(e.value, 2.1, epsilon = 1e-12);
        // Without a delay there is no lag bound.
        assert_eq!(
            BOUNDS.lag_excess(
                &amplitude,
                0.01,
                &level,
                &LagSample {
                    snap: [1e9; 3],
                    ..level
                }
            ),
            None
        );
        assert!(std::format!("{e}").contains("2.1000 rad/s² exceeds"));
    }

    /// Model (1) at a level hover, m = 0.5 kg, g = 10: x⁗ = g θ̈ (so ω̇2 = x⁗ / g), y⁗ = −g φ̈,
    /// ψ̈ = ω̇3, by hand from Eq. (1) differentiated twice.
    const PARAMS: [f64; 5] = [0.5, 10.0, 0.002, 0.004, 0.01];

    #[test]
    fn the_lag_sample_is_the_body_angular_acceleration() {
        let mut reference = [0.0; jet::LEN];
        reference[jet::X_D4] = 3.0;
        reference[jet::Y_D4] = -2.0;
        reference[jet::PSI_D2] = 0.7;
        let s = LagSample::new(&reference, &PARAMS);
        assert_eq!(s.snap, [3.0, -2.0, 0.0]);
        approx::assert_abs_diff_eq!(s.angular_acceleration[0], 0.2, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(s.angular_acceleration[1], 0.3, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(s.angular_acceleration[2], 0.7, epsilon = 1e-12);
        assert_eq!((s.roll, s.pitch), (0.0, 0.0));
    }

    /// The sliding term's torque at a tilted reference, by hand: a constant x″ = a = 5 m/s²
    /// (g = 10) holds θ with tan θ = a / g = ½, φ = ψ = 0, no rates, u1 / m = g / cos θ. There
    /// (Eq. 1 differentiated twice, R = Rz Rx Ry): a snap δ in x is θ̈ = δ cos²θ / g, in y
    /// φ̈ = −δ / g, in z θ̈ = −δ sin θ cos θ / g, and a ψ̈ of δ gives φ̈ = δ tan θ (the heading
    /// turns the tilt); with Eq. (4)'s ω̇ = (cos θ φ̈ − sin θ ψ̈, θ̈, sin θ φ̈ + cos θ ψ̈), so
    /// reserve = (I_x cos θ A_y / g, I_y (cos²θ A_x + sin θ cos θ A_z) / g,
    /// I_z (sin θ A_y / g + A_ψ / cos θ)).
    #[test]
    fn the_torque_reserve_at_a_tilted_reference() {
        let mut reference = [0.0; jet::LEN];
        reference[jet::X_D2] = 5.0;
        let amplitude = [7.0, 3.0, 5.0, 0.2];
        let torques = |jet: &[f64; 18]| quadflat::maps::flat_to_input(jet, &PARAMS).u2;
        let reserve = sliding_torque_reserve(&reference, &amplitude, torques);
        let (c, s) = (2.0 / libm::sqrt(5.0), 1.0 / libm::sqrt(5.0));
        let expected = [
            0.002 * c * 3.0 / 10.0,
            0.004 * (c * c * 7.0 + s * c * 5.0) / 10.0,
            0.01 * (s * 3.0 / 10.0 + 0.2 / c),
        ];
        for i in 0..3 {
            approx::assert_relative_eq!(reserve[i], expected[i], max_relative = 1e-9);
        }
        // At hover: (I_x A_y, I_y A_x) / g and I_z A_ψ.
        let reserve = sliding_torque_reserve(&[0.0; 18], &amplitude, torques);
        let expected = [0.002 * 3.0 / 10.0, 0.004 * 7.0 / 10.0, 0.01 * 0.2];
        for i in 0..3 {
            approx::assert_relative_eq!(reserve[i], expected[i], max_relative = 1e-9);
        }
    }

    /// The design rule's controller for PARAMS' vehicle (design.rs's test vehicle): τ_i = 0.02,
    /// 0.02, 0.01 N m, τ_m = 10 ms, rotors 0.25–3 N (hover 1.25 N, margin 1 N): A = 0.15 · 50 =
    /// 7.5 m/s⁴, γ_4 = 0.1 · 1 = 0.1 rad/s², Ts = 1 ms, d = τ_m + Ts = 11 ms.
    fn designed() -> Controller {
        use crate::config::Params;
        use crate::design::{design, DesignRule, VehicleAuthority};
        let vehicle = VehicleAuthority {
            params: Params {
                mass: 0.5,
                gravity: 10.0,
                inertia: [0.002, 0.004, 0.01],
            },
            torque: [0.02, 0.02, 0.01],
            motor_time_constant: 0.01,
            rotor_thrust: Some([0.25, 3.0]),
        };
        Controller::new(design(&vehicle, &DesignRule::DEFAULT).unwrap()).unwrap()
    }

    /// At hover the sliding term's most is the design's reserve where the amplitude is
    /// authority-bound: about y, I_y A / g = I_y · 0.15 g α_y / g = 0.15 τ_y (y being the axis of
    /// least α, 5 against 10 rad/s²), about z I_z γ_4 = 0.1 τ_z; about x half of it (α_x = 10).
    #[test]
    fn the_torque_reserve_at_hover_is_the_designs() {
        let c = designed();
        let params = c.config().nominal.to_array();
        let amplitude = sliding_amplitudes(&c.config().hosm);
        let reserve = sliding_torque_reserve(&[0.0; 18], &amplitude, |jet: &[f64; 18]| {
            quadflat::maps::flat_to_input(jet, &params).u2
        });
        let design = c.config().reference_bounds.unwrap().torque_reserve;
        approx::assert_relative_eq!(reserve[1], design[1], max_relative = 1e-9);
        approx::assert_relative_eq!(reserve[2], design[2], max_relative = 1e-9);
        approx::assert_relative_eq!(reserve[0], 0.5 * design[0], max_relative = 1e-9);
    }

    /// A hover, then one sample later a hover with the snap or ψ̈ `moved`: the lag residual is
    /// d / Ts = 11 times the change.
    fn step_of(index: usize, moved: f64) -> [[f64; 18]; 3] {
        let mut after = [0.0; 18];
        after[index] = moved;
        [[0.0; 18], after, after]
    }

    #[test]
    fn a_sampled_reference_within_and_beyond_the_lag_bound() {
        let c = designed();
        approx::assert_relative_eq!(
            sliding_amplitudes(&c.config().hosm)[0],
            7.5,
            max_relative = 1e-12
        );
        // 11 · 0.68 = 7.48 ≤ 7.5; 11 · 0.69 = 7.59 > 7.5, refused at the second sample.
        assert_eq!(
            check_sampled_reference(&c, step_of(jet::X_D4, 0.68)),
            Ok(())
        );
        let refused = check_sampled_reference(&c, step_of(jet::Z_D4, -0.69)).unwrap_err();
        approx::assert_abs_diff_eq!(refused.t, 1e-3, epsilon = 1e-18);
        let ControlError::ReferenceBeyondBounds(e) = refused.error else {
            panic!("{refused}");
        };
        assert_eq!(e.bound, Bound::Lag(2));
        approx::assert_relative_eq!(e.value, 7.59, max_relative = 1e-12);
        // ψ: 11 · 0.009 = 0.099 ≤ 0.1; 11 · 0.0092 = 0.1012 > 0.1.
        assert_eq!(
            check_sampled_reference(&c, step_of(jet::PSI_D2, 0.009)),
            Ok(())
        );
        let refused = check_sampled_reference(&c, step_of(jet::PSI_D2, 0.0092)).unwrap_err();
        assert!(
            matches!(refused.error, ControlError::ReferenceBeyondBounds(e) if e.bound == Bound::Lag(3)),
            "{refused}"
        );
        assert!(
            std::format!("{refused}").starts_with("reference at t = 0.0010 s: reference yaw lag")
        );
        // One sample has no rate: each sample alone passes.
        for jet in step_of(jet::Z_D4, -0.69) {
            assert_eq!(c.check_reference(&jet), Ok(()));
        }
    }

    /// The torque at the attitude, through the controller's own check of one sample: the tilted
    /// reference of `the_torque_reserve_at_a_tilted_reference` (x″ = 5, tan θ = ½) on the
    /// designed vehicle, whose yaw reserve there is I_z (sin θ A_y / g + γ_4 / cos θ) (A_y =
    /// 7.5, γ_4 = 0.1) against the authority arm_z · m, m = min(3 − u1/4, u1/4 − 0.25),
    /// u1 = m g / cos θ; the hover reserve and the lag bound set aside to isolate it.
    #[test]
    fn a_tilted_sample_within_and_beyond_the_torque_at_its_attitude() {
        let mut reference = [0.0; 18];
        reference[jet::X_D2] = 5.0;
        let (c, s) = (2.0 / libm::sqrt(5.0), 1.0 / libm::sqrt(5.0));
        let demand = 0.01 * (s * 7.5 / 10.0 + 0.1 / c);
        let margin = (3.0 - 0.25 * 5.0 / c).min(0.25 * 5.0 / c - 0.25);
        let with_yaw_arm = |arm: f64| {
            let mut config = *designed().config();
            let bounds = config.reference_bounds.as_mut().unwrap();
            bounds.torque_arm[2] = arm;
            bounds.torque_reserve = [0.0; 3];
            Controller::new(config).unwrap().check_reference(&reference)
        };
        assert_eq!(with_yaw_arm(demand / margin * (1.0 + 1e-9)), Ok(()));
        let Err(ControlError::ReferenceBeyondBounds(e)) =
            with_yaw_arm(demand / margin * (1.0 - 1e-9))
        else {
            panic!("expected the torque at the attitude");
        };
        assert_eq!(e.bound, Bound::SlidingTorque(2));
        approx::assert_relative_eq!(e.value, demand, max_relative = 1e-9);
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
