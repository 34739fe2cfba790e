//! The quadrotor model, Eq. (1) of the paper, written by hand.
//!
//! This module deliberately does not use the generated maps: it is the independent oracle they are
//! tested against (`tests/flat_maps_derivatives.rs`: d/dt of the flat state against this model) and the plant the simulator integrates.
//!
//! ```text
//! m q̈ = −m g e3 + R u1 e3            R = Rz(ψ) Rx(φ) Ry(θ)   (ZXY Euler angles)
//! I ω̇ = u2 − ω × (I ω)               I = diag(Ixx, Iyy, Izz)
//! ω = M(φ, θ) Φ̇,  M = [[cθ, 0, −cφ sθ], [0, 1, sφ], [sθ, 0, cφ cθ]]
//! ```
//!
//! Additive disturbances du1, du2 of Eq. (1) are the caller's business: pass `u1 + du1` and
//! `u2 + du2`.
//!
//! Optionally with linear rotor drag (Faessler, Franchi, Scaramuzza, RA-L 2018), the model the
//! `drag_*` maps invert and a term of the simulator's plant:
//!
//! ```text
//! m q̈ = −m g e3 + R u1 e3 − m R D Rᵀ q̇      D = diag(dx, dy, dz) [1/s]
//! ```
//!
//! ([`rotor_drag_acceleration`], [`state_derivative_with_drag`]); the rotational part is
//! unchanged (no drag torque). The maps need dx = dy ([`RotorDrag`]); the plant allows dx ≠ dy.
//!
//! Domain: the Euler-rate relation is singular at cos φ = 0 (roll ±90°); there `state_derivative`
//! returns non-finite angle rates. Callers (the simulator's divergence detection) guard.

use crate::maps::layout::chi;

/// Physical parameters of the vehicle: the inputs `params = [m, g, Ixx, Iyy, Izz]` of every
/// generated map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Mass m (kg).
    pub mass: f64,
    /// Gravitational acceleration g (m/s²).
    pub gravity: f64,
    /// Principal moments of inertia (Ixx, Iyy, Izz) in the body frame (kg m²).
    pub inertia: [f64; 3],
}

impl Params {
    /// Table I of the paper (m = 0.5 kg, Ixx = Iyy = 1.5e-3, Izz = 2.8e-3 kg m²), with
    /// g = 9.81 m/s² (the paper does not print g).
    pub const PAPER: Params = Params {
        mass: 0.5,
        gravity: 9.81,
        inertia: [1.5e-3, 1.5e-3, 2.8e-3],
    };

    /// The parameter vector `[m, g, Ixx, Iyy, Izz]` the generated maps take.
    pub fn to_array(&self) -> [f64; 5] {
        let [ixx, iyy, izz] = self.inertia;
        [self.mass, self.gravity, ixx, iyy, izz]
    }

    /// The same vehicle with mass and inertia multiplied by `factor` (g unchanged): the paper's
    /// "10 % modelling error on mass and inertia" is `scaled(1.1)` or `scaled(0.9)`.
    pub fn scaled(&self, factor: f64) -> Params {
        let [ixx, iyy, izz] = self.inertia;
        Params {
            mass: self.mass * factor,
            gravity: self.gravity,
            inertia: [ixx * factor, iyy * factor, izz * factor],
        }
    }
}

/// Linear rotor drag with equal horizontal coefficients, D = diag(d_xy, d_xy, d_z) per unit mass
/// (1/s): the input `drag = [d_xy, d_z]` of the `drag_*` maps (layout `quadflat::maps::layout::drag`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorDrag {
    /// d_xy \[1/s\]: along the body x and y axes.
    pub horizontal: f64,
    /// d_z \[1/s\]: along the body z axis (the thrust axis).
    pub vertical: f64,
}

impl RotorDrag {
    /// The vector `drag = [d_xy, d_z]` the `drag_*` maps take.
    pub fn to_array(&self) -> [f64; crate::maps::layout::drag::LEN] {
        use crate::maps::layout::drag;
        let mut array = [0.0; drag::LEN];
        array[drag::D_XY] = self.horizontal;
        array[drag::D_Z] = self.vertical;
        array
    }

    /// The diagonal (dx, dy, dz) = (d_xy, d_xy, d_z) of D.
    pub fn diagonal(&self) -> [f64; 3] {
        [self.horizontal, self.horizontal, self.vertical]
    }
}

/// The attitude (φ, θ, ψ) with the sines and cosines of its three Euler angles, computed once and
/// shared by the rotation matrix, the thrust axis and the Euler-rate relation (three `sincos`
/// per model evaluation, and none for a caller — the simulator's disturbance — that needs R at the
/// same attitude).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attitude {
    angles: [f64; 3],
    sf: f64,
    cf: f64,
    st: f64,
    ct: f64,
    sp: f64,
    cp: f64,
}

impl Attitude {
    /// The attitude with Euler angles φ (roll), θ (pitch), ψ (yaw) \[rad\].
    #[inline]
    pub fn new(phi: f64, theta: f64, psi: f64) -> Self {
        // One argument reduction per angle (BENCHMARKS.md: `libm::sincos` 5.7 ns against 9.2 ns
        // for `libm::sin` + `libm::cos`, with the same bits).
        let sin_cos = [phi, theta, psi].map(libm::sincos);
        Attitude::from_sin_cos([phi, theta, psi], sin_cos)
    }

    /// The attitude (φ, θ, ψ) of the state `chi` (layout `quadflat::maps::layout::chi`).
    #[inline]
    pub fn of_state(chi: &[f64; chi::LEN]) -> Self {
        Attitude::new(chi[chi::PHI], chi[chi::THETA], chi[chi::PSI])
    }

    /// The attitude at `angles` = [φ, θ, ψ] with their (sine, cosine) pairs `sin_cos` computed
    /// by the caller, which must make them those of `angles` to rounding (an integrator that
    /// updates them incrementally: `quadsim::attitude`).
    #[inline(always)]
    pub fn from_sin_cos(angles: [f64; 3], sin_cos: [(f64, f64); 3]) -> Self {
        let [(sf, cf), (st, ct), (sp, cp)] = sin_cos;
        Attitude {
            angles,
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        }
    }

    /// The Euler angles [φ, θ, ψ].
    #[inline(always)]
    pub fn angles(&self) -> [f64; 3] {
        self.angles
    }

    /// The (sine, cosine) of φ, θ and ψ.
    #[inline(always)]
    pub fn sin_cos(&self) -> [(f64, f64); 3] {
        [(self.sf, self.cf), (self.st, self.ct), (self.sp, self.cp)]
    }

    /// ᵂR_B = Rz(ψ) Rx(φ) Ry(θ), as printed in Section II-A, as `R[row][column]`.
    #[inline]
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [(sf, cf), (st, ct), (sp, cp)] = self.sin_cos();
        let [r13, r23, r33] = self.thrust_axis();
        [
            [cp * ct - sf * sp * st, -cf * sp, r13],
            [ct * sp + cp * sf * st, cf * cp, r23],
            [-cf * st, sf, r33],
        ]
    }

    /// The thrust axis R e3 in the world frame: the third column of [`Attitude::rotation`], all
    /// that the translational part of model (1) needs.
    #[inline]
    pub fn thrust_axis(&self) -> [f64; 3] {
        let [(sf, cf), (st, ct), (sp, cp)] = self.sin_cos();
        [cp * st + ct * sf * sp, sp * st - cp * ct * sf, cf * ct]
    }

    /// Φ̇ = M(φ, θ)⁻¹ ω. Rows 1 and 3 of ω = M Φ̇ give p = cθ φ̇ − cφ sθ ψ̇ and
    /// r = sθ φ̇ + cφ cθ ψ̇, hence cθ p + sθ r = φ̇ and cθ r − sθ p = cφ ψ̇; row 2 gives
    /// q = θ̇ + sφ ψ̇. Singular at cos φ = 0. (ψ does not enter.)
    #[inline]
    pub fn euler_rates(&self, omega: &[f64; 3]) -> [f64; 3] {
        let [p, q, r] = *omega;
        let [(sf, cf), (st, ct), _] = self.sin_cos();
        let phi_dot = ct * p + st * r;
        let psi_dot = (ct * r - st * p) / cf;
        let theta_dot = q - sf * psi_dot;
        [phi_dot, theta_dot, psi_dot]
    }
}

/// Rotation matrix ᵂR_B = Rz(ψ) Rx(φ) Ry(θ) of Section II-A, as `R[row][column]`.
pub fn rotation(phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    Attitude::new(phi, theta, psi).rotation()
}

/// Euler-angle rates Φ̇ = M(φ, θ)⁻¹ ω for the ZXY convention (inverse of the relation below
/// Eq. (1)). Singular at cos φ = 0.
pub fn euler_rates(phi: f64, theta: f64, omega: &[f64; 3]) -> [f64; 3] {
    Attitude::new(phi, theta, 0.0).euler_rates(omega)
}

/// Time derivative χ̇ of the state `χ = [x y z φ θ ψ ẋ ẏ ż p q r]` under model (1), for the total
/// thrust `u1` (N) and body torques `u2` (N m) (disturbances already added).
#[inline]
pub fn state_derivative(chi: &[f64; 12], u1: f64, u2: &[f64; 3], params: &Params) -> [f64; 12] {
    state_derivative_at(chi, &Attitude::of_state(chi), u1, u2, params)
}

/// [`state_derivative`] with the attitude's trigonometry supplied by the caller: `attitude` must
/// be that of `chi`'s angles (e.g. [`Attitude::of_state`]`(chi)`, or an integrator stage's
/// incremental update); the angles in `chi` are not read.
#[inline]
pub fn state_derivative_at(
    chi: &[f64; 12],
    attitude: &Attitude,
    u1: f64,
    u2: &[f64; 3],
    params: &Params,
) -> [f64; 12] {
    let [p, q, r] = [chi[chi::P], chi[chi::Q], chi[chi::R]];
    let axis = attitude.thrust_axis();
    // Products with the reciprocals of m and I rather than divisions: the reciprocals depend on
    // the parameters only, so a caller that inlines several evaluations (the simulator's RK4
    // step) computes them once.
    let thrust_per_mass = u1 * (1.0 / params.mass);
    // Translational part: q̈ = −g e3 + R e3 u1 / m.
    let ax = axis[0] * thrust_per_mass;
    let ay = axis[1] * thrust_per_mass;
    let az = axis[2] * thrust_per_mass - params.gravity;
    let [phi_dot, theta_dot, psi_dot] = attitude.euler_rates(&[p, q, r]);
    // Rotational part: I ω̇ = u2 − ω × (I ω), with I diagonal, so
    // ω × (I ω) = [(Izz − Iyy) q r, (Ixx − Izz) r p, (Iyy − Ixx) p q].
    let [ixx, iyy, izz] = params.inertia;
    let p_dot = (u2[0] - (izz - iyy) * q * r) * (1.0 / ixx);
    let q_dot = (u2[1] - (ixx - izz) * r * p) * (1.0 / iyy);
    let r_dot = (u2[2] - (iyy - ixx) * p * q) * (1.0 / izz);
    let mut rate = [0.0; chi::LEN];
    rate[chi::X] = chi[chi::X_D1];
    rate[chi::Y] = chi[chi::Y_D1];
    rate[chi::Z] = chi[chi::Z_D1];
    [rate[chi::PHI], rate[chi::THETA], rate[chi::PSI]] = [phi_dot, theta_dot, psi_dot];
    [rate[chi::X_D1], rate[chi::Y_D1], rate[chi::Z_D1]] = [ax, ay, az];
    [rate[chi::P], rate[chi::Q], rate[chi::R]] = [p_dot, q_dot, r_dot];
    rate
}

/// The acceleration of linear rotor drag, `−R D Rᵀ v` with `D = diag(diagonal)` \[1/s\] at the
/// attitude `attitude` and world-frame velocity `velocity` (m/s): the body-frame velocity damped
/// axis by axis (Faessler, Franchi, Scaramuzza, RA-L 2018; RotorPy's rotor drag `−ω_i K v` per
/// rotor, summed at hover speed, is `diagonal = 4 ω_hover [k_d, k_d, k_z] / m`).
#[inline]
pub fn rotor_drag_acceleration(
    attitude: &Attitude,
    velocity: &[f64; 3],
    diagonal: &[f64; 3],
) -> [f64; 3] {
    let r = attitude.rotation();
    let v = velocity;
    let body: [f64; 3] =
        core::array::from_fn(|j| diagonal[j] * (r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2]));
    core::array::from_fn(|i| -(r[i][0] * body[0] + r[i][1] * body[1] + r[i][2] * body[2]))
}

/// χ̇ under model (1) with linear rotor drag `D = diag(diagonal)` \[1/s\] (module doc):
/// [`state_derivative`] plus [`rotor_drag_acceleration`] on the velocity's derivative.
pub fn state_derivative_with_drag(
    chi: &[f64; 12],
    u1: f64,
    u2: &[f64; 3],
    params: &Params,
    diagonal: &[f64; 3],
) -> [f64; 12] {
    let attitude = Attitude::of_state(chi);
    let mut rate = state_derivative_at(chi, &attitude, u1, u2, params);
    let velocity = [chi[chi::X_D1], chi[chi::Y_D1], chi[chi::Z_D1]];
    let drag = rotor_drag_acceleration(&attitude, &velocity, diagonal);
    for (axis, a) in [chi::X_D1, chi::Y_D1, chi::Z_D1].into_iter().zip(drag) {
        rate[axis] += a;
    }
    rate
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use libm::{cos, sin};

    /// R must equal the product of the three elementary rotations, in the order Z, X, Y; the
    /// oracle is nalgebra's axis-angle rotations, independent of the sines and cosines here.
    #[test]
    fn rotation_is_rz_rx_ry() {
        use nalgebra::{Rotation3, Vector3};
        let (phi, theta, psi) = (0.3, -0.7, 2.1);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), psi)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), phi)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
        let got = rotation(phi, theta, psi);
        for i in 0..3 {
            for j in 0..3 {
                assert_relative_eq!(got[i][j], expected[(i, j)], epsilon = 1e-15);
            }
        }
    }

    /// Euler rates must invert ω = M(φ, θ) Φ̇ as printed below Eq. (1).
    #[test]
    fn euler_rates_invert_m() {
        let (phi, theta) = (0.4, -1.1);
        let rates = [0.7, -0.2, 1.9];
        let (sf, cf, st, ct) = (sin(phi), cos(phi), sin(theta), cos(theta));
        let omega = [
            ct * rates[0] - cf * st * rates[2],
            rates[1] + sf * rates[2],
            st * rates[0] + cf * ct * rates[2],
        ];
        let back = euler_rates(phi, theta, &omega);
        for k in 0..3 {
            assert_relative_eq!(back[k], rates[k], epsilon = 1e-14);
        }
    }

    /// Hover: thrust m g, level attitude, no torque: all accelerations vanish.
    #[test]
    fn hover_is_an_equilibrium() {
        let params = Params::PAPER;
        let mut chi = [0.0; chi::LEN];
        [chi[chi::X], chi[chi::Y], chi[chi::Z], chi[chi::PSI]] = [1.0, 2.0, 3.0, 0.5];
        let d = state_derivative(&chi, params.mass * params.gravity, &[0.0; 3], &params);
        for v in d {
            assert_relative_eq!(v, 0.0, epsilon = 1e-15);
        }
    }

    /// Hand-computed signs: a pure roll +φ tilts the thrust towards −y (R e3 = [0, −sφ, cφ] at
    /// θ = ψ = 0); torques divide by the matching inertia; the gyroscopic term has the sign of
    /// −ω × (I ω).
    #[test]
    fn signs_of_thrust_tilt_torques_and_gyroscopic_term() {
        let params = Params {
            mass: 2.0,
            gravity: 10.0,
            inertia: [1.0, 2.0, 4.0],
        };
        let phi: f64 = 0.2;
        let mut chi = [0.0; chi::LEN];
        chi[chi::PHI] = phi;
        let d = state_derivative(&chi, 20.0, &[3.0, -4.0, 8.0], &params);
        // d = χ̇: d[X_D1] is ẍ, d[P] is ṗ.
        assert_relative_eq!(d[chi::X_D1], 0.0, epsilon = 1e-15);
        assert_relative_eq!(d[chi::Y_D1], -10.0 * sin(phi), epsilon = 1e-14);
        assert_relative_eq!(d[chi::Z_D1], 10.0 * cos(phi) - 10.0, epsilon = 1e-14);
        assert_relative_eq!(d[chi::P], 3.0, epsilon = 1e-15);
        assert_relative_eq!(d[chi::Q], -2.0, epsilon = 1e-15);
        assert_relative_eq!(d[chi::R], 2.0, epsilon = 1e-15);

        // I = diag(1, 2, 4), ω = (1.5, 2, 0.5), no torque, by hand:
        // ṗ = −(Izz − Iyy) q r / Ixx = −2, q̇ = −(Ixx − Izz) r p / Iyy = 1.125,
        // ṙ = −(Iyy − Ixx) p q / Izz = −0.75.
        let mut spinning = [0.0; chi::LEN];
        [spinning[chi::P], spinning[chi::Q], spinning[chi::R]] = [1.5, 2.0, 0.5];
        let d = state_derivative(&spinning, 20.0, &[0.0; 3], &params);
        assert_relative_eq!(d[chi::P], -2.0, epsilon = 1e-15);
        assert_relative_eq!(d[chi::Q], 1.125, epsilon = 1e-15);
        assert_relative_eq!(d[chi::R], -0.75, epsilon = 1e-15);
    }

    #[test]
    fn scaled_changes_mass_and_inertia_only() {
        let p = Params::PAPER.scaled(1.1);
        assert_relative_eq!(p.mass, 0.55, epsilon = 1e-15);
        assert_eq!(p.gravity, 9.81);
        assert_relative_eq!(p.inertia[2], 3.08e-3, epsilon = 1e-15);
        assert_eq!(
            Params::PAPER.to_array(),
            [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3]
        );
    }

    /// Hand-computed drag: level (R = I), v = (1, −2, 3): −D v. Rolled by φ = 90° (R e2 = e3,
    /// R e3 = −e2), the body y axis is the world z axis, so a world-z velocity is damped by dy
    /// and a world-y velocity by dz.
    #[test]
    fn rotor_drag_opposes_the_body_frame_velocity_axis_by_axis() {
        let d = [0.5, 0.25, 2.0];
        let level = Attitude::new(0.0, 0.0, 0.0);
        let a = rotor_drag_acceleration(&level, &[1.0, -2.0, 3.0], &d);
        assert_eq!(a, [-0.5, 0.5, -6.0]);
        let rolled = Attitude::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let a = rotor_drag_acceleration(&rolled, &[0.0, 1.0, 1.0], &d);
        assert_relative_eq!(a[0], 0.0, epsilon = 1e-15);
        assert_relative_eq!(a[1], -2.0, epsilon = 1e-15);
        assert_relative_eq!(a[2], -0.25, epsilon = 1e-15);
        let drag = RotorDrag {
            horizontal: 0.3,
            vertical: 0.1,
        };
        assert_eq!(drag.diagonal(), [0.3, 0.3, 0.1]);
        assert_eq!(drag.to_array(), [0.3, 0.1]);
        let mut chi = [0.0; chi::LEN];
        [chi[chi::X_D1], chi[chi::Z_D1]] = [2.0, -1.0];
        let params = Params::PAPER;
        let with = state_derivative_with_drag(&chi, 5.0, &[0.0; 3], &params, &drag.diagonal());
        let without = state_derivative(&chi, 5.0, &[0.0; 3], &params);
        assert_eq!(with[chi::X_D1], without[chi::X_D1] - 0.6);
        assert_eq!(with[chi::Z_D1], without[chi::Z_D1] + 0.1);
        assert_eq!(with[..chi::X_D1], without[..chi::X_D1]);
    }
}
