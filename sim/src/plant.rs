//! The simulated quadrotor: model (1) with its own (possibly mismatched) parameters, the additive
//! input disturbances du1, du2, optional terms outside model (1) (linear rotor drag, first-order
//! motor lag; [`PlantTerms`]), and a fixed-step classical Runge–Kutta (RK4) integrator.

use crate::attitude::StageAttitude;
use crate::disturbance::{DisturbanceEvaluator, WorldDisturbance};
use quadflat::maps::layout::chi;
use quadflat::model::{rotor_drag_acceleration, state_derivative_at, Attitude, Params};

/// Terms of the plant outside model (1), off by default (issue 8: the effects RotorPy's
/// vehicles have and the paper's model has not, reproducible without Python).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantTerms {
    /// Linear rotor drag `D = diag(dx, dy, dz)` [1/s] (Faessler, Franchi, Scaramuzza, RA-L 2018):
    /// the acceleration gains `−R D Rᵀ v` ([`quadflat::model::rotor_drag_acceleration`]), i.e. a
    /// drag force `−m R D Rᵀ v` opposing the body-frame velocity axis by axis. dx ≠ dy is
    /// allowed here; the controller's drag model (`quad_controller::ControllerConfig::nominal_drag`)
    /// has dx = dy. RotorPy's rotor drag `H = −ω k_d v` per rotor gives
    /// `dx = dy ≈ 4 ω_hover k_d / m`.
    pub rotor_drag: [f64; 3],
    /// Time constant τ \[s\] of a first-order lag from the commanded (u1, u2) to the applied one,
    /// `τ u̇ = u_cmd − u` (RotorPy's motor model `τ ω̇ = ω_cmd − ω`, linearized, acting on the
    /// thrust and torques); 0 = no lag.
    pub motor_time_constant: f64,
}

impl PlantTerms {
    /// Model (1) itself: no drag, no lag.
    pub const NONE: PlantTerms = PlantTerms {
        rotor_drag: [0.0; 3],
        motor_time_constant: 0.0,
    };

    fn has_drag(&self) -> bool {
        self.rotor_drag != [0.0; 3]
    }
}

/// Model (1) as the "real" vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// The plant's physical parameters (the controller may assume others).
    pub params: Params,
    /// Additive input disturbance, evaluated continuously in time inside the integrator.
    pub disturbance: Option<DisturbanceEvaluator>,
    /// Terms outside model (1) ([`PlantTerms::NONE`] for the paper's plant).
    pub terms: PlantTerms,
}

/// The applied thrust and torques `[u1, u2]` of a plant with motor lag, carried between samples.
pub type AppliedInput = [f64; 4];

/// `base + a k` componentwise (an RK4 stage state).
#[inline]
fn axpy(base: &[f64; 12], a: f64, k: &[f64; 12]) -> [f64; 12] {
    core::array::from_fn(|i| base[i] + a * k[i])
}

impl Plant {
    /// χ̇ for the held command plus the disturbance `world` (already evaluated at the stage's
    /// time) rotated by `attitude`, the attitude of χ (its trigonometry shared by the
    /// disturbance and the model).
    #[inline(always)]
    fn derivative(
        &self,
        world: Option<&WorldDisturbance>,
        chi: &[f64; 12],
        attitude: &Attitude,
        u1: f64,
        u2: &[f64; 3],
    ) -> [f64; 12] {
        let mut derivative = match world {
            None => state_derivative_at(chi, attitude, u1, u2, &self.params),
            Some(w) => {
                let (du1, du2) = w.inputs(attitude);
                let u2 = [u2[0] + du2[0], u2[1] + du2[1], u2[2] + du2[2]];
                state_derivative_at(chi, attitude, u1 + du1, &u2, &self.params)
            }
        };
        if self.terms.has_drag() {
            // −R D Rᵀ v on the velocity's derivative (x + (−s) is x − s, bit for bit).
            let velocity = [chi[chi::X_D1], chi[chi::Y_D1], chi[chi::Z_D1]];
            let drag = rotor_drag_acceleration(attitude, &velocity, &self.terms.rotor_drag);
            for (i, a) in drag.iter().enumerate() {
                derivative[chi::X_D1 + i] += a;
            }
        }
        derivative
    }

    /// The world-frame acceleration v̇ \[m/s²\] of `chi` at time `t` with the applied thrust `u1`
    /// and torques `u2` (disturbance and drag included): what an accelerometer measures, with
    /// gravity (`crate::sensors::specific_force`).
    pub fn acceleration(&self, t: f64, chi: &[f64; 12], u1: f64, u2: &[f64; 3]) -> [f64; 3] {
        let attitude = Attitude::of_state(chi);
        let world = self.disturbance.as_ref().map(|d| d.world(t));
        let derivative = self.derivative(world.as_ref(), chi, &attitude, u1, u2);
        [
            derivative[chi::X_D1],
            derivative[chi::Y_D1],
            derivative[chi::Z_D1],
        ]
    }

    /// Advances `chi` from `t` over `duration` with the command held (zero-order hold), in
    /// `substeps` equal RK4 steps.
    pub fn advance(
        &self,
        t: f64,
        chi: &mut [f64; 12],
        u1: f64,
        u2: &[f64; 3],
        duration: f64,
        substeps: u32,
    ) {
        let h = duration / f64::from(substeps);
        for i in 0..substeps {
            let held = [(u1, *u2); 3];
            self.rk4_step(t + f64::from(i) * h, chi, &held, h);
        }
    }

    /// As [`Plant::advance`] with the first-order motor lag of [`PlantTerms`]: the command
    /// `[u1, u2]` is held, the applied input `applied` follows it exactly,
    /// `u(t + s) = c + (u(t) − c) e^(−s/τ)`, evaluated at each RK4 stage's time, and is
    /// left at its value at `t + duration`. With τ = 0 the applied input is the command.
    pub fn advance_lagged(
        &self,
        t: f64,
        chi: &mut [f64; 12],
        applied: &mut AppliedInput,
        command: &AppliedInput,
        duration: f64,
        substeps: u32,
    ) {
        let tau = self.terms.motor_time_constant;
        if tau == 0.0 {
            *applied = *command;
            self.advance(
                t,
                chi,
                command[0],
                &[command[1], command[2], command[3]],
                duration,
                substeps,
            );
            return;
        }
        let h = duration / f64::from(substeps);
        let at = |start: &AppliedInput, s: f64| -> AppliedInput {
            let decay = libm::exp(-s / tau);
            core::array::from_fn(|i| command[i] + (start[i] - command[i]) * decay)
        };
        for i in 0..substeps {
            let stages = [*applied, at(applied, 0.5 * h), at(applied, h)]
                .map(|u| (u[0], [u[1], u[2], u[3]]));
            self.rk4_step(t + f64::from(i) * h, chi, &stages, h);
            *applied = at(applied, h);
        }
    }

    /// One classical RK4 step of size `h` (global error O(h⁴)). The time-only part of the
    /// disturbance is evaluated once per step for its three stage times (t, t + h/2, t + h).
    /// The attitude's sines and cosines are computed once, at the step's start; each later
    /// stage, whose angles differ from the start's by h/2·k or h·k (small), takes them by
    /// [`StageAttitude::displaced`].
    #[inline]
    /// `inputs`: (u1, u2) at the step's start, middle and end.
    fn rk4_step(&self, t: f64, chi: &mut [f64; 12], inputs: &[(f64, [f64; 3]); 3], h: f64) {
        let [(u1_0, u2_0), (u1_h, u2_h), (u1_1, u2_1)] = inputs;
        let attitude = Attitude::of_state(chi);
        // A stage state and its attitude; the angle increments `a k` are the ones `axpy` adds.
        let stage = |k: &[f64; 12], a: f64| {
            let x = axpy(chi, a, k);
            (
                x,
                attitude.displaced([a * k[chi::PHI], a * k[chi::THETA], a * k[chi::PSI]]),
            )
        };
        let [w0, w_half, w1] = match &self.disturbance {
            Some(d) => d.rk4_stages(t, h).map(Some),
            None => [None; 3],
        };
        let half = 0.5 * h;
        let k1 = self.derivative(w0.as_ref(), chi, &attitude, *u1_0, u2_0);
        let (x2, a2) = stage(&k1, half);
        let k2 = self.derivative(w_half.as_ref(), &x2, &a2, *u1_h, u2_h);
        let (x3, a3) = stage(&k2, half);
        let k3 = self.derivative(w_half.as_ref(), &x3, &a3, *u1_h, u2_h);
        let (x4, a4) = stage(&k3, h);
        let k4 = self.derivative(w1.as_ref(), &x4, &a4, *u1_1, u2_1);
        let sixth = h / 6.0;
        let slopes = k1.iter().zip(&k2).zip(k3.iter().zip(&k4));
        for (x, ((a, b), (c, d))) in chi.iter_mut().zip(slopes) {
            *x += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Constant roll rate p with constant thrust u1 and u2 = 0: ω × Iω = 0 so p stays constant,
    /// φ = p t (θ = ψ = 0), and R e3 = [0, −sin φ, cos φ], giving the closed form
    /// y = (u1/(m p²)) sin(pt) − (u1/(m p)) t, z = (u1/(m p²))(1 − cos pt) − g t²/2.
    fn rolling_exact(t: f64, p: f64, u1: f64, params: &Params) -> [f64; 12] {
        let a = u1 / params.mass;
        let (s, c) = (p * t).sin_cos();
        let g = params.gravity;
        let mut exact = [0.0; chi::LEN];
        exact[chi::Y] = a / (p * p) * s - a / p * t;
        exact[chi::Z] = a / (p * p) * (1.0 - c) - 0.5 * g * t * t;
        exact[chi::PHI] = p * t;
        exact[chi::Y_D1] = a / p * (c - 1.0);
        exact[chi::Z_D1] = a / p * s - g * t;
        exact[chi::P] = p;
        exact
    }

    fn rolling_error(substeps: u32) -> f64 {
        let params = Params::PAPER;
        let plant = Plant {
            params,
            disturbance: None,
            terms: PlantTerms::NONE,
        };
        let (p, u1, horizon) = (3.0, 6.0, 2.0);
        let mut state = rolling_exact(0.0, p, u1, &params);
        plant.advance(0.0, &mut state, u1, &[0.0; 3], horizon, substeps);
        let exact = rolling_exact(horizon, p, u1, &params);
        state
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn rk4_matches_the_closed_form_and_converges_at_fourth_order() {
        // h = 0.2 s down to 0.025 s: errors ~1e-4 … 1e-8, well above rounding (~1e-14), so the
        // ratio per halving is the order's 2⁴ = 16 (asymptotically; 12..20 admits the h⁵ term).
        let errors: Vec<f64> = [10, 20, 40, 80].iter().map(|&n| rolling_error(n)).collect();
        assert!(errors[3] < 1e-7, "RK4 error too large: {errors:?}");
        for pair in errors.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!(
                (12.0..20.0).contains(&ratio),
                "order ratio {ratio} in {errors:?}"
            );
        }
    }

    #[test]
    fn hover_thrust_holds_the_vehicle_still() {
        let params = Params::PAPER;
        let plant = Plant {
            params,
            disturbance: None,
            terms: PlantTerms::NONE,
        };
        let mut state = [0.0; chi::LEN];
        state[chi::Z] = 1.0;
        plant.advance(
            0.0,
            &mut state,
            params.mass * params.gravity,
            &[0.0; 3],
            1.0,
            100,
        );
        assert_relative_eq!(state[chi::Z], 1.0, epsilon = 1e-12);
        assert_relative_eq!(state[chi::Z_D1], 0.0, epsilon = 1e-12);
    }

    /// One plant step against the textbook RK4 on `state_derivative` (fresh trigonometry at every
    /// stage, disturbance evaluated at each stage's own state and time), from a tilted, spinning,
    /// disturbed state. h = 1e-4 s keeps the angle increments (≤ 1e-4 · 4 rad/s) on the
    /// angle-addition path of `Attitude::displaced`. The two differ only by roundings (trig of a
    /// few ulp, the disturbance's phase by angle addition ~1e-12 N on Du ~1.4 N, entering χ
    /// scaled by h/Ixx ≈ 0.07): tolerance 1e-12; taking the stage attitude from the step's start
    /// instead would be off by ~h²·|∂f/∂Φ|·|Φ̇| ≈ 1e-8·1e3·4 ≈ 4e-5 in the rates.
    #[test]
    fn rk4_step_matches_textbook_rk4_on_state_derivative() {
        use crate::disturbance::SinusoidalDisturbance;
        use quadflat::model::state_derivative;
        let params = Params::PAPER.scaled(1.1);
        let h = 1e-4;
        let evaluator = SinusoidalDisturbance::PAPER.evaluator(h);
        let plant = Plant {
            params,
            disturbance: Some(evaluator),
            terms: PlantTerms::NONE,
        };
        let chi0 = [
            0.3, -1.2, 4.0, 0.25, -0.4, 31.7, 1.0, -0.5, 0.2, 2.0, -3.0, 4.0,
        ];
        let (u1, u2) = (6.1, [0.01, -0.02, 0.005]);
        let t = 12.345;
        let f = |time: f64, x: &[f64; 12]| {
            let (du1, du2) = evaluator.evaluate(time, x);
            let u2 = [u2[0] + du2[0], u2[1] + du2[1], u2[2] + du2[2]];
            state_derivative(x, u1 + du1, &u2, &params)
        };
        let expected = quadflat::testing::rk4(f, t, &chi0, h);
        let mut chi = chi0;
        plant.advance(t, &mut chi, u1, &u2, h, 1);
        for i in 0..12 {
            assert_relative_eq!(chi[i], expected[i], epsilon = 1e-12);
        }
    }

    /// Level attitude, hover thrust u1 = m g, u2 = 0 and horizontal velocity v0: with linear
    /// rotor drag D (R = I) the velocity decays as v0 e^(−d t) per axis and the position moves
    /// by v0 (1 − e^(−d t)) / d, while z and the attitude stay put.
    #[test]
    fn rotor_drag_decays_the_velocity_exponentially() {
        let params = Params::PAPER;
        let (dx, dy) = (0.4, 0.7);
        let plant = Plant {
            params,
            disturbance: None,
            terms: PlantTerms {
                rotor_drag: [dx, dy, 0.3],
                motor_time_constant: 0.0,
            },
        };
        let (vx, vy, horizon) = (2.0, -1.5, 1.5);
        let mut chi = [0.0; 12];
        chi[6] = vx;
        chi[7] = vy;
        let u1 = params.mass * params.gravity;
        plant.advance(0.0, &mut chi, u1, &[0.0; 3], horizon, 1000);
        let decay = |d: f64| (-d * horizon).exp();
        assert_relative_eq!(chi[6], vx * decay(dx), max_relative = 1e-10);
        assert_relative_eq!(chi[7], vy * decay(dy), max_relative = 1e-10);
        assert_relative_eq!(chi[0], vx * (1.0 - decay(dx)) / dx, max_relative = 1e-10);
        assert_relative_eq!(chi[1], vy * (1.0 - decay(dy)) / dy, max_relative = 1e-10);
        for i in [2, 3, 4, 5, 8, 9, 10, 11] {
            assert!(chi[i].abs() < 1e-12, "chi[{i}] = {}", chi[i]);
        }
    }

    /// A thrust step from m g to m g + Δ through the lag τ, from hover at rest: the applied
    /// thrust is m g + Δ (1 − e^(−t/τ)), so ż(t) = (Δ/m)(t − τ (1 − e^(−t/τ))); the applied input
    /// left at the end is the closed form's. Without lag (τ = 0) the same call is `advance`.
    #[test]
    fn motor_lag_filters_a_thrust_step() {
        let params = Params::PAPER;
        let tau = 0.02;
        let mut plant = Plant {
            params,
            disturbance: None,
            terms: PlantTerms {
                rotor_drag: [0.0; 3],
                motor_time_constant: tau,
            },
        };
        let (hover, delta, horizon) = (params.mass * params.gravity, 0.8, 0.1);
        let mut chi = [0.0; 12];
        let mut applied = [hover, 0.0, 0.0, 0.0];
        let command = [hover + delta, 0.0, 0.0, 0.0];
        for k in 0..100 {
            plant.advance_lagged(
                f64::from(k) * 1e-3,
                &mut chi,
                &mut applied,
                &command,
                1e-3,
                1,
            );
        }
        let e = (-horizon / tau).exp();
        assert_relative_eq!(applied[0], hover + delta * (1.0 - e), max_relative = 1e-12);
        let vz = delta / params.mass * (horizon - tau * (1.0 - e));
        assert_relative_eq!(chi[8], vz, max_relative = 1e-9);
        plant.terms.motor_time_constant = 0.0;
        let (mut a, mut b) = ([0.0; 12], [0.0; 12]);
        let mut applied = [hover, 0.0, 0.0, 0.0];
        plant.advance_lagged(0.0, &mut a, &mut applied, &command, 1e-3, 2);
        plant.advance(0.0, &mut b, command[0], &[0.0; 3], 1e-3, 2);
        assert_eq!(a, b);
        assert_eq!(applied, command);
    }
}
