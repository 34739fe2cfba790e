//! `[sensors]`: what the controller measures, as RotorPy's sensors measure it (issue 16), seeded
//! and bit-reproducible, so every noisy RotorPy result has a Rust twin.
//!
//! - **Motion capture** (RotorPy's `MotionCapture`): position, velocity, attitude and body rates,
//!   each with white noise of a stated one-sided density N, per sample `σ = N √(f/2)` at its
//!   rate f (`rate`, default the controller's 1/Ts); a sample is held (zero-order hold) over the
//!   `1/(f Ts)` controller samples until the next (samples at k ≡ 0 mod that count, the reset's
//!   included). The attitude is perturbed as RotorPy does, by a body-frame rotation vector δφ,
//!   `R̃ = R exp([δφ]×)` (RotorPy: `I + [δφ]×`, orthonormalised; the same to first order), and
//!   read back as the ZXY angles of χ, ψ̃ on the branch nearest ψ.
//! - **Gyro** (`[sensors.gyro]`, optional): the body rates of χ from it instead of the motion
//!   capture, every controller sample: ω + bias + white noise (σ = N √(1/(2 Ts))).
//! - **Accelerometer** (`[sensors.accelerometer]`, optional; RotorPy's `Imu`): the specific force
//!   in the body frame, `Rᵀ (v̇ + g e3) + bias + noise` (σ = N √(1/(2 Ts))), at every controller
//!   sample on the state and applied input of that sample, handed to the controller's estimator
//!   after the sample's step (`quad_controller::Controller::accelerometer`), as RotorPy's loop
//!   hands the estimator its IMU one step old.
//!
//! Draws, in this order, from one ChaCha8 stream seeded with `seed`: per fresh motion-capture
//! sample position (3), velocity (3), attitude (3), body rates (3, unless a gyro); per controller
//! sample the gyro (3), then the accelerometer (3).

use quadflat::maps::layout::chi;
use quadflat::model::rotation;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// An inertial sensor's white noise density N (σ = N √(1/(2 Ts))) and constant bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// N \[unit/√Hz\] (m/s² or rad/s per √Hz).
    pub noise_density: f64,
    /// Constant bias \[m/s², rad/s\] per body axis.
    pub bias: [f64; 3],
}

/// The resolved `[sensors]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorModel {
    /// Seed of the noise stream.
    pub seed: u64,
    /// The motion capture's rate f \[Hz\]; `None`: every controller sample.
    pub rate: Option<f64>,
    /// Noise densities of the motion capture: position \[m/√Hz\], velocity \[m/s/√Hz\],
    /// attitude \[rad/√Hz\], body rates \[rad/s/√Hz\].
    pub position: f64,
    pub velocity: f64,
    pub attitude: f64,
    pub body_rate: f64,
    pub accelerometer: Option<Inertial>,
    pub gyro: Option<Inertial>,
}

impl SensorModel {
    /// RotorPy's `Environment` defaults (position 0.0005, velocity 0.001, attitude 0.0005,
    /// rates 0.0005 per √Hz; no IMU) with `seed`.
    pub const fn rotorpy(seed: u64) -> SensorModel {
        SensorModel {
            seed,
            rate: None,
            position: 5e-4,
            velocity: 1e-3,
            attitude: 5e-4,
            body_rate: 5e-4,
            accelerometer: None,
            gyro: None,
        }
    }

    /// Controller samples per motion-capture sample, if `1/(rate Ts)` is an integer in
    /// 1..=10⁶ (within 1e-9 relative); 1 without a rate.
    pub fn period(&self, sample_time: f64) -> Option<u64> {
        let Some(rate) = self.rate else {
            return Some(1);
        };
        let ratio = 1.0 / (rate * sample_time);
        let m = ratio.round();
        (ratio.is_finite() && (1.0..=1e6).contains(&m) && (ratio - m).abs() <= 1e-9 * m)
            .then_some(m as u64)
    }
}

/// The sensors of one run.
#[derive(Clone, Debug)]
pub struct Sensors {
    model: SensorModel,
    rng: ChaCha8Rng,
    period: u64,
    /// Per-sample σ of position, velocity, attitude, body rates, gyro, accelerometer.
    sigma: [f64; 6],
    /// The controller sample last measured, and its measurement.
    last: Option<(u64, [f64; 12])>,
    /// The held motion-capture sample.
    held: [f64; 12],
}

impl Sensors {
    /// The sensors of `model` for a controller of sample time `sample_time` (a valid pair:
    /// [`SensorModel::period`] is `Some`, checked by the scenario).
    pub fn new(model: &SensorModel, sample_time: f64) -> Sensors {
        let period = model.period(sample_time).unwrap_or(1);
        let mocap = (model.rate.unwrap_or(1.0 / sample_time) / 2.0).sqrt();
        let imu = (0.5 / sample_time).sqrt();
        Sensors {
            model: *model,
            rng: ChaCha8Rng::seed_from_u64(model.seed),
            period,
            sigma: [
                model.position * mocap,
                model.velocity * mocap,
                model.attitude * mocap,
                model.body_rate * mocap,
                model.gyro.map_or(0.0, |g| g.noise_density * imu),
                model.accelerometer.map_or(0.0, |a| a.noise_density * imu),
            ],
            last: None,
            held: [0.0; 12],
        }
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    fn noise3(&mut self, sigma: f64) -> [f64; 3] {
        core::array::from_fn(|_| sigma * self.normal())
    }

    /// What the controller measures at controller sample `k` of the true state `chi` (the same
    /// value when asked twice for one sample: the reset's and the first step's).
    pub fn measure(&mut self, k: u64, chi: &[f64; 12]) -> [f64; 12] {
        if let Some((last, measured)) = self.last {
            if last == k {
                return measured;
            }
        }
        // A fresh motion-capture sample on k ≡ 0 (mod the period), and at the first call.
        if k % self.period == 0 || self.last.is_none() {
            let [sp, sv, sa, sr, _, _] = self.sigma;
            let mut m = *chi;
            for (i, n) in [chi::X, chi::Y, chi::Z].into_iter().zip(self.noise3(sp)) {
                m[i] += n;
            }
            for (i, n) in [chi::X_D1, chi::Y_D1, chi::Z_D1]
                .into_iter()
                .zip(self.noise3(sv))
            {
                m[i] += n;
            }
            let angles = perturbed_attitude(
                [chi[chi::PHI], chi[chi::THETA], chi[chi::PSI]],
                self.noise3(sa),
            );
            [m[chi::PHI], m[chi::THETA], m[chi::PSI]] = angles;
            if self.model.gyro.is_none() {
                for (i, n) in [chi::P, chi::Q, chi::R].into_iter().zip(self.noise3(sr)) {
                    m[i] += n;
                }
            }
            self.held = m;
        }
        let mut measured = self.held;
        if let Some(g) = self.model.gyro {
            let noise = self.noise3(self.sigma[4]);
            for (c, i) in [chi::P, chi::Q, chi::R].into_iter().enumerate() {
                measured[i] = chi[i] + g.bias[c] + noise[c];
            }
        }
        self.last = Some((k, measured));
        measured
    }

    /// The accelerometer's sample for a true specific force `f` \[m/s²\] (body frame), if there
    /// is an accelerometer.
    pub fn accelerometer(&mut self, f: &[f64; 3]) -> Option<[f64; 3]> {
        let a = self.model.accelerometer?;
        let noise = self.noise3(self.sigma[5]);
        Some(core::array::from_fn(|i| f[i] + a.bias[i] + noise[i]))
    }

    /// Whether there is an accelerometer.
    pub fn has_accelerometer(&self) -> bool {
        self.model.accelerometer.is_some()
    }
}

/// ZXY angles (φ, θ, ψ) of `R exp([δφ]×)`, R = Rz(ψ) Rx(φ) Ry(θ); ψ̃ on the branch nearest ψ.
fn perturbed_attitude(angles: [f64; 3], delta: [f64; 3]) -> [f64; 3] {
    let r = rotation(angles[0], angles[1], angles[2]);
    let e = exponential(delta);
    let m: [[f64; 3]; 3] =
        core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|l| r[i][l] * e[l][j]).sum()));
    let phi = m[2][1].atan2(m[2][0].hypot(m[2][2]));
    let theta = (-m[2][0]).atan2(m[2][2]);
    let psi = (-m[0][1]).atan2(m[1][1]);
    let wrapped = (psi - angles[2] + core::f64::consts::PI).rem_euclid(core::f64::consts::TAU)
        - core::f64::consts::PI;
    [phi, theta, angles[2] + wrapped]
}

/// exp([w]×) (Rodrigues).
fn exponential(w: [f64; 3]) -> [[f64; 3]; 3] {
    let angle = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let (a, b) = if angle < 1e-8 {
        (1.0 - angle * angle / 6.0, 0.5 - angle * angle / 24.0)
    } else {
        (angle.sin() / angle, (1.0 - angle.cos()) / (angle * angle))
    };
    let k = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
            f64::from(u8::from(i == j)) + a * k[i][j] + b * k2
        })
    })
}

/// The specific force `Rᵀ (v̇ + g e3)` \[m/s²\] in the body frame of a state `chi` with the
/// world-frame acceleration `acceleration` (the accelerometer's true reading).
pub fn specific_force(chi: &[f64; 12], acceleration: &[f64; 3], gravity: f64) -> [f64; 3] {
    let r = rotation(chi[chi::PHI], chi[chi::THETA], chi[chi::PSI]);
    let world = [acceleration[0], acceleration[1], acceleration[2] + gravity];
    core::array::from_fn(|j| r[0][j] * world[0] + r[1][j] * world[1] + r[2][j] * world[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per-sample σ = N √(f/2) (RotorPy's), held samples, one draw per fresh sample, and the
    /// same sequence for the same seed.
    #[test]
    fn noise_levels_holds_and_reproducibility() {
        let mut model = SensorModel::rotorpy(5);
        model.rate = Some(100.0);
        let ts = 1e-3;
        let (mut a, mut b) = (Sensors::new(&model, ts), Sensors::new(&model, ts));
        let chi = [0.0; 12];
        let (mut sum, mut n) = (0.0, 0.0);
        let mut previous = a.measure(0, &chi);
        assert_eq!(previous, a.measure(0, &chi)); // the reset's and the first step's sample
        assert_eq!(previous, b.measure(0, &chi));
        for k in 1..200_000 {
            let m = a.measure(k, &chi);
            assert_eq!(m, b.measure(k, &chi));
            if k % 10 != 0 {
                assert_eq!(m, previous, "held at sample {k}");
            } else {
                sum += m[chi::X] * m[chi::X];
                n += 1.0;
            }
            previous = m;
        }
        // 5e-4 √(100/2) = 3.54 mm (20 000 samples: relative s.e. 0.5 %).
        let sigma = (sum / n).sqrt();
        assert!(
            (sigma / (5e-4 * 50f64.sqrt()) - 1.0).abs() < 0.02,
            "{sigma}"
        );
    }

    /// The attitude noise is a body-frame rotation: small, and the angles of a zero perturbation
    /// are the true ones (ψ near ±π stays on the branch of the true ψ).
    #[test]
    fn attitude_perturbation() {
        let angles = [0.3, -0.2, 3.1];
        let same = perturbed_attitude(angles, [0.0; 3]);
        for (a, b) in same.iter().zip(angles) {
            assert!((a - b).abs() < 1e-12, "{same:?}");
        }
        let p = perturbed_attitude(angles, [0.0, 0.0, 0.1]);
        assert!((p[2] - angles[2]).abs() < 0.2, "{p:?}");
        // A rotation about body z by 0.1 at zero tilt is a yaw change of 0.1.
        let level = perturbed_attitude([0.0, 0.0, 0.0], [0.0, 0.0, 0.1]);
        assert!(
            (level[2] - 0.1).abs() < 1e-12 && level[0].abs() < 1e-12,
            "{level:?}"
        );
    }

    /// At hover the accelerometer reads +g along body z; tilted, gravity's components appear.
    #[test]
    fn specific_force_at_hover_and_tilted() {
        let level = specific_force(&[0.0; 12], &[0.0; 3], 9.81);
        assert_eq!(level, [0.0, 0.0, 9.81]);
        let mut chi = [0.0; 12];
        chi[chi::THETA] = 0.1;
        let f = specific_force(&chi, &[0.0; 3], 9.81);
        // Pitch θ about body y: Rᵀ g e3 = g (−sin θ, 0, cos θ) (the third row of R).
        assert!((f[0] + 9.81 * 0.1f64.sin()).abs() < 1e-12, "{f:?}");
        assert!((f[2] - 9.81 * 0.1f64.cos()).abs() < 1e-12, "{f:?}");
    }
}
