//! Input disturbances of Section V and optional measurement noise.
//!
//! The paper models external disturbances and parametric uncertainty as world-frame sinusoids of a
//! common frequency, mapped to the inputs through ᵂR_B:
//!
//! ```text
//! du1(t) = e3ᵀ Rᵀ Du1 [sin(Ωt + a1), sin(Ωt + a2), sin(Ωt + a3)]ᵀ     Du1 = 1.4 N,    a = (0, 3, −1)
//! du2(t) = Rᵀ Du2 [sin(Ωt + b1), sin(Ωt + b2), sin(Ωt + b3)]ᵀ         Du2 = 1.41 N m, b = (0.2, −0.25, 0)
//! ```
//! with Ω = 20π rad/s (10 Hz).

use crate::attitude::StageAttitude;
use quadflat::model::Attitude;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The paper's sinusoidal input disturbance (amplitudes, frequency and phases configurable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SinusoidalDisturbance {
    /// Du1 \[N\].
    pub force_amplitude: f64,
    /// Du2 [N m].
    pub moment_amplitude: f64,
    /// Common frequency \[Hz\] (paper: 10, i.e. 20π rad/s).
    pub frequency_hz: f64,
    /// Phases of the three world-frame force components \[rad\] (paper: 0, 3, −1).
    pub force_phases: [f64; 3],
    /// Phases of the three world-frame moment components \[rad\] (paper: 0.2, −0.25, 0).
    pub moment_phases: [f64; 3],
}

impl SinusoidalDisturbance {
    /// The numbers of Section V.
    pub const PAPER: SinusoidalDisturbance = SinusoidalDisturbance {
        force_amplitude: 1.4,
        moment_amplitude: 1.41,
        frequency_hz: 10.0,
        force_phases: [0.0, 3.0, -1.0],
        moment_phases: [0.2, -0.25, 0.0],
    };

    /// Precomputes the phase rotations for fast evaluation, and the rotations by the half and
    /// the full RK4 step `rk4_step` \[s\] for [`DisturbanceEvaluator::rk4_stages`].
    pub fn evaluator(&self, rk4_step: f64) -> DisturbanceEvaluator {
        let phase = |p: [f64; 3], amplitude: f64| {
            p.map(|a| {
                let (s, c) = a.sin_cos();
                (amplitude * s, amplitude * c)
            })
        };
        let omega = core::f64::consts::TAU * self.frequency_hz;
        DisturbanceEvaluator {
            frequency_hz: self.frequency_hz,
            force_phases: phase(self.force_phases, self.force_amplitude),
            moment_phases: phase(self.moment_phases, self.moment_amplitude),
            rk4_step,
            step_rotations: step_rotations(omega, rk4_step),
            reading: DisturbanceReading::AS_PRINTED,
        }
    }
}

/// (sin, cos) of Ω h/2 and of Ω h.
fn step_rotations(omega: f64, h: f64) -> [(f64, f64); 2] {
    [(0.5 * omega * h).sin_cos(), (omega * h).sin_cos()]
}

/// In which frame the disturbance vectors of Section V are expressed (a reading of the paper:
/// "expressed with respect to the world reference frame ... transformed ... using matrix ᵂR_B").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DisturbanceFrame {
    /// As printed: world-frame vectors, rotated into the body frame by Rᵀ of the true attitude.
    #[default]
    World,
    /// The printed vectors taken as body-frame components (no rotation): du1 is the third force
    /// component, du2 the moment vector.
    Body,
}

/// How the disturbance model deviates from the printed one (defaults: as printed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceReading {
    /// Frame of the printed vectors.
    pub frame: DisturbanceFrame,
    /// Per body axis, the factor applied to du2 after the rotation: [1, 1, 1] when Du2 is a
    /// torque [N m] (as printed); the plant's inertia [Ixx, Iyy, Izz] when Du2 is read as an
    /// angular acceleration [rad/s²] (du2 = I Rᵀ Du2 [...]).
    pub moment_scale: [f64; 3],
}

impl DisturbanceReading {
    /// As printed: world frame, Du2 a torque.
    pub const AS_PRINTED: DisturbanceReading = DisturbanceReading {
        frame: DisturbanceFrame::World,
        moment_scale: [1.0; 3],
    };
}

impl Default for DisturbanceReading {
    fn default() -> Self {
        Self::AS_PRINTED
    }
}

/// [`SinusoidalDisturbance`] ready for evaluation in the integrator's inner loop: one
/// `libm::sincos` per time instant, of the phase Ωt reduced to within π/4 of a quarter turn
/// (from frac(f t); the rounding of f t, ~|Ωt|·2⁻⁵³ rad, is the same as that of Ωt), and
/// D sin(Ωt + a) = sin Ωt · D cos a + cos Ωt · D sin a with the amplitudes times the phases'
/// sines and cosines precomputed. The three stage times of an RK4 step share that one `sincos`
/// (see [`DisturbanceEvaluator::rk4_stages`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceEvaluator {
    frequency_hz: f64,
    /// (D sin a, D cos a) per component: amplitude times the phase's sine and cosine.
    force_phases: [(f64, f64); 3],
    moment_phases: [(f64, f64); 3],
    rk4_step: f64,
    step_rotations: [(f64, f64); 2],
    reading: DisturbanceReading,
}

/// The world-frame disturbance force Du1 [sin(Ωt + aᵢ)] and moment Du2 [sin(Ωt + bᵢ)] at one
/// instant, before the rotation into the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldDisturbance {
    /// Force components \[N\].
    pub force: [f64; 3],
    /// Moment components [N m].
    pub moment: [f64; 3],
    /// How the vectors map to the inputs (as printed: world frame, torque).
    pub reading: DisturbanceReading,
}

impl DisturbanceEvaluator {
    /// The same evaluator under another reading of the disturbance model.
    pub fn with_reading(self, reading: DisturbanceReading) -> Self {
        DisturbanceEvaluator { reading, ..self }
    }

    /// The world-frame sinusoids at time `t` (independent of the state, so one evaluation
    /// serves every integrator stage at that time).
    pub fn world(&self, t: f64) -> WorldDisturbance {
        self.world_at_phase(self.phase_sincos(t))
    }

    /// The world-frame sinusoids at the stage times t, t + h/2, t + h of an RK4 step of size
    /// `h`: (sin, cos) of Ωt once, advanced by the angle-addition formulas with the rotations
    /// by Ω h/2 and Ω h (precomputed when `h` is the step given to
    /// [`SinusoidalDisturbance::evaluator`]).
    pub fn rk4_stages(&self, t: f64, h: f64) -> [WorldDisturbance; 3] {
        let (s, c) = self.phase_sincos(t);
        let [(sh, ch), (s1, c1)] = if h == self.rk4_step {
            self.step_rotations
        } else {
            step_rotations(core::f64::consts::TAU * self.frequency_hz, h)
        };
        [
            self.world_at_phase((s, c)),
            self.world_at_phase((s * ch + c * sh, c * ch - s * sh)),
            self.world_at_phase((s * c1 + c * s1, c * c1 - s * s1)),
        ]
    }

    /// (du1, du2) at time `t` for the attitude (φ, θ, ψ) of the state `chi`.
    pub fn evaluate(&self, t: f64, chi: &[f64; 12]) -> (f64, [f64; 3]) {
        self.world(t).inputs(&Attitude::of_state(chi))
    }

    /// (sin Ωt, cos Ωt) from the fraction of a period f t − ⌊f t⌋ ∈ [0, 1): the nearest quarter
    /// turn q/4 is taken out exactly (|fraction − q/4| ≤ 1/8 and q/4 within a factor 2 of the
    /// fraction, so the difference is exact), leaving |r| ≤ π/4, where `libm::sincos` needs no
    /// argument reduction; the quarter turn is a swap and sign change.
    fn phase_sincos(&self, t: f64) -> (f64, f64) {
        let cycles = self.frequency_hz * t;
        let fraction = cycles - cycles.floor();
        // fraction ∈ [0, 1): the truncation is the rounding of 4·fraction, q ∈ 0..=4.
        let quarter = (4.0 * fraction + 0.5) as u8;
        let (s, c) = libm::sincos(core::f64::consts::TAU * (fraction - 0.25 * f64::from(quarter)));
        match quarter % 4 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// The sinusoids for (sin Ωt, cos Ωt) = `(s, c)`.
    fn world_at_phase(&self, (s, c): (f64, f64)) -> WorldDisturbance {
        // D sin(Ωt + a) = sin Ωt · D cos a + cos Ωt · D sin a.
        let wave = |phases: &[(f64, f64); 3]| phases.map(|(dsa, dca)| s * dca + c * dsa);
        WorldDisturbance {
            force: wave(&self.force_phases),
            moment: wave(&self.moment_phases),
            reading: self.reading,
        }
    }
}

impl WorldDisturbance {
    /// (du1, du2) = (e3ᵀ Rᵀ force, Rᵀ moment) at `attitude`: du1 = (R e3) · force needs only
    /// the thrust axis (which the model computes too), du2 the rotation into the body frame.
    /// Under [`DisturbanceFrame::Body`] the vectors are not rotated; du2 is then multiplied by
    /// the reading's `moment_scale` (exactly 1 as printed, so the product is the same bits).
    #[inline]
    pub fn inputs(&self, attitude: &Attitude) -> (f64, [f64; 3]) {
        let f = &self.force;
        let (du1, du2) = match self.reading.frame {
            DisturbanceFrame::World => {
                let axis = attitude.thrust_axis();
                let du1 = axis[0] * f[0] + axis[1] * f[1] + axis[2] * f[2];
                (du1, attitude.to_body(&self.moment))
            }
            DisturbanceFrame::Body => (f[2], self.moment),
        };
        let k = self.reading.moment_scale;
        (du1, [du2[0] * k[0], du2[1] * k[1], du2[2] * k[2]])
    }
}

/// Zero-mean Gaussian noise added to the state the controller measures (not to the plant).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviation per state component χ = [x y z φ θ ψ ẋ ẏ ż p q r] (SI units).
    pub std_dev: [f64; 12],
    /// Seed of the noise generator (ChaCha8: the same seed gives the same sequence everywhere).
    pub seed: u64,
}

/// The running noise generator of one simulation.
#[derive(Clone, Debug)]
pub struct NoiseSource {
    std_dev: [f64; 12],
    rng: ChaCha8Rng,
}

impl NoiseSource {
    /// A fresh generator seeded from `noise.seed`.
    pub fn new(noise: &MeasurementNoise) -> Self {
        NoiseSource {
            std_dev: noise.std_dev,
            rng: ChaCha8Rng::seed_from_u64(noise.seed),
        }
    }

    /// The measured state: `chi` plus one noise draw per component with a non-zero deviation.
    pub fn measure(&mut self, chi: &[f64; 12]) -> [f64; 12] {
        let mut measured = *chi;
        for (value, &sigma) in measured.iter_mut().zip(&self.std_dev) {
            if sigma > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *value += sigma * n;
            }
        }
        measured
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn level_attitude_passes_the_world_sinusoids_through() {
        // With φ = θ = ψ = 0, R = I: du1 is the third world force component and du2 the moments.
        let d = SinusoidalDisturbance::PAPER.evaluator(1e-4);
        let t = 0.0123;
        let (du1, du2) = d.evaluate(t, &[0.0; 12]);
        let w = 20.0 * core::f64::consts::PI * t;
        assert_relative_eq!(du1, 1.4 * (w - 1.0).sin(), epsilon = 1e-12);
        assert_relative_eq!(du2[0], 1.41 * (w + 0.2).sin(), epsilon = 1e-12);
        assert_relative_eq!(du2[1], 1.41 * (w - 0.25).sin(), epsilon = 1e-12);
        assert_relative_eq!(du2[2], 1.41 * w.sin(), epsilon = 1e-12);
    }

    #[test]
    fn the_phase_reduction_matches_the_unreduced_sinusoid_late_in_a_run() {
        // At t = 39.9871 s, Ωt ≈ 2512 rad: both the unreduced argument and f t carry a rounding
        // of ~2512 · 2⁻⁵³ ≈ 3e-13 rad, so with amplitudes ~1.4 they agree to ~1e-12.
        let d = SinusoidalDisturbance::PAPER.evaluator(1e-4);
        let t = 39.9871;
        let (du1, du2) = d.evaluate(t, &[0.0; 12]);
        let w = 20.0 * core::f64::consts::PI * t;
        assert_relative_eq!(du1, 1.4 * (w - 1.0).sin(), epsilon = 1e-11);
        assert_relative_eq!(du2[1], 1.41 * (w - 0.25).sin(), epsilon = 1e-11);
    }

    #[test]
    fn quarter_turn_reduction_matches_sincos_of_the_whole_phase() {
        // 4001 instants over four periods (every quarter turn and its boundaries) and a late
        // stretch: against libm::sincos(2π·fraction). Both round the phase (2π·fraction to
        // ~4e-16 absolute) and the kernels are < 1 ulp: tolerance 2e-15.
        let d = SinusoidalDisturbance::PAPER.evaluator(1e-4);
        let times = (0..=4000).map(|k| f64::from(k) * 1e-4);
        for t in times.chain((0..1000).map(|k| 39.9 + f64::from(k) * 1e-4)) {
            let cycles = 10.0 * t;
            let (s, c) = libm::sincos(core::f64::consts::TAU * (cycles - cycles.floor()));
            let (rs, rc) = d.phase_sincos(t);
            assert!(
                (rs - s).abs() <= 2e-15 && (rc - c).abs() <= 2e-15,
                "t = {t}"
            );
        }
    }

    #[test]
    fn rk4_stages_match_direct_evaluation_at_the_stage_times() {
        // Angle addition vs a direct sin_cos at each stage time: each phase carries the rounding
        // of f t, up to 400 · 2⁻⁵³ cycles ≈ 2.8e-13 rad at t = 40 s, so with amplitudes ~1.4
        // they agree to 2 · 1.4 · 2.8e-13 ≈ 8e-13; tolerance 2e-12. Both for the precomputed
        // step and for another one.
        let d = SinusoidalDisturbance::PAPER.evaluator(1e-4);
        for (t, h) in [
            (0.0, 1e-4),
            (12.34567, 1e-4),
            (39.9999, 1e-4),
            (3.21, 2.5e-3),
        ] {
            let stages = d.rk4_stages(t, h);
            for (stage, time) in stages.iter().zip([t, t + 0.5 * h, t + h]) {
                let direct = d.world(time);
                for (a, b) in stage
                    .force
                    .iter()
                    .chain(&stage.moment)
                    .zip(direct.force.iter().chain(&direct.moment))
                {
                    assert_relative_eq!(*a, *b, epsilon = 2e-12);
                }
            }
        }
    }

    #[test]
    fn yawed_attitude_rotates_the_moment_into_the_body_frame() {
        // ψ = π/2: body x = world y, body y = −world x, so du2 = [w_y, −w_x, w_z].
        let d = SinusoidalDisturbance::PAPER.evaluator(1e-4);
        let t = 0.031;
        let mut chi = [0.0; 12];
        chi[quadflat::maps::layout::chi::PSI] = core::f64::consts::FRAC_PI_2;
        let (_, du2) = d.evaluate(t, &chi);
        let w = 20.0 * core::f64::consts::PI * t;
        assert_relative_eq!(du2[0], 1.41 * (w - 0.25).sin(), epsilon = 1e-12);
        assert_relative_eq!(du2[1], -1.41 * (w + 0.2).sin(), epsilon = 1e-12);
    }

    #[test]
    fn noise_is_reproducible_and_has_the_requested_spread() {
        let noise = MeasurementNoise {
            std_dev: [0.01; 12],
            seed: 7,
        };
        let (mut a, mut b) = (NoiseSource::new(&noise), NoiseSource::new(&noise));
        let n = 20_000;
        let mut sum_sq = 0.0;
        for _ in 0..n {
            let (ma, mb) = (a.measure(&[0.0; 12]), b.measure(&[0.0; 12]));
            assert_eq!(ma, mb);
            sum_sq += ma[0] * ma[0];
        }
        // Sample std of 20 000 draws is within ~1 % of σ (relative s.e. 1/√(2n) = 0.5 %).
        assert_relative_eq!((sum_sq / n as f64).sqrt(), 0.01, max_relative = 0.02);
    }
}
