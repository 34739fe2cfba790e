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
use quadflat::maps::{flat_to_input, flat_to_state, linearizing_law, state_to_flat};
use quadflat::model::state_derivative;
use support::variants::{self, Input, VariantMaps};
use support::{along_trajectories, params, trajectories, PARAMS};

/// The paper's maps and model (1).
struct Paper;

impl VariantMaps for Paper {
    fn name(&self) -> String {
        "paper".into()
    }
    fn flat_to_state(&self, jet: &[f64; 18]) -> ([f64; 12], f64) {
        let state = flat_to_state(jet, &PARAMS);
        (state.chi, state.u1)
    }
    fn flat_to_input(&self, jet: &[f64; 18]) -> Input {
        let i = flat_to_input(jet, &PARAMS);
        Input::new([i.u1, i.u1_dot, i.u1_ddot], i.u2)
    }
    fn state_to_flat(&self, chi: &[f64; 12], xi: f64, xi_dot: f64) -> [f64; 14] {
        state_to_flat(chi, xi, xi_dot, &PARAMS).z
    }
    fn linearizing_law(&self, z: &[f64; 14], v: &[f64; 4]) -> (f64, [f64; 3]) {
        let law = linearizing_law(z, v, &PARAMS);
        (law.xi_ddot, law.u2)
    }
    fn model(&self, chi: &[f64; 12], u1: f64, u2: &[f64; 3]) -> [f64; 12] {
        state_derivative(chi, u1, u2, &params())
    }
}

/// The checks of every variant (`support::variants`: finite differences, model (1), the inverse
/// map, Eq. (7) against the input map) on the paper's maps.
#[test]
fn the_papers_maps_pass_the_variant_checks() {
    variants::check_all(&Paper);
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
