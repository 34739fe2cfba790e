//! State and disturbance estimator for the sliding variables (issue 16): a Kalman filter per
//! position axis on the controller's own model, fed by a motion-capture measurement of position
//! (and velocity) and, when there is one, by an accelerometer.
//!
//! # Why
//!
//! The sliding variables of Eq. (9) need s … s⃛ of each position channel. Levant's
//! differentiator on the measured position gets them from the measurement alone and diverges on
//! motion-capture noise (docs/ROTORPY_DESIGN.md); the model-based ones (`state_to_flat` at the
//! measured state) are immune to noise but blind to whatever the model misses (wind, drag left
//! over, the motor lag), which becomes a bias of s̈ that no 4-SMC rejects. Here the model's
//! acceleration is the *known input* of a filter whose state carries the *unknown* part, so
//!
//! ```text
//! s = p̂ − x*,   ṡ = v̂ − ẋ*,   s̈ = a + d̂ − ẍ*,   s⃛ = j + r̂ − x⃛*          (E0)
//! ```
//!
//! with `a`, `j` the model's acceleration and jerk at the estimated state (`state_to_flat` /
//! `drag_state_to_flat` at χ with p̂, v̂ in place of the measured position and velocity) and
//! d̂, r̂ the estimated disturbance acceleration and its rate. Nothing differentiates the
//! measured position.
//!
//! # Model (per axis x, y, z)
//!
//! ```text
//! ṗ = v,   v̇ = a(t) + d + n_a,   ḋ = r,   ṙ = w                                (E1)
//! ```
//!
//! `a(t) = a_k + j_k (t − t_k)` over the sample [t_k, t_k + h) (h = Ts), from the model at
//! sample k (with the motors' lag, (E9)); `n_a` is the error of `a` from the measured attitude
//! (below); `d` is everything the model misses, with rate `r`; `w` is white noise of density q
//! driving `r` (d an integrated random walk: the continuous Wiener-process acceleration model of
//! Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to Tracking and Navigation*,
//! 2001, §6.2.3, one order up). Exact over a sample, with X = [p, v, d, r]ᵀ:
//!
//! ```text
//! X_{k+1} = Φ X_k + b_a a_k + b_j j_k + noise                                   (E2)
//! Φ = [[1, h, h²/2, h³/6], [0, 1, h, h²/2], [0, 0, 1, h], [0, 0, 0, 1]]
//! b_a = [h²/2, h, 0, 0]ᵀ,  b_j = [h³/6, h²/2, 0, 0]ᵀ
//! ```
//!
//! The three axes share Φ, b and, with isotropic noise (below), the covariance: one covariance
//! recursion serves all three state vectors.
//!
//! # Noise: from the sensors' stated densities and one physical bound
//!
//! A sensor of (one-sided) noise density N sampled at f_s gives white samples of standard
//! deviation `σ = N √(f_s / 2)` (RotorPy's `MotionCapture` and `Imu`; [`SensorNoise`]):
//!
//! ```text
//! σ_p = N_p √(f_m/2),  σ_v = N_v √(f_m/2),  σ_θ = N_θ √(f_m/2),  σ_f = N_f √(f_i/2)   (E3)
//! ```
//!
//! (f_m the motion capture's rate, f_i the accelerometer's). The process noise over a sample is
//!
//! ```text
//! Q = q ∫₀ʰ Φ(τ) e4 e4ᵀ Φ(τ)ᵀ dτ + m (g σ_θ)² b_a b_aᵀ                            (E4)
//! (q ∫…)_ij = q h^(7−i−j) / ((3−i)! (3−j)! (7−i−j)),   i, j = 0..3
//! ```
//!
//! - **Model acceleration** (second term): `a` uses the measured attitude R̃; an attitude error
//!   δφ moves the thrust direction by `(ξ/m) R (δφ × e3)`, i.e. `|n_a| ≈ g σ_θ` near hover on
//!   the horizontal axes (taken for all three: conservative on z). The measured attitude is held
//!   for the m = `1/(f_m h)` controller samples between two motion-capture samples, so its error
//!   acts coherently over them: the factor m makes the white noise of (E4) add the same variance
//!   to v over the hold.
//! - **Disturbance** (first term): q, [`EstimatorConfig::disturbance_density`], is *derived*
//!   (E10, [`disturbance_density`]) from one physical bound and the sensors' densities, never
//!   tuned: U, a bound of the disturbance's |d̈| (the design rule's `unmodelled_snap`, the snap
//!   the model does not predict: `|x⁗ − v| ≤ U`, the same bound the model-aided differentiator
//!   uses as its L). The sliding law is most sensitive to s⃛ = j + r̂ (its weight is highest in
//!   the law's homogeneity), so q minimises the worst-case error of r̂:
//!
//!   ```text
//!   q* = argmin_q  U · max_t |e_r(t; q)| + 3 σ_r(q)                                  (E10)
//!   ```
//!
//!   with `e_r` the error of r̂ when d̈ switches to 1 and stays there (the lag of the filter
//!   behind a disturbance at the bound) and σ_r the standard deviation of r̂ from the
//!   measurement noise alone (the filter's noise), both of the steady-state recursion (E7) with
//!   the motion capture only; the search runs over q on a grid of quarter decades
//!   (10⁻³ … 10⁶ (m/s⁴)²/Hz, 37 points). For RotorPy's default motion capture at 1 kHz and
//!   U = 20 m/s⁴ it gives q = 10 (r̂'s worst error 2.8 m/s³ lag + 1.4 m/s³ noise); smaller q lags
//!   more, larger q is noisier.
//!
//! # Measurements
//!
//! ```text
//! y_p = p + ε_p,   y_v = v + ε_v          on samples k ≡ 0 (mod m) after the reset     (E5)
//! y_d = R̃_{k−1} f̃_{k−1} − g e3 − a_{k−1} = d_{k−1} + ε_f                                  (E6)
//! ```
//!
//! (E6) is the accelerometer (the INDI idea: Smeur, Chu & de Croon, JGCD 2016; Tal & Karaman,
//! IEEE T-CST 2021): f̃ is the measured specific force in the body frame, `R f = a_true + g e3`,
//! and `a = (ξ/m) R̃ e3 − g e3 − R̃ D R̃ᵀ v̂` uses the *same* measured attitude, so the thrust term
//! cancels: `y_d − d = ((T − ξ)/m)(R̃ − R) e3 + (R̃ Rᵀ − I) δ + …` is of order σ_θ times the
//! (small) disturbance itself, and y_d measures d with the accelerometer's noise σ_f (rotated,
//! isotropic for an isotropic sensor). A sample is taken at the previous controller sample
//! (RotorPy hands the estimator the IMU one step old): it updates the estimate at k − 1 before
//! the prediction to k, with the attitude and the model acceleration stored at k − 1 — exact,
//! not a delayed update.
//!
//! # The motors' lag in the known input
//!
//! The model's thrust is the command ξ; the motors deliver it with a first-order lag τ_m
//! ([`EstimatorConfig::motor_time_constant`], RotorPy's `tau_m`). Left in d, the difference
//! `(T − ξ)/m b3` moves as fast as the command and d̂ lags it (on the Crazyflie's 72 ms motors a
//! 1-Hz limit cycle in z, measured); so the known input uses the lagged thrust
//!
//! ```text
//! T̂' = (ξ − T̂)/τ_m  (exact over a sample for ξ(t) = ξ_k + ξ̇_k t),                         (E9)
//! a = ẍ_z + (T̂ − ξ)/m b3,   j = x⃛_z + ((ξ − T̂)/τ_m − ξ̇)/m b3 + (T̂ − ξ)/m ḃ3
//! ```
//!
//! with ẍ_z, x⃛_z the flat state's (the model with ξ) and the thrust direction from it: with
//! `D = diag(d_xy, d_xy, d_z)`, `w = ẍ_z + g e3 + d_xy v = (ξ/m − (d_z − d_xy) b3·v) b3`, so
//! `b3 = w/|w|` and `ḃ3 = (ẇ − (ẇ·b3) b3)/|w|` (no trigonometry). s̈ and s⃛ of (E0) use this
//! a and j: the sliding variables are those of the thrust the vehicle has, as a differentiator of
//! the measured motion would see them.
//!
//! # Recursion (each step k ≥ 1 after the reset)
//!
//! ```text
//! accelerometer sample pending:  K = P e3 / (P_33 + σ_f²),  X += K (y_d − d̂),  P −= K e3ᵀ P    (E7)
//! predict:                        X = Φ X + b_a a_{k−1} + b_j j_{k−1},  P = Φ P Φᵀ + Q
//! fresh motion capture:           the same scalar update with y_p (index 1), then y_v (index 2)
//! ```
//!
//! Scalar updates in sequence are the joint update since the noises are independent.
//!
//! **Measurement noise estimated online** (covariance matching, Mehra 1972 / Sage–Husa): the
//! innovation ν of a sensor has the variance `S = P⁻_ii + σ²` if σ² is its noise, so each
//! sample's `ν² − P⁻_ii` (ν² averaged over the three axes) is an unbiased sample of σ² whatever
//! P⁻ is at that sample, of variance 2S²/3; they are averaged with the weights w = (σ²/S)² (the
//! information of a sample on σ², relative to a sample with P⁻ = 0, at the stated σ²: in (0, 1],
//! and not a function of the estimate itself), forgotten at the rate β = [`ADAPTATION`]:
//!
//! ```text
//! W_k = (1 − β) W_{k−1} + w_k,   σ̃²_k = σ̃²_{k−1} + (w_k / W_k) (ν_k² − P⁻_ii − σ̃²_{k−1})
//! σ̂² = clamp(σ̃²,  FLOOR σ²,  σ²)                                                      (E11)
//! ```
//!
//! and at the reset σ̃² = σ², W = (σ²/(P∞_ii + σ²))²/β (the stated noise, worth 1/β samples of the
//! stationary filter). With P⁻ constant (the steady state) the weights are equal and this is the
//! running mean of ν² − P⁻_ii with weight β per sample. They matter when P⁻ is not stationary:
//! after the reset's disturbance prior (E8) P⁻_ii is large for the first samples, and a mean of ν²
//! over the past minus the current P⁻_ii (the form before, from a stationary ⟨ν²⟩) fell below zero
//! there: σ̂² at the floor, the noisy measurement taken as exact (at 500 Hz with σ_d0 = g the first
//! P⁻_vv holds h²g² = 3.8e-4 m²/s², above σ_v² = 2.5e-4: d̂ = 12 m/s² after the first sample, and
//! the f32 closed-loop table's 500-Hz Crazyflie step 188 mm RMS in z). An unweighted mean of ν² −
//! P⁻_ii, whose first samples (P⁻ holding the prior) count as much as the stationary ones, was
//! measured too: 11.6 mm on that flight, but 29.7 and 219 mm with the 100-Hz motion capture without
//! and with the accelerometer.
//!
//! σ̂² is used in place of σ² in (E7): the stated density is an upper bound (the estimator never
//! assumes a sensor noisier than stated), and a sensor quieter than stated — the simulator's true
//! state, the extreme case — is trusted accordingly, so the filter's bandwidth rises where the
//! measurements allow it (on the true state to that of a differentiator of the exact states).
//! β = 0.01 averages about 2/β · 3 = 600 squared innovations (relative accuracy of σ̂² ≈ 6 %).
//! The process noise (E4) stays as derived. The
//! **reset** is the first measurement: X = [y_p, y_v, 0, 0] with P the covariance of that X's
//! errors (E8): on p and v the measurement's noise σ_p², σ_v² (p̂ and v̂ are that measurement),
//! uncorrelated with d and r, whose block is P∞'s with σ_d0² added to d's variance; P∞ the
//! posterior covariance of the recursion's periodic steady state without accelerometer (computed in
//! [`Filter::new`] by iterating (E7) from a diffuse prior), which the filter then approaches (a
//! velocity not measured keeps P∞'s row). σ_d0 ([`EstimatorConfig::initial_disturbance`], default
//! g) is the disturbance's uncertainty at the reset: d̂ = 0 there is a guess, not the stationary
//! filter's estimate (a vehicle started at speed carries its rotor drag, 0.6 m/s² on the Crazyflie
//! at 2.5 m/s; with σ_d0 = 0 the filter learns it at the bandwidth of |d̈| ≤ U, and its start error
//! dominated the Crazyflie's RMS, docs/ESTIMATOR.md). With P∞ on p and v as well (the reset before
//! this one; at 500 Hz P∞_pp = 2.5e-7 m² against σ_p² = 6.3e-5, P∞_vv = 1.5e-5 m²/s²
//! against σ_v² = 2.5e-4) the filter, sure of p̂ and v̂ and unsure of d̂, read the noise between
//! the first velocity samples as a disturbance: d̂'s errors 1.6 to 2.2 times its own σ over the
//! first 0.2 s (tested), the f32 closed-loop table's 500-Hz Crazyflie step 11.5 mm RMS in z (3.5 mm
//! with this reset, 7.0 with σ_d0 = 0). The step at the reset's sample neither predicts nor updates
//! (its measurement is the reset's).
//!
//! `no_std`, no allocation, fixed cost per step (one 4 × 4 covariance recursion shared by the
//! axes, three state vectors).
//!
//! # Scalar
//!
//! The per-sample code — the prediction and the scalar updates (E7), the online noise estimate
//! (E11), the lag (E9), the accelerometer's rotation (E6) — is generic over the controller's
//! [`Real`]: `Controller<f64>` and `Controller<f32>` run the same recursion, each in its own
//! scalar, and the `f64` one computes bit for bit what it computed before it was generic (the
//! rotation is `quadflat::model::rotation`'s products in its order, checked). What is computed
//! once from the configuration — Φ's entries, Q (E4), the variances (E3), P∞ (E8), the lag's
//! decay, q itself (E10) — is computed in `f64` and rounded once ([`Filter::new`]), so the
//! `f32` controller does no `f64` arithmetic and holds no `f64`
//! field (on a Cortex-M4F every `f64` operation is a software routine): in `f32` its constants
//! take 196 B and its state 208 B (half their `f64` sizes, 392 and 416 B), both in the storage
//! the controller's differentiators or observers take with the other sources (one derivative
//! source at a time).
//!
//! **The covariance recursion in single precision** is the conventional one, measured rather
//! than replaced: the loss of positive definiteness is the known weak point of the conventional
//! form in `f32` (the remedies: Joseph's form, a square-root or UD factorisation), and a
//! stationary gain computed once is not an option, (E11) making the filter time-varying. The
//! recursion writes one triangle and mirrors it, so P is symmetric bit for bit in both scalars.
//! Over 600 s at 100, 500 and 1000 Hz, the motion capture every sample or at 100 Hz, with and
//! without accelerometer, at the stated noise and at (E11)'s floor (10⁻⁶ σ² from the first
//! sample on: measurements 10⁶ times more precise than P∞ assumed, the stiffest case), the `f32`
//! P stays positive definite — its smallest Cholesky pivot at least 1.0e-2 of its diagonal
//! entry, as the `f64` one's — and within 1.9e-5 of the `f64` P relative to its scale
//! (`|ΔP_ij| / √(P_ii P_jj)`) at the stated noise; at the floor within 1.8e-2 over the first
//! 10 s (the first updates cancel P⁻_ii against P⁻_ii²/(P⁻_ii + σ²) with P⁻_ii/σ² ≈ 10⁵, losing
//! about ε₃₂ · 10⁵ of it) and 3.5e-4 after them (the test
//! `the_f32_covariance_recursion_stays_positive_definite_and_near_the_f64_one`). So the form
//! stays: a Joseph or factored update would change the `f64` results (the stored studies'),
//! for no loss measured here.
//!
//! **Where `f32` does lose** is the position estimate on exact measurements. p̂ is held to
//! `f32`'s spacing (4.8e-7 m at 4 to 8 m), and the prediction adds v̂ h, h²/2 (a + d̂) and
//! h³/6 (j + r̂) to it as three roundings (the last, ~1e-10 m, below the spacing). Through a
//! motion capture's noise this is nothing (the `f32` and `f64` estimates within 0.7 % of each
//! other: `the_f32_estimator_follows_a_disturbance_as_the_f64_one`); on exact measurements, with
//! (E11) at its floor, the velocity is trusted more than the position (position gain ~2e-3 per
//! sample) and p̂ integrates v̂ through those roundings: 2.7e-5 m off at 3 to 5 m in `f32`
//! (4e-10 m in `f64`). Summing the increment before adding it to p̂ cuts that about 3× (measured)
//! but changes the `f64` bits, so it is not done. In closed loop (BENCHMARKS.md, "f32
//! controller in closed loop", "With the estimator") the `f32` controller flies the flights on
//! `[sensors]` within 1 % of the `f64` one's RMS errors (issue 17's goal); on the true state the
//! `f64` loop holds the exact hover it starts in to the bit while the `f32` roundings start the
//! laws' limit cycle, so the two chatter in different cycles (`paper/tests/f32_controller.rs`
//! checks both).
//!
//! `U` defaults to 20 m/s⁴ ([`crate::DesignRule::DEFAULT`]'s `unmodelled_snap`); the
//! `[controller]` table names these settings `controller.estimator.*` (`schema`).

use crate::config::ConfigError;
use crate::real::Real;

/// What the estimator assumes of the sensors: their noise densities and rates (RotorPy's
/// `mocap_params` and `Imu` parameters, or a datasheet's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Position noise density N_p \[m/√Hz\] of the motion capture (one-sided: σ_p = N_p √(f_m/2)).
    pub position_noise_density: f64,
    /// Velocity noise density N_v \[m/s/√Hz\]; `None`: the velocity is not measured (the measured
    /// state's velocity is then used at the reset only).
    pub velocity_noise_density: Option<f64>,
    /// Attitude noise density N_θ \[rad/√Hz\] of the measured attitude (enters as the model
    /// acceleration's noise, (E4)).
    pub attitude_noise_density: f64,
    /// f_m \[Hz\]: the motion capture's sample rate, `None`: every controller sample (1/Ts). A
    /// fresh position (and velocity) every `1/(f_m Ts)` controller samples (an integer), counted
    /// from the reset; in between the measured state is a held sample and the estimator only
    /// predicts.
    pub measurement_rate: Option<f64>,
    /// The accelerometer, if one is fed ([`crate::Controller::accelerometer`]).
    pub accelerometer: Option<AccelerometerConfig>,
}

impl SensorNoise {
    /// RotorPy's `Environment` defaults (its `MotionCapture`: position 0.0005 m/√Hz, velocity
    /// 0.001 m/s/√Hz, attitude 0.0005 rad/√Hz; its `Imu`: 0.038² m/s²/√Hz, as RotorPy writes
    /// it), both sampled every controller sample.
    pub const ROTORPY: SensorNoise = SensorNoise {
        position_noise_density: 5e-4,
        velocity_noise_density: Some(1e-3),
        attitude_noise_density: 5e-4,
        measurement_rate: None,
        accelerometer: Some(AccelerometerConfig {
            noise_density: 0.038 * 0.038,
            rate: None,
        }),
    };
}

/// An accelerometer: white noise of density N_f \[m/s²/√Hz\] sampled at `rate` \[Hz\] (`None`:
/// every controller sample).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelerometerConfig {
    pub noise_density: f64,
    pub rate: Option<f64>,
}

/// The sensors the estimator fuses, the one physical bound of the disturbance model, and the
/// motors' lag of the model's thrust.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    pub sensors: SensorNoise,
    /// q \[(m/s⁴)²/Hz\]: the density of the white noise driving the disturbance's rate (E1, E4),
    /// derived by [`disturbance_density`] from a bound of |d̈| (E10).
    pub disturbance_density: f64,
    /// τ_m \[s\]: the motors' first-order lag of the thrust behind the command ξ (E9); 0: none.
    pub motor_time_constant: f64,
    /// σ_d0 \[m/s²\]: the disturbance's standard deviation at the reset (E8); 0: P∞'s alone.
    pub initial_disturbance: f64,
}

impl EstimatorConfig {
    /// f_m \[Hz\] (1/Ts unless the sensors say otherwise).
    pub fn measurement_rate(&self, sample_time: f64) -> f64 {
        self.sensors.measurement_rate.unwrap_or(1.0 / sample_time)
    }

    /// Controller samples per motion-capture sample, m = 1/(f_m Ts), if it is an integer in
    /// 1..=10⁶ (within 1e-9 relative).
    pub fn period(&self, sample_time: f64) -> Option<u32> {
        let ratio = 1.0 / (self.measurement_rate(sample_time) * sample_time);
        let m = libm::round(ratio);
        (ratio.is_finite() && (1.0..=1e6).contains(&m) && libm::fabs(ratio - m) <= 1e-9 * m)
            .then_some(m as u32)
    }

    /// Checks every field (named `estimator.*`, as the scenario schema's keys).
    pub fn validate(&self, sample_time: f64) -> Result<(), ConfigError> {
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::InvalidValue {
                    field,
                    value,
                    expected: "a finite value > 0",
                })
            }
        };
        let s = &self.sensors;
        positive("estimator.position_noise_density", s.position_noise_density)?;
        if let Some(v) = s.velocity_noise_density {
            positive("estimator.velocity_noise_density", v)?;
        }
        positive("estimator.attitude_noise_density", s.attitude_noise_density)?;
        if let Some(rate) = s.measurement_rate {
            positive("estimator.measurement_rate", rate)?;
            if self.period(sample_time).is_none() {
                return Err(ConfigError::InvalidValue {
                    field: "estimator.measurement_rate",
                    value: rate,
                    expected: "1/(n sample_time) for an integer n in 1..=1e6",
                });
            }
        }
        if let Some(a) = &s.accelerometer {
            positive("estimator.accelerometer_noise_density", a.noise_density)?;
            if let Some(rate) = a.rate {
                positive("estimator.accelerometer_rate", rate)?;
            }
        }
        positive("estimator.disturbance_density", self.disturbance_density)?;
        let non_negative = |field: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::InvalidValue {
                    field,
                    value,
                    expected: "a finite value >= 0",
                })
            }
        };
        non_negative("estimator.initial_disturbance", self.initial_disturbance)?;
        non_negative("estimator.motor_time_constant", self.motor_time_constant)
    }
}

/// A symmetric 4 × 4 matrix, stored in full (the recursion writes both triangles).
type Matrix<R = f64> = [[R; 4]; 4];

/// The upper triangle's (i, j ≥ i), row by row.
const UPPER: [(usize, usize); 10] = [
    (0, 0),
    (0, 1),
    (0, 2),
    (0, 3),
    (1, 1),
    (1, 2),
    (1, 3),
    (2, 2),
    (2, 3),
    (3, 3),
];

/// Index of the disturbance d in X = [p, v, d, r] (the accelerometer's row).
const DISTURBANCE: usize = 2;

/// The filter's constants: (E2)–(E4) for one sample time, and P∞ (E8), in the scalar `R` the
/// recursion runs in (computed in `f64` and rounded once by [`Filter::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter<R = f64> {
    /// 1, h, h²/2, h³/6 (Φ's entries, b_a, b_j).
    taylor: [R; 4],
    /// Q of (E4).
    process: Matrix<R>,
    /// σ_p², σ_v² (None: no velocity measurement), σ_f² (None: no accelerometer).
    position_variance: R,
    velocity_variance: Option<R>,
    accelerometer_variance: Option<R>,
    /// m of (E5).
    period: u32,
    /// P∞ (E8), and σ_d0² added to its d entry at a reset.
    initial: Matrix<R>,
    initial_disturbance_variance: R,
    /// g of (E6).
    gravity: R,
    /// m and d_xy of the model (E9).
    mass: R,
    drag_horizontal: R,
    /// (τ_m, e^(−h/τ_m)) of (E9), with a lag.
    lag: Option<(R, R)>,
}

impl<R: Real> Filter<R> {
    /// The constants for a valid `config` (see [`EstimatorConfig::validate`]), sample time
    /// `h`, the model's gravity, mass and horizontal rotor drag d_xy (0 for model (1)):
    /// computed in `f64` and rounded to `R` once (exact for `f64`), what the recursion of a
    /// `Controller<R>` reads.
    pub fn new(
        config: &EstimatorConfig,
        h: f64,
        gravity: f64,
        mass: f64,
        drag_horizontal: f64,
    ) -> Filter<R> {
        Filter::new_into(config, h, [gravity, mass, drag_horizontal], |filter| filter)
    }

    /// [`Filter::new`] with the model's `[g, m, d_xy]`, handed to `into` in the frame that
    /// rounds it: a caller that moves it into a larger value (the controller's derivative
    /// source) builds that value there, not in a temporary of its own frame, above P∞'s
    /// recursion.
    ///
    /// For the microcontroller's stack (in software `f64`, P∞'s recursion is the deepest of
    /// the controller's construction), in three steps that are not inlined: the `f64` constants
    /// P∞ needs ([`Recursion::new`]), P∞ from them, and the rounded constants
    /// ([`Filter::rounded`]); while P∞ runs, the frames above it hold its constants and P, and
    /// its own, the previous period's P.
    #[inline(always)]
    pub(crate) fn new_into<T>(
        config: &EstimatorConfig,
        h: f64,
        model: [f64; 3],
        into: impl FnOnce(Filter<R>) -> T,
    ) -> T {
        let recursion = Recursion::new(config, h, model[0]);
        let mut initial = [[0.0; 4]; 4];
        recursion.stationary_covariance(&mut initial, model[0]);
        Filter::rounded(&recursion, &initial, config, h, model, into)
    }

    /// `into` of the filter of `recursion`'s constants and P∞ `initial`, its other constants
    /// from `config` and `h`, and the model's `[g, m, d_xy]`, each rounded to `R`.
    #[inline(never)]
    fn rounded<T>(
        recursion: &Recursion,
        initial: &Matrix,
        config: &EstimatorConfig,
        h: f64,
        [gravity, mass, drag_horizontal]: [f64; 3],
        into: impl FnOnce(Filter<R>) -> T,
    ) -> T {
        let mut filter = Filter {
            taylor: recursion.taylor.map(R::from_f64),
            process: [[R::ZERO; 4]; 4],
            position_variance: R::from_f64(recursion.position_variance),
            velocity_variance: recursion.velocity_variance.map(R::from_f64),
            accelerometer_variance: config
                .sensors
                .accelerometer
                .map(|a| R::from_f64(per_sample(a.noise_density, a.rate.unwrap_or(1.0 / h)))),
            period: recursion.period,
            initial: [[R::ZERO; 4]; 4],
            initial_disturbance_variance: R::from_f64(
                config.initial_disturbance * config.initial_disturbance,
            ),
            gravity: R::from_f64(gravity),
            mass: R::from_f64(mass),
            drag_horizontal: R::from_f64(drag_horizontal),
            lag: (config.motor_time_constant > 0.0).then(|| {
                let tau = config.motor_time_constant;
                (R::from_f64(tau), R::from_f64(libm::exp(-h / tau)))
            }),
        };
        // Entry by entry into place (rounded as whole matrices, the sixteen values of each were
        // held before they were stored: on the microcontroller, 96 B of stack more).
        for (to, from) in [
            (&mut filter.process, &recursion.process),
            (&mut filter.initial, initial),
        ] {
            for (x, &y) in to.as_flattened_mut().iter_mut().zip(from.as_flattened()) {
                *x = R::from_f64(y);
            }
        }
        into(filter)
    }
}

/// The variance of the white samples of a sensor of (one-sided) noise density `density`
/// sampled at `rate` (E3): σ² with σ = N √(f_s/2).
fn per_sample(density: f64, rate: f64) -> f64 {
    let s = density * libm::sqrt(0.5 * rate);
    s * s
}

/// The `f64` constants of the covariance recursion without accelerometer (E2–E4, E7), from
/// which [`Filter::new`] computes P∞ (E8) before it rounds them.
struct Recursion {
    /// 1, h, h²/2, h³/6.
    taylor: [f64; 4],
    /// Q of (E4).
    process: Matrix,
    /// σ_p², σ_v² (None: no velocity measurement).
    position_variance: f64,
    velocity_variance: Option<f64>,
    /// m of (E5).
    period: u32,
}

impl Recursion {
    /// The constants for a valid `config`, sample time `h` and gravity `gravity`. Not inlined:
    /// its temporaries (in software `f64`, many) stay out of the frame P∞'s recursion runs
    /// below ([`Filter::new_into`]'s caller's).
    #[inline(never)]
    fn new(config: &EstimatorConfig, h: f64, gravity: f64) -> Recursion {
        let period = config.period(h).unwrap_or(1);
        let m = config.measurement_rate(h);
        let sensors = &config.sensors;
        let attitude = gravity * gravity * per_sample(sensors.attitude_noise_density, m);
        let input = f64::from(period) * attitude;
        let b_a = [0.5 * h * h, h, 0.0, 0.0];
        // (E4): q h^(7−i−j) / ((3−i)! (3−j)! (7−i−j)) + m (g σ_θ)² b_a,i b_a,j.
        const FACTORIAL: [f64; 4] = [1.0, 1.0, 2.0, 6.0];
        let q = config.disturbance_density;
        let mut process = [[0.0; 4]; 4];
        for (i, row) in process.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate() {
                let n = 7 - i - j;
                let mut power = 1.0;
                for _ in 0..n {
                    power *= h;
                }
                *entry = q * power / (FACTORIAL[3 - i] * FACTORIAL[3 - j] * n as f64)
                    + input * b_a[i] * b_a[j];
            }
        }
        Recursion {
            taylor: [1.0, h, 0.5 * h * h, h * h * h / 6.0],
            process,
            position_variance: per_sample(sensors.position_noise_density, m),
            velocity_variance: sensors.velocity_noise_density.map(|n| per_sample(n, m)),
            period,
        }
    }

    /// (E8) into `p`: P after the fresh measurement of the recursion's periodic steady state
    /// without accelerometer, from P = diag(σ_p², σ_v², g², g²/s²)·10⁶ (diffuse; σ_p² for σ_v²
    /// without a velocity measurement, g = `gravity`), until a period changes no entry by more
    /// than 1e-12 of its diagonal scale (at most 10⁶ samples).
    ///
    /// In place, with the previous period's upper triangle as the only other matrix (P is
    /// symmetric bit for bit, so the test of the triangle is the test of every entry).
    #[inline(never)]
    fn stationary_covariance(&self, p: &mut Matrix, gravity: f64) {
        let g2 = gravity * gravity;
        *p = [[0.0; 4]; 4];
        let velocity = self.velocity_variance.unwrap_or(self.position_variance);
        for (i, d) in [self.position_variance, velocity, g2, g2]
            .into_iter()
            .enumerate()
        {
            p[i][i] = 1e6 * d;
        }
        let periods = 1_000_000 / self.period;
        for _ in 0..periods {
            let previous = UPPER.map(|(i, j)| p[i][j]);
            for _ in 0..self.period {
                propagate(&self.taylor, p, &self.process);
            }
            scalar_update_covariance(p, 0, self.position_variance);
            if let Some(v) = self.velocity_variance {
                scalar_update_covariance(p, 1, v);
            }
            if settled(p, &previous) {
                break;
            }
        }
    }
}

/// Whether no entry of `p` differs from the `previous` upper triangle by more than 1e-12 of its
/// diagonal scale `√(P_ii P_jj)` (P∞'s test, (E8)). Not inlined: its temporaries stay out of
/// [`Recursion::stationary_covariance`]'s frame, which the recursion runs below.
#[inline(never)]
fn settled(p: &Matrix, previous: &[f64; 10]) -> bool {
    UPPER.iter().zip(previous).all(|(&(i, j), before)| {
        let scale = libm::sqrt(p[i][i] * p[j][j]);
        libm::fabs(p[i][j] - before) <= 1e-12 * scale
    })
}

impl Filter<f64> {
    /// The two terms of (E10) for this filter from its steady state, motion capture only:
    /// `(max_t |e_r|, σ_r)` — the largest error of r̂ after d̈ switches to 1 m/s⁴ and stays
    /// there, and r̂'s standard deviation from the measurement noise alone — over
    /// [`RATE_ERROR_SECONDS`] (at least 10⁴ samples, at most 10⁵; a whole number of periods).
    pub fn rate_error(&self) -> (f64, f64) {
        let h = self.taylor[1];
        let periods = (libm::ceil(RATE_ERROR_SECONDS / h) as u64).clamp(10_000, 100_000)
            / u64::from(self.period)
            + 1;
        // A unit d̈ over one sample moves [p, v, d, r] by [h⁴/24, h³/6, h²/2, h].
        let step = [h * self.taylor[3] / 4.0, self.taylor[3], self.taylor[2], h];
        let zero = [[0.0; 4]; 4];
        let mut p = self.initial;
        let mut error = [0.0; 4];
        let mut noise = zero;
        let mut lag: f64 = 0.0;
        for _ in 0..periods {
            for _ in 0..self.period {
                self.predict_covariance(&mut p);
                propagate(&self.taylor, &mut noise, &zero);
                let t = &self.taylor;
                let [e0, e1, e2, e3] = error;
                error = [
                    e0 + t[1] * e1 + t[2] * e2 + t[3] * e3 + step[0],
                    e1 + t[1] * e2 + t[2] * e3 + step[1],
                    e2 + t[1] * e3 + step[2],
                    e3 + step[3],
                ];
            }
            let mut measure = |i: usize, variance: f64| {
                let gain = scalar_update_covariance(&mut p, i, variance);
                let e = error[i];
                for (x, k) in error.iter_mut().zip(&gain) {
                    *x -= k * e;
                }
                // (I − k eᵢᵀ) Σ (I − k eᵢᵀ)ᵀ + k σ² kᵀ.
                let column: [f64; 4] = core::array::from_fn(|a| noise[a][i]);
                let corner = noise[i][i];
                for a in 0..4 {
                    for b in a..4 {
                        let value = noise[a][b] - gain[a] * column[b] - gain[b] * column[a]
                            + gain[a] * gain[b] * (corner + variance);
                        noise[a][b] = value;
                        noise[b][a] = value;
                    }
                }
            };
            measure(0, self.position_variance);
            if let Some(v) = self.velocity_variance {
                measure(1, v);
            }
            lag = lag.max(libm::fabs(error[3]));
        }
        (lag, libm::sqrt(noise[3][3]))
    }
}

impl<R: Real> Filter<R> {
    /// P ← Φ P Φᵀ + Q (E7), in place.
    fn predict_covariance(&self, p: &mut Matrix<R>) {
        propagate(&self.taylor, p, &self.process);
    }

    /// Controller samples per motion-capture sample (m of (E5)).
    pub fn period(&self) -> u32 {
        self.period
    }
}

/// How long (E10)'s step response and noise are run \[s\] (the slowest filter of its grid
/// settles within a few seconds).
pub const RATE_ERROR_SECONDS: f64 = 20.0;

/// q of (E10): the density of the disturbance's driving noise that minimises
/// `U · max|e_r| + 3 σ_r` over quarter decades from 10⁻³ to 10⁶ (a decade grid, then the
/// quarter decades around its best), for the motion capture of `sensors` (its accelerometer is
/// left out: the bound holds without it), sample time `sample_time` and gravity `gravity`;
/// `None` if the sensors or the bound `U` (\[m/s⁴\], > 0) are invalid.
pub fn disturbance_density(
    sensors: &SensorNoise,
    bound: f64,
    sample_time: f64,
    gravity: f64,
) -> Option<f64> {
    if !(bound.is_finite() && bound > 0.0 && gravity.is_finite() && gravity > 0.0) {
        return None;
    }
    let sensors = SensorNoise {
        accelerometer: None,
        ..*sensors
    };
    let cost = |quarter: i32| -> Option<f64> {
        let config = EstimatorConfig {
            sensors,
            disturbance_density: libm::pow(10.0, f64::from(quarter) / 4.0),
            motor_time_constant: 0.0,
            initial_disturbance: 0.0,
        };
        config.validate(sample_time).ok()?;
        let (lag, noise) = Filter::new(&config, sample_time, gravity, 1.0, 0.0).rate_error();
        let c = bound * lag + 3.0 * noise;
        c.is_finite().then_some(c)
    };
    let best = |range: core::ops::RangeInclusive<i32>, step: usize| {
        let mut best: Option<(f64, i32)> = None;
        for quarter in range.step_by(step) {
            let c = cost(quarter)?;
            if best.is_none_or(|(b, _)| c < b) {
                best = Some((c, quarter));
            }
        }
        best
    };
    let (_, coarse) = best(-12..=24, 4)?;
    let (_, fine) = best((coarse - 3).max(-12)..=(coarse + 3).min(24), 1)?;
    Some(libm::pow(10.0, f64::from(fine) / 4.0))
}

/// P ← Φ P Φᵀ + `process` for Φ's entries `t` ([`Filter`]'s `taylor`), in place.
///
/// Φ's row i is `t[0..4−i]` placed from column i, with `t[0] = 1`: that product is the
/// entry itself (exact), so it is not formed. First A = Φ P, upper triangle only (all that
/// A Φᵀ's upper triangle reads), column by column: A_ic reads P_lc for l ≥ i, which the
/// column's later entries have not yet overwritten (P's lower triangle, read here, is not
/// written). Then A Φᵀ + `process`, entry (i, j ≥ i) = `process_ij + Σ_{l ≥ j} A_il t[l − j]`
/// in that order, which reads A_il for l ≥ j only (so row i is written in place, j ascending);
/// then mirrored. Bit for bit the sums `Σ_l t[l − i] P_lc` from 0 and
/// `process_ij + Σ_l A_il t[l − j]` of the full products: without the leading `0 +` an A_ic
/// may be −0 where they give +0, and a −0 and a +0 term add alike to a sum that starts from
/// `process_ij` (positive, or +0 in [`Filter::rate_error`]), which no sum of finite terms
/// turns into −0.
///
/// No temporary matrix, and a column of P at a time (in software `f64` on the microcontroller,
/// P∞'s recursion of [`Filter::new`] runs this at its deepest: 168 B of stack where row by row
/// held 232 B, measured).
fn propagate<R: Real>(t: &[R; 4], p: &mut Matrix<R>, process: &Matrix<R>) {
    for c in 0..4 {
        for i in 0..=c {
            let mut s = p[i][c];
            for l in i + 1..4 {
                s += t[l - i] * p[l][c];
            }
            p[i][c] = s;
        }
    }
    for i in 0..4 {
        for j in i..4 {
            let mut s = process[i][j] + p[i][j];
            for l in j + 1..4 {
                s += p[i][l] * t[l - j];
            }
            p[i][j] = s;
        }
    }
    for i in 0..4 {
        for j in i + 1..4 {
            p[j][i] = p[i][j];
        }
    }
}

/// `P −= P e_i e_iᵀ P / (P_ii + variance)`, returning the gain `P e_i / (P_ii + variance)`.
fn scalar_update_covariance<R: Real>(p: &mut Matrix<R>, i: usize, variance: R) -> [R; 4] {
    let innovation_variance = p[i][i] + variance;
    let column = [p[0][i], p[1][i], p[2][i], p[3][i]];
    let gain = column.map(|c| c / innovation_variance);
    for a in 0..4 {
        for b in a..4 {
            let value = p[a][b] - gain[a] * column[b];
            p[a][b] = value;
            p[b][a] = value;
        }
    }
    gain
}

/// The model's acceleration and jerk per axis at a sample, and the measured attitude there:
/// the known input of the next prediction (E2) and the accelerometer's rotation (E6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownInput<R = f64> {
    /// a_k per axis x, y, z \[m/s²\] (with the lagged thrust, (E9)).
    pub acceleration: [R; 3],
    /// j_k per axis \[m/s³\].
    pub jerk: [R; 3],
    /// The measured (φ, θ, ψ) at the sample \[rad\] (ZXY, `quadflat::model::rotation`).
    pub attitude: [R; 3],
    /// The commanded thrust ξ and its rate ξ̇ at the sample (the lag's input over the next, (E9)).
    pub thrust: [R; 2],
}

/// The estimate between two samples (Copy: a step works on a copy and commits it at its end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimator<R = f64> {
    /// Per axis x, y, z: [p̂, v̂, d̂, r̂].
    axes: [[R; 4]; 3],
    /// The covariance shared by the three axes.
    covariance: Matrix<R>,
    /// Controller samples since the last fresh motion-capture sample (mod m).
    phase: u32,
    /// The previous sample's known input; `None` right after the reset.
    input: Option<KnownInput<R>>,
    /// T̂: the lagged thrust of (E9) \[N\] (ξ without a lag).
    thrust: R,

    /// A specific force \[m/s²\], body frame, measured at the previous sample, not yet used.
    accelerometer: Option<[R; 3]>,
    /// (E11) per sensor (position, velocity, accelerometer): σ̃², the weighted mean of ν² − P⁻_ii,
    /// and W, the sum of its weights.
    noise_estimate: [R; 3],
    noise_weight: [R; 3],
}

/// The sensors of (E11), by index of `Estimator::noise_estimate`.
const POSITION: usize = 0;
const VELOCITY: usize = 1;
const ACCELEROMETER: usize = 2;

/// β of (E11): the weight of a sample's innovations in their running mean square.
pub const ADAPTATION: f64 = 0.01;

/// The smallest measurement variance (E11) estimates, relative to the stated one.
pub const FLOOR: f64 = 1e-6;

impl<R: Real> Estimator<R> {
    /// The reset (E8): the measured position and velocity with the measurement's variances, no
    /// disturbance with P∞'s d, r block and σ_d0² more on d, and the thrust T̂ = ξ (the motors at
    /// the command).
    pub fn reset(filter: &Filter<R>, position: [R; 3], velocity: [R; 3], thrust: R) -> Self {
        Estimator {
            axes: core::array::from_fn(|c| [position[c], velocity[c], R::ZERO, R::ZERO]),
            covariance: {
                // (E8): d̂ = 0 with σ_d0² more than P∞ gives it; p̂, v̂ are the measurement's,
                // their errors its noise (σ², uncorrelated with the rest).
                let mut p = filter.initial;
                p[DISTURBANCE][DISTURBANCE] += filter.initial_disturbance_variance;
                let measured = [Some(filter.position_variance), filter.velocity_variance];
                for (i, variance) in measured.into_iter().enumerate() {
                    if let Some(variance) = variance {
                        for j in 0..4 {
                            p[i][j] = R::ZERO;
                            p[j][i] = R::ZERO;
                        }
                        p[i][i] = variance;
                    }
                }
                p
            },
            phase: 0,
            input: None,
            thrust,
            accelerometer: None,
            // (E11) at the stated noise, worth 1/β samples of the stationary filter.
            noise_estimate: [
                filter.position_variance,
                filter.velocity_variance.unwrap_or(R::ZERO),
                filter.accelerometer_variance.unwrap_or(R::ZERO),
            ],
            noise_weight: [
                (0, Some(filter.position_variance)),
                (1, filter.velocity_variance),
                (DISTURBANCE, filter.accelerometer_variance),
            ]
            .map(|(i, variance)| match variance {
                Some(v) => {
                    let ratio = v / (filter.initial[i][i] + v);
                    ratio * ratio / R::from_f64(ADAPTATION)
                }
                None => R::ZERO,
            }),
        }
    }

    /// (E9): the model's acceleration and jerk `(a, j)` with the lagged thrust T̂ instead of the
    /// command ξ, from the model's `acceleration` and `jerk` with ξ (the flat state z at the
    /// estimated state), its `velocity` and the command `xi`, `xi_dot`.
    pub fn lagged(
        &self,
        filter: &Filter<R>,
        acceleration: [R; 3],
        jerk: [R; 3],
        velocity: [R; 3],
        xi: R,
        xi_dot: R,
    ) -> ([R; 3], [R; 3]) {
        let Some((tau, _)) = filter.lag else {
            return (acceleration, jerk);
        };
        // The thrust direction b3 and its rate from the model's own acceleration: with
        // D = diag(d_xy, d_xy, d_z), w = ẍ + g e3 + d_xy v = (ξ/m − (d_z − d_xy) b3·v) b3.
        let d = filter.drag_horizontal;
        let w = [
            acceleration[0] + d * velocity[0],
            acceleration[1] + d * velocity[1],
            acceleration[2] + filter.gravity + d * velocity[2],
        ];
        let w_dot: [R; 3] = core::array::from_fn(|i| jerk[i] + d * acceleration[i]);
        let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let b3 = w.map(|x| x / norm);
        let along = b3[0] * w_dot[0] + b3[1] * w_dot[1] + b3[2] * w_dot[2];
        let b3_dot: [R; 3] = core::array::from_fn(|i| (w_dot[i] - along * b3[i]) / norm);
        let missing = (self.thrust - xi) / filter.mass;
        let missing_rate = ((xi - self.thrust) / tau - xi_dot) / filter.mass;
        (
            core::array::from_fn(|i| acceleration[i] + missing * b3[i]),
            core::array::from_fn(|i| jerk[i] + missing_rate * b3[i] + missing * b3_dot[i]),
        )
    }

    /// p̂, v̂, d̂, r̂ per axis x, y, z.
    pub fn axes(&self) -> &[[R; 4]; 3] {
        &self.axes
    }

    /// p̂, v̂, d̂, r̂ of axis `c` (0, 1, 2 = x, y, z).
    pub fn axis(&self, c: usize) -> [R; 4] {
        self.axes[c]
    }

    /// The covariance of each axis's [p, v, d, r] (shared by the axes).
    pub fn covariance(&self) -> Matrix<R> {
        self.covariance
    }

    /// Keep a specific force `f` \[m/s²\] (body frame) measured at the previous sample for the
    /// next [`Estimator::advance`] (a second one before it replaces the first).
    pub fn set_accelerometer(&mut self, f: [R; 3]) {
        self.accelerometer = Some(f);
    }

    /// Advance to the current sample (E7): the pending accelerometer sample at the previous
    /// one, the prediction, and, on a fresh sample, the measured `position` and `velocity`.
    /// Right after the reset (no known input yet) nothing changes.
    ///
    /// Not inlined: its temporaries (the covariance's) stay out of the step's stack frame when
    /// there is no estimator.
    #[inline(never)]
    pub fn advance(&mut self, filter: &Filter<R>, position: &[R; 3], velocity: &[R; 3]) {
        let Some(input) = self.input else {
            return;
        };
        if let (Some(f), Some(variance)) =
            (self.accelerometer.take(), filter.accelerometer_variance)
        {
            let r = rotation(&input.attitude);
            let world: [R; 3] =
                core::array::from_fn(|i| r[i][0] * f[0] + r[i][1] * f[1] + r[i][2] * f[2]);
            let measured = core::array::from_fn(|c| {
                let gravity = if c == 2 { filter.gravity } else { R::ZERO };
                world[c] - gravity - input.acceleration[c]
            });
            self.measure(ACCELEROMETER, DISTURBANCE, variance, &measured);
        }
        if let Some((tau, decay)) = filter.lag {
            // T̂' = (ξ − T̂)/τ over the sample for ξ(t) = ξ_k + ξ̇_k t (exact for that ramp).
            let [xi, xi_dot] = input.thrust;
            let h = filter.taylor[1];
            let steady = xi - tau * xi_dot;
            self.thrust = steady + xi_dot * h + (self.thrust - steady) * decay;
        }
        let t = &filter.taylor;
        for c in 0..3 {
            let [p, v, d, r] = self.axes[c];
            let (a, j) = (input.acceleration[c], input.jerk[c]);
            self.axes[c] = [
                p + t[1] * v + t[2] * (a + d) + t[3] * (j + r),
                v + t[1] * (a + d) + t[2] * (j + r),
                d + t[1] * r,
                r,
            ];
        }
        filter.predict_covariance(&mut self.covariance);
        self.phase = (self.phase + 1) % filter.period;
        if self.phase == 0 {
            self.measure(POSITION, 0, filter.position_variance, position);
            if let Some(variance) = filter.velocity_variance {
                self.measure(VELOCITY, 1, variance, velocity);
            }
        }
    }

    /// The scalar update (E7) of state index `index` on each axis with `measured`, the sensor
    /// `sensor`'s variance estimated online (E11) below its stated `variance`.
    fn measure(&mut self, sensor: usize, index: usize, variance: R, measured: &[R; 3]) {
        let innovation: [R; 3] = core::array::from_fn(|c| measured[c] - self.axes[c][index]);
        let square = (innovation[0] * innovation[0]
            + innovation[1] * innovation[1]
            + innovation[2] * innovation[2])
            / R::from_f64(3.0);
        let (floor, prior) = (R::from_f64(FLOOR) * variance, self.covariance[index][index]);
        let mean = &mut self.noise_estimate[sensor];
        // The sample's weight (σ² / S)², S = P⁻_ii + σ² its innovation variance (E11).
        let ratio = variance / (prior + variance);
        let weight = ratio * ratio;
        let total = &mut self.noise_weight[sensor];
        *total = (R::ONE - R::from_f64(ADAPTATION)) * *total + weight;
        if *total > R::ZERO {
            *mean += weight / *total * (square - prior - *mean);
        }
        let estimated = (*mean).clamp(floor, variance);
        let gain = scalar_update_covariance(&mut self.covariance, index, estimated);
        for (axis, nu) in self.axes.iter_mut().zip(innovation) {
            for (x, k) in axis.iter_mut().zip(&gain) {
                *x += *k * nu;
            }
        }
    }

    /// Record the current sample's known input (called when the step commits).
    pub fn set_input(&mut self, input: KnownInput<R>) {
        self.input = Some(input);
    }
}

/// ᵂR_B = Rz(ψ) Rx(φ) Ry(θ) at `attitude` = (φ, θ, ψ), in `R`: `quadflat::model::rotation`'s
/// products in its order (for `f64` its bits, one `sincos` per angle).
#[inline(always)]
fn rotation<R: Real>(attitude: &[R; 3]) -> [[R; 3]; 3] {
    let [(sf, cf), (st, ct), (sp, cp)] = attitude.map(R::sincos);
    [
        [cp * ct - sf * sp * st, -cf * sp, cp * st + ct * sf * sp],
        [ct * sp + cp * sf * st, cf * cp, sp * st - cp * ct * sf],
        [-cf * st, sf, cf * ct],
    ]
}

#[cfg(test)]
mod tests;
