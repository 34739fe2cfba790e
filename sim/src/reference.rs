//! Reference trajectories of the flat output σ = [x y z ψ] with analytic derivatives.
//!
//! Every trajectory returns the 18-jet the controller consumes,
//! `[x ẋ ẍ x⃛ x⁗, y ẏ ÿ y⃛ y⁗, z ż z̈ z⃛ z⁗, ψ ψ̇ ψ̈]` (see common.md).
//!
//! - [`StepHelix`]: the case study of Section V — a take-off step at `step_time` followed by a helix
//!   from `helix.start_time`. The step is a true discontinuity (its Dirac derivatives are not in the
//!   jet: the controller only sees samples), and with the paper's numbers the helix starts at
//!   x = R = 5 m while the step ends at x̄ = 2.5 m — a second jump, kept as printed by default.
//! - [`Hover`]: a constant pose.
//! - [`SmoothHelix`]: the same helix reached from rest through a C⁴ degree-9 polynomial blend, so
//!   the effect of the paper's discontinuities can be separated from the controller's.
//! - [`SmoothStep`]: a rest-to-rest move along the same degree-9 polynomial (velocity to snap zero
//!   at both ends), the aggressive step of issue 20 (0.5 m in x and z in 1 s: 4.7 m/s², 311 m/s⁴).

/// Number of entries of a reference jet (`quadflat::maps::layout::jet`).
pub use quadflat::maps::layout::jet::LEN as JET_LEN;

/// Offsets of the x, y, z chains (5 entries each: value … snap) and of ψ (3 entries) in a jet.
pub use quadflat::maps::layout::jet::CHAIN_START as CHAIN_OFFSETS;

/// The helix of Section V (the one definition, shared with the tests: `quadflat::trajectory`).
pub use quadflat::trajectory::Helix;

/// The paper's reference: σ* = start before `step_time`, the step target from `step_time` to the
/// helix start, the helix afterwards. Position and yaw derivatives are zero on the step segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepHelix {
    /// Position before the step \[m\] (paper: the origin; y* = ȳ = 0 throughout).
    pub start: [f64; 3],
    /// Time of the take-off step \[s\] (paper: 0.2).
    pub step_time: f64,
    /// Step target (x̄, ȳ, z̄) \[m\] (paper: 2.5, 0, 4).
    pub target: [f64; 3],
    /// Yaw held during the step phase, ψ̄ \[rad\] (paper: π/2).
    pub yaw: f64,
    /// The helix that follows.
    pub helix: Helix,
}

impl StepHelix {
    /// The take-off step of Section V (origin to (2.5, 0, 4) at 0.2 s, ψ̄ = π/2), then
    /// [`Helix::PAPER`].
    pub const PAPER: StepHelix = StepHelix {
        start: [0.0; 3],
        step_time: 0.2,
        target: [2.5, 0.0, 4.0],
        yaw: core::f64::consts::FRAC_PI_2,
        helix: Helix::PAPER,
    };

    /// The jet at time `t`; the unit step h is taken right-continuous (h(0) = 1).
    pub fn jet(&self, t: f64) -> [f64; JET_LEN] {
        if t >= self.helix.start_time {
            self.helix.jet(t)
        } else if t >= self.step_time {
            constant_jet(self.target, self.yaw)
        } else {
            constant_jet(self.start, self.yaw)
        }
    }
}

/// A constant pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hover {
    /// Position \[m\].
    pub position: [f64; 3],
    /// Yaw \[rad\].
    pub yaw: f64,
}

/// Rest at `start` until `blend_start`, a degree-9 polynomial per channel to the helix state at
/// `helix.start_time` (value and derivatives up to the 4th matched at both ends, so the reference
/// is C⁴ — the controller's virtual input, the snap, is continuous), then the helix.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothHelix {
    /// Rest position \[m\] before the blend.
    pub start: [f64; 3],
    /// Rest yaw \[rad\] before the blend.
    pub yaw: f64,
    /// Start of the blend \[s\]; must be before `helix.start_time`.
    pub blend_start: f64,
    /// The helix reached at `helix.start_time`.
    pub helix: Helix,
    /// Blend polynomials for x, y, z, ψ in the normalised time s = (t − blend_start)/T.
    blends: [NonicBlend; 4],
}

impl SmoothHelix {
    /// Builds the blend. `blend_start < helix.start_time` is the caller's (the scenario
    /// validation's) responsibility; a zero-length blend would divide by zero.
    pub fn new(start: [f64; 3], yaw: f64, blend_start: f64, helix: Helix) -> Self {
        let duration = helix.start_time - blend_start;
        let target = helix.jet(helix.start_time);
        let starts = [start[0], start[1], start[2], yaw];
        let blends = core::array::from_fn(|channel| {
            let mut from = [0.0; 5];
            from[0] = starts[channel];
            let offset = CHAIN_OFFSETS[channel];
            let mut to = [0.0; 5];
            // ψ's jet stops at ψ̈; its 3rd and 4th derivatives are zero on the helix.
            let available = if channel == 3 { 3 } else { 5 };
            to[..available].copy_from_slice(&target[offset..offset + available]);
            NonicBlend::new(&from, &to, duration)
        });
        SmoothHelix {
            start,
            yaw,
            blend_start,
            helix,
            blends,
        }
    }

    /// The jet at time `t`.
    pub fn jet(&self, t: f64) -> [f64; JET_LEN] {
        if t >= self.helix.start_time {
            return self.helix.jet(t);
        }
        if t < self.blend_start {
            return constant_jet(self.start, self.yaw);
        }
        let mut jet = [0.0; JET_LEN];
        for (channel, blend) in self.blends.iter().enumerate() {
            let d = blend.derivatives(t - self.blend_start);
            let offset = CHAIN_OFFSETS[channel];
            let len = quadflat::maps::layout::jet::CHAIN_LEN[channel];
            jet[offset..offset + len].copy_from_slice(&d[..len]);
        }
        jet
    }
}

/// Rest at `start`, then from `start_time` a degree-9 polynomial per axis to `target`, reached at
/// rest after `duration` (velocity, acceleration, jerk and snap zero at both ends: the reference is
/// C⁴), then rest there; the yaw is held. Per axis of displacement D the profile is
/// `D (126 s⁵ − 420 s⁶ + 540 s⁷ − 315 s⁸ + 70 s⁹)`, s = (t − start_time)/T, with peak
/// acceleration ≈ 9.37 D/T² and peak snap ≈ 622.5 D/T⁴.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothStep {
    /// Rest position before the step \[m\].
    pub start: [f64; 3],
    /// Rest position after it \[m\].
    pub target: [f64; 3],
    /// Start of the move \[s\].
    pub start_time: f64,
    /// Its duration T \[s\] (> 0: the scenario validation's).
    pub duration: f64,
    /// Yaw held throughout \[rad\].
    pub yaw: f64,
    blends: [NonicBlend; 3],
}

impl SmoothStep {
    /// The step; `duration > 0` is the caller's (the scenario validation's) responsibility.
    pub fn new(
        start: [f64; 3],
        target: [f64; 3],
        start_time: f64,
        duration: f64,
        yaw: f64,
    ) -> Self {
        let blends = core::array::from_fn(|axis| {
            let mut from = [0.0; 5];
            let mut to = [0.0; 5];
            from[0] = start[axis];
            to[0] = target[axis];
            NonicBlend::new(&from, &to, duration)
        });
        SmoothStep {
            start,
            target,
            start_time,
            duration,
            yaw,
            blends,
        }
    }

    /// The jet at time `t`.
    pub fn jet(&self, t: f64) -> [f64; JET_LEN] {
        if t < self.start_time {
            return constant_jet(self.start, self.yaw);
        }
        if t >= self.start_time + self.duration {
            return constant_jet(self.target, self.yaw);
        }
        let mut jet = constant_jet(self.start, self.yaw);
        for (axis, blend) in self.blends.iter().enumerate() {
            let offset = CHAIN_OFFSETS[axis];
            jet[offset..offset + 5].copy_from_slice(&blend.derivatives(t - self.start_time));
        }
        jet
    }
}

/// A degree-9 polynomial on [0, T] with prescribed value and first four derivatives at both ends,
/// stored in normalised time s = τ/T (coefficients c0..c9 of s^j).
#[derive(Clone, Copy, Debug, PartialEq)]
struct NonicBlend {
    coefficients: [f64; 10],
    duration: f64,
}

impl NonicBlend {
    fn new(from: &[f64; 5], to: &[f64; 5], duration: f64) -> Self {
        // In s, d^k/ds^k = T^k d^k/dτ^k. The start conditions fix c0..c4 directly:
        // c_k = T^k from_k / k!. The end conditions give a 5×5 system for c5..c9:
        // Σ_{j=5..9} j!/(j−k)! c_j = T^k to_k − Σ_{j<5} j!/(j−k)! c_j, k = 0..4.
        let mut c = [0.0; 10];
        let mut scale = 1.0;
        for k in 0..5 {
            c[k] = scale * from[k] / factorial(k);
            scale *= duration;
        }
        let mut a = [[0.0; 5]; 5];
        let mut b = [0.0; 5];
        let mut scale = 1.0;
        for k in 0..5 {
            b[k] = scale * to[k];
            scale *= duration;
            for (j, cj) in c.iter().enumerate().take(5) {
                b[k] -= falling(j, k) * cj;
            }
            for (col, j) in (5..10).enumerate() {
                a[k][col] = falling(j, k);
            }
        }
        let high = solve5(a, b);
        c[5..].copy_from_slice(&high);
        NonicBlend {
            coefficients: c,
            duration,
        }
    }

    /// Value and first four time derivatives at τ ∈ [0, T].
    fn derivatives(&self, tau: f64) -> [f64; 5] {
        let s = tau / self.duration;
        let mut out = [0.0; 5];
        let mut inv_t = 1.0;
        for (k, slot) in out.iter_mut().enumerate() {
            // Horner on the k-th derivative's coefficients j!/(j−k)! c_j s^(j−k).
            let mut acc = 0.0;
            for j in (k..10).rev() {
                acc = acc * s + falling(j, k) * self.coefficients[j];
            }
            *slot = acc * inv_t;
            inv_t /= self.duration;
        }
        out
    }
}

/// j!/(j−k)! (zero when k > j).
fn falling(j: usize, k: usize) -> f64 {
    if k > j {
        return 0.0;
    }
    ((j - k + 1)..=j).map(|i| i as f64).product()
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

/// Gaussian elimination with partial pivoting for the (well-conditioned, fixed) 5×5 blend system.
fn solve5(mut a: [[f64; 5]; 5], mut b: [f64; 5]) -> [f64; 5] {
    for col in 0..5 {
        let pivot = (col..5)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col];
        for row in (col + 1)..5 {
            let f = a[row][col] / pivot_row[col];
            for (entry, p) in a[row].iter_mut().zip(&pivot_row).skip(col) {
                *entry -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 5];
    for row in (0..5).rev() {
        let tail: f64 = ((row + 1)..5).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - tail) / a[row][row];
    }
    x
}

fn constant_jet(position: [f64; 3], yaw: f64) -> [f64; JET_LEN] {
    let mut jet = [0.0; JET_LEN];
    jet[CHAIN_OFFSETS[0]] = position[0];
    jet[CHAIN_OFFSETS[1]] = position[1];
    jet[CHAIN_OFFSETS[2]] = position[2];
    jet[CHAIN_OFFSETS[3]] = yaw;
    jet
}

/// Any reference trajectory of the simulator.
// One value per run, evaluated in place every sample: the size difference (the blend's
// coefficients) costs nothing, a Box would add an indirection to the hot path.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// The paper's step + helix.
    StepHelix(StepHelix),
    /// A constant pose.
    Hover(Hover),
    /// A C⁴ blend from rest into the helix.
    SmoothHelix(SmoothHelix),
    /// A C⁴ rest-to-rest move.
    SmoothStep(SmoothStep),
}

impl Reference {
    /// The paper's step + helix with every number of Section V.
    pub const PAPER: Reference = Reference::StepHelix(StepHelix::PAPER);

    /// The 18-jet at time `t`.
    pub fn jet(&self, t: f64) -> [f64; JET_LEN] {
        match self {
            Reference::StepHelix(r) => r.jet(t),
            Reference::Hover(h) => constant_jet(h.position, h.yaw),
            Reference::SmoothHelix(r) => r.jet(t),
            Reference::SmoothStep(r) => r.jet(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Each derivative entry of the jet equals the central finite difference of the entry before.
    /// Step h = 1e-5 s: truncation h²/6·|f'''| ≲ 1e-10·|f'''| and rounding ε|f|/h ≈ 1e-10·|f|, so
    /// a relative/absolute tolerance of 1e-6 on O(1)–O(100) signals passes only when the
    /// derivatives are right (a wrong sign or factor ω fails by orders of magnitude).
    fn check_jet_derivatives(reference: &Reference, times: &[f64]) {
        let h = 1e-5;
        for &t in times {
            let (before, at, after) =
                (reference.jet(t - h), reference.jet(t), reference.jet(t + h));
            for (channel, &offset) in CHAIN_OFFSETS.iter().enumerate() {
                let len = if channel == 3 { 3 } else { 5 };
                for k in 0..len - 1 {
                    let fd = (after[offset + k] - before[offset + k]) / (2.0 * h);
                    assert_relative_eq!(
                        at[offset + k + 1],
                        fd,
                        epsilon = 1e-6,
                        max_relative = 1e-6
                    );
                }
            }
        }
    }

    #[test]
    fn helix_derivatives_match_finite_differences() {
        let times = [5.3, 7.77, 12.1, 33.0];
        check_jet_derivatives(&Reference::PAPER, &times);
        let tilted = Helix {
            center: [-2.5, 1.0],
            radius: 2.0,
            angular_rate: -1.3,
            yaw_rate: 0.7,
            ..Helix::PAPER
        };
        check_jet_derivatives(
            &Reference::StepHelix(StepHelix {
                start: [0.0; 3],
                step_time: 0.2,
                target: [2.5, 0.0, 4.0],
                yaw: 0.0,
                helix: tilted,
            }),
            &times,
        );
    }

    #[test]
    fn smooth_blend_derivatives_match_finite_differences() {
        let reference = Reference::SmoothHelix(SmoothHelix::new([0.0; 3], 0.3, 0.2, Helix::PAPER));
        check_jet_derivatives(&reference, &[0.25, 1.0, 2.6, 4.4, 4.99, 6.0]);
    }

    #[test]
    fn smooth_blend_is_c4_at_both_ends() {
        let helix = Helix::PAPER;
        let smooth = SmoothHelix::new([1.0, -2.0, 0.5], 0.3, 0.2, helix);
        let end_inside = smooth.blends.map(|b| b.derivatives(helix.start_time - 0.2));
        let on_helix = helix.jet(helix.start_time);
        for (channel, &offset) in CHAIN_OFFSETS.iter().enumerate() {
            for k in 0..5 {
                let expected = if channel == 3 && k >= 3 {
                    0.0
                } else {
                    on_helix[offset + k]
                };
                assert_relative_eq!(
                    end_inside[channel][k],
                    expected,
                    epsilon = 1e-9,
                    max_relative = 1e-9
                );
                let start_value = smooth.blends[channel].derivatives(0.0)[k];
                let rest = if k == 0 {
                    [1.0, -2.0, 0.5, 0.3][channel]
                } else {
                    0.0
                };
                assert_relative_eq!(start_value, rest, epsilon = 1e-12);
            }
        }
    }

    /// The step of issue 20, 0.5 m in x and z in 1 s: the closed-form degree-9 profile (module
    /// doc) at s = 1/2 (half way, at the peak speed 0.5 · 315/128 m/s), its peak acceleration
    /// 4.686 m/s² and snap 311.3 m/s⁴ (found on a fine grid of the closed form), rest at both
    /// ends, derivatives consistent.
    #[test]
    fn smooth_step_is_the_degree_9_rest_to_rest_profile() {
        let step = SmoothStep::new([0.0, 1.0, 0.0], [0.5, 1.0, 0.5], 0.5, 1.0, 0.2);
        let reference = Reference::SmoothStep(step);
        let mid = reference.jet(1.0);
        assert_relative_eq!(mid[CHAIN_OFFSETS[0]], 0.25, epsilon = 1e-12);
        assert_relative_eq!(
            mid[CHAIN_OFFSETS[0] + 1],
            0.5 * 315.0 / 128.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(mid[CHAIN_OFFSETS[2]], 0.25, epsilon = 1e-12);
        assert_eq!(mid[CHAIN_OFFSETS[1]], 1.0);
        assert_eq!(mid[CHAIN_OFFSETS[3]], 0.2);
        let (mut acceleration, mut snap) = (0.0_f64, 0.0_f64);
        for k in 0..=10_000 {
            let jet = reference.jet(0.5 + k as f64 * 1e-4);
            acceleration = acceleration.max(jet[CHAIN_OFFSETS[0] + 2].abs());
            snap = snap.max(jet[CHAIN_OFFSETS[0] + 4].abs());
        }
        assert_relative_eq!(acceleration, 4.686, epsilon = 1e-3);
        assert_relative_eq!(snap, 311.27, epsilon = 1e-2);
        assert_eq!(reference.jet(0.2), constant_jet([0.0, 1.0, 0.0], 0.2));
        assert_eq!(reference.jet(1.5), constant_jet([0.5, 1.0, 0.5], 0.2));
        check_jet_derivatives(&reference, &[0.6, 0.9, 1.2, 1.45]);
    }

    #[test]
    fn paper_step_and_helix_values() {
        let r = Reference::PAPER;
        let before = r.jet(0.1);
        assert_eq!([before[0], before[5], before[10]], [0.0, 0.0, 0.0]);
        let during = r.jet(3.0);
        assert_eq!([during[0], during[5], during[10]], [2.5, 0.0, 4.0]);
        assert_eq!(during[15], core::f64::consts::FRAC_PI_2);
        // As printed, the helix starts at x = R = 5 (the step ended at x̄ = 2.5).
        let start = r.jet(5.0);
        assert_relative_eq!(start[0], 5.0);
        assert_relative_eq!(start[5], 0.0);
        // Quarter turn later (ω τ = π/2 at τ = 1.25 s): x = 0, y = R, z = 4 + 0.25.
        let quarter = r.jet(6.25);
        assert_relative_eq!(quarter[0], 0.0, epsilon = 1e-12);
        assert_relative_eq!(quarter[5], 5.0);
        assert_relative_eq!(quarter[10], 4.25);
        assert_relative_eq!(quarter[15], core::f64::consts::PI);
    }
}
