//! Derivative consistency of the generated flat maps, checked against finite differences and
//! against the hand-written model (1) along smooth trajectories (the paper's helix and seeded
//! random polynomials).
//!
//! Step size and tolerance: the fourth-order central difference with h = 1e-3 has truncation
//! error h⁴ |f⁽⁵⁾| / 30 ≈ 3e-14 |f⁽⁵⁾| and rounding error ≈ 1.5 ε |f| / h ≈ 3e-13 |f|. Along these
//! trajectories |f| and |f⁽⁵⁾| stay below ~1e2 (torques, rates, thrust), so the difference is
//! accurate to ~1e-10. We allow 1e-8 relative (floor 1 for components near zero): any missing or
//! wrong-signed term in a derivative shows up at the 1e-3 level or above, far outside it.

mod support;

use quadflat::maps::layout::{chi, jet, params as p};
use quadflat::maps::{flat_to_input, flat_to_state, linearizing_law, split_jet, state_to_flat};
use quadflat::model::state_derivative;
use support::{
    along_trajectories, central_difference, euler_angular_acceleration, params, trajectories,
    PARAMS,
};

const H: f64 = 1e-3;
const TOL: f64 = 1e-8;

#[test]
fn thrust_rate_and_acceleration_match_differences_of_thrust() {
    along_trajectories(
        "thrust_rate_and_acceleration_match_differences_of_thrust",
        |traj, t| {
            let out = flat_to_input(&traj.jet(t), &PARAMS);
            let du1 = central_difference(|s| [flat_to_input(&traj.jet(s), &PARAMS).u1], t, H);
            let ddu1 = central_difference(|s| [flat_to_input(&traj.jet(s), &PARAMS).u1_dot], t, H);
            vec![
                ("u1_dot", vec![out.u1_dot], du1.to_vec(), TOL, 1.0),
                ("u1_ddot", vec![out.u1_ddot], ddu1.to_vec(), TOL, 1.0),
            ]
        },
    );
}

/// ω̇ implied by Eq. (6), I⁻¹ (u2 − ω × I ω), must be the rate of change of the body rates of
/// the state map (4).
#[test]
fn body_acceleration_implied_by_u2_matches_differences_of_rates() {
    let inertia = params().inertia;
    let rates = |jet: &[f64; 18]| {
        let chi = flat_to_state(jet, &PARAMS).chi;
        [chi[chi::P], chi[chi::Q], chi[chi::R]]
    };
    along_trajectories(
        "body_acceleration_implied_by_u2_matches_differences_of_rates",
        |traj, t| {
            let jet = traj.jet(t);
            let u2 = flat_to_input(&jet, &PARAMS).u2;
            let implied = euler_angular_acceleration(u2, rates(&jet), inertia);
            let differenced = central_difference(|s| rates(&traj.jet(s)), t, H);
            vec![("ω̇", implied, differenced.to_vec(), TOL, 1.0)]
        },
    );
}

/// The decisive test that the flat maps invert the model: along any smooth flat trajectory,
/// d/dt χ(σ(t)) must equal model (1) evaluated at (χ, u1, u2) from the maps.
#[test]
fn flat_state_moves_as_model_one_predicts() {
    let params = params();
    along_trajectories("flat_state_moves_as_model_one_predicts", |traj, t| {
        let jet = traj.jet(t);
        let state = flat_to_state(&jet, &PARAMS);
        let input = flat_to_input(&jet, &PARAMS);
        assert_eq!(
            state.u1.to_bits(),
            input.u1.to_bits(),
            "u1 differs between maps"
        );
        let model = state_derivative(&state.chi, input.u1, &input.u2, &params);
        let differenced = central_difference(|s| flat_to_state(&traj.jet(s), &PARAMS).chi, t, H);
        vec![("χ̇", model.to_vec(), differenced.to_vec(), TOL, 1.0)]
    });
}

/// The inverse map (used by feedback linearization) recovers z = [σ σ̇ σ̈ σ⁽³⁾ …, ψ ψ̇] from the
/// state and the dynamic extension ξ = u1, ξ̇ = u̇1. Pure algebra, so the tolerance is rounding:
/// 1e-12 relative.
#[test]
fn state_to_flat_inverts_flat_to_state() {
    along_trajectories("state_to_flat_inverts_flat_to_state", |traj, t| {
        let jet = traj.jet(t);
        let chi = flat_to_state(&jet, &PARAMS).chi;
        let input = flat_to_input(&jet, &PARAMS);
        let z = state_to_flat(&chi, input.u1, input.u1_dot, &PARAMS).z;
        let (expected, _) = split_jet(&jet);
        vec![("z", z.to_vec(), expected.to_vec(), 1e-12, 1.0)]
    });
}

/// Eq. (7) on z and v taken from the same jet must reproduce the input map: ξ̈ = ü1 and the same
/// torques. Same expression tree up to CSE, so rounding-level agreement (1e-12) is expected.
#[test]
fn linearizing_law_equals_input_map_on_matching_jets() {
    along_trajectories(
        "linearizing_law_equals_input_map_on_matching_jets",
        |traj, t| {
            let jet = traj.jet(t);
            let (z, v) = split_jet(&jet);
            let law = linearizing_law(&z, &v, &PARAMS);
            let input = flat_to_input(&jet, &PARAMS);
            vec![
                ("ξ̈", vec![law.xi_ddot], vec![input.u1_ddot], 1e-12, 1.0),
                ("u2", law.u2.to_vec(), input.u2.to_vec(), 1e-12, 1e-3),
            ]
        },
    );
}

/// The paper's closed form, ü1 = m / √(αᵀα) · [αᵀγ + βᵀβ − (αᵀβ)² / (αᵀα)], typed in here
/// independently of the derivation.
#[test]
fn thrust_acceleration_equals_papers_closed_form() {
    let (m, g) = (PARAMS[p::M], PARAMS[p::G]);
    along_trajectories(
        "thrust_acceleration_equals_papers_closed_form",
        |traj, t| {
            let jet = traj.jet(t);
            let alpha = [jet[jet::X_D2], jet[jet::Y_D2], jet[jet::Z_D2] + g];
            let beta = [jet[jet::X_D3], jet[jet::Y_D3], jet[jet::Z_D3]];
            let gamma = [jet[jet::X_D4], jet[jet::Y_D4], jet[jet::Z_D4]];
            let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let aa = dot(&alpha, &alpha);
            let ab = dot(&alpha, &beta);
            let closed = m / aa.sqrt() * (dot(&alpha, &gamma) + dot(&beta, &beta) - ab * ab / aa);
            let generated = flat_to_input(&jet, &PARAMS).u1_ddot;
            vec![("ü1", vec![generated], vec![closed], 1e-12, 1.0)]
        },
    );
}

/// Sanity of the test inputs: the random polynomials really exercise the maps (non-zero thrust
/// rate, body rates and torques), so the checks above are not comparing zeros with zeros.
#[test]
fn trajectories_exercise_every_term() {
    for traj in trajectories().into_iter().skip(1) {
        let jet = traj.jet(0.7);
        let input = flat_to_input(&jet, &PARAMS);
        let chi = flat_to_state(&jet, &PARAMS).chi;
        assert!(input.u1_dot.abs() > 1e-3, "{}: u1_dot ≈ 0", traj.name());
        assert!(input.u1_ddot.abs() > 1e-3, "{}: u1_ddot ≈ 0", traj.name());
        let rate = chi[chi::P..=chi::R]
            .iter()
            .map(|w| w * w)
            .sum::<f64>()
            .sqrt();
        assert!(rate > 1e-2, "{}: body rates ≈ 0", traj.name());
        let torque = input.u2.iter().map(|u| u * u).sum::<f64>().sqrt();
        assert!(torque > 1e-5, "{}: torques ≈ 0", traj.name());
        let tilt = chi[chi::PHI].abs().max(chi[chi::THETA].abs());
        assert!(
            tilt < 80f64.to_radians(),
            "{}: tilt {tilt} outside the domain",
            traj.name()
        );
    }
}
