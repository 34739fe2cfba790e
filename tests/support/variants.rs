//! The checks every model variant's maps must pass, written once over [`VariantMaps`]: the
//! thrust's rates and the body acceleration against finite differences, the flat state moving
//! as the variant's hand-written model predicts, the inverse map inverting the state map, and
//! the linearizing law reproducing the input map. `tests/flat_maps_derivatives.rs` runs them on
//! the paper's maps, `tests/drag_maps_derivatives.rs` on the rotor-drag maps.
use quadflat::maps::layout::chi;
use quadflat::maps::split_jet;

use super::{along_trajectories, central_difference, euler_angular_acceleration, params};

/// Step and tolerance of the finite differences (the derivation in
/// `tests/flat_maps_derivatives.rs`'s header).
const H: f64 = 1e-3;
const TOL: f64 = 1e-8;

/// What the input map gives.
pub struct Input {
    pub u1: f64,
    pub u1_dot: f64,
    pub u1_ddot: f64,
    pub u2: [f64; 3],
}

impl Input {
    /// u1, u̇1, ü1, u2 in this order (as the maps' structs hold them).
    pub fn new([u1, u1_dot, u1_ddot]: [f64; 3], u2: [f64; 3]) -> Self {
        Input {
            u1,
            u1_dot,
            u1_ddot,
            u2,
        }
    }
}

/// One variant's four maps at [`super::PARAMS`] (and its own extra inputs), and its model.
pub trait VariantMaps {
    /// Names the variant in the checks' output.
    fn name(&self) -> String;
    /// χ and u1 of the state map.
    fn flat_to_state(&self, jet: &[f64; 18]) -> ([f64; 12], f64);
    fn flat_to_input(&self, jet: &[f64; 18]) -> Input;
    /// z of the inverse map.
    fn state_to_flat(&self, chi: &[f64; 12], xi: f64, xi_dot: f64) -> [f64; 14];
    /// ξ̈ and u2 of the linearizing law.
    fn linearizing_law(&self, z: &[f64; 14], v: &[f64; 4]) -> (f64, [f64; 3]);
    /// χ̇ of the variant's hand-written model at (χ, u1, u2).
    fn model(&self, chi: &[f64; 12], u1: f64, u2: &[f64; 3]) -> [f64; 12];
}

/// u̇1 and ü1 are the rates of the map's u1 and u̇1 (central differences).
pub fn thrust_rates_match_differences(maps: &impl VariantMaps) {
    along_trajectories(
        &format!("{}: u1_dot, u1_ddot vs differences", maps.name()),
        |traj, t| {
            let out = maps.flat_to_input(&traj.jet(t));
            let du1 = central_difference(|s| [maps.flat_to_input(&traj.jet(s)).u1], t, H);
            let ddu1 = central_difference(|s| [maps.flat_to_input(&traj.jet(s)).u1_dot], t, H);
            vec![
                ("u1_dot", vec![out.u1_dot], du1.to_vec(), TOL, 1.0),
                ("u1_ddot", vec![out.u1_ddot], ddu1.to_vec(), TOL, 1.0),
            ]
        },
    );
}

/// ω̇ implied by the torques, I⁻¹ (u2 − ω × I ω) (Eq. (6); every variant's rotational dynamics
/// are model (1)'s), is the rate of the state map's body rates.
pub fn body_acceleration_matches_differences(maps: &impl VariantMaps) {
    let inertia = params().inertia;
    let rates = |jet: &[f64; 18]| {
        let chi = maps.flat_to_state(jet).0;
        [chi[chi::P], chi[chi::Q], chi[chi::R]]
    };
    along_trajectories(
        &format!("{}: ω̇ vs differences of rates", maps.name()),
        |traj, t| {
            let jet = traj.jet(t);
            let u2 = maps.flat_to_input(&jet).u2;
            let implied = euler_angular_acceleration(u2, rates(&jet), inertia);
            let differenced = central_difference(|s| rates(&traj.jet(s)), t, H);
            vec![("ω̇", implied, differenced.to_vec(), TOL, 1.0)]
        },
    );
}

/// The decisive check that the maps invert the model: along any smooth flat trajectory,
/// d/dt χ(σ(t)) equals the variant's model at (χ, u1, u2) from the maps (whose two u1 agree to
/// the bit).
pub fn flat_state_moves_as_the_model_predicts(maps: &impl VariantMaps) {
    along_trajectories(
        &format!("{}: d/dt χ vs the model", maps.name()),
        |traj, t| {
            let jet = traj.jet(t);
            let (chi, u1) = maps.flat_to_state(&jet);
            let input = maps.flat_to_input(&jet);
            assert_eq!(
                u1.to_bits(),
                input.u1.to_bits(),
                "u1 differs between the maps"
            );
            let model = maps.model(&chi, input.u1, &input.u2);
            let differenced = central_difference(|s| maps.flat_to_state(&traj.jet(s)).0, t, H);
            vec![("χ̇", model.to_vec(), differenced.to_vec(), TOL, 1.0)]
        },
    );
}

/// The inverse map (feedback linearization's) recovers z = [σ σ̇ σ̈ σ⁽³⁾ …, ψ ψ̇] from the state
/// and the dynamic extension ξ = u1, ξ̇ = u̇1. Pure algebra: rounding-level agreement (1e-12).
pub fn state_to_flat_inverts_flat_to_state(maps: &impl VariantMaps) {
    along_trajectories(
        &format!("{}: state_to_flat ∘ flat_to_state", maps.name()),
        |traj, t| {
            let jet = traj.jet(t);
            let chi = maps.flat_to_state(&jet).0;
            let input = maps.flat_to_input(&jet);
            let z = maps.state_to_flat(&chi, input.u1, input.u1_dot);
            let (expected, _) = split_jet(&jet);
            vec![("z", z.to_vec(), expected.to_vec(), 1e-12, 1.0)]
        },
    );
}

/// Eq. (7) on z and v of the same jet reproduces the input map: ξ̈ = ü1 and the same torques.
/// The same expression tree up to CSE: rounding-level agreement (1e-12).
pub fn linearizing_law_equals_input_map(maps: &impl VariantMaps) {
    along_trajectories(
        &format!("{}: linearizing_law vs flat_to_input", maps.name()),
        |traj, t| {
            let jet = traj.jet(t);
            let (z, v) = split_jet(&jet);
            let (xi_ddot, u2) = maps.linearizing_law(&z, &v);
            let input = maps.flat_to_input(&jet);
            vec![
                ("ξ̈", vec![xi_ddot], vec![input.u1_ddot], 1e-12, 1.0),
                ("u2", u2.to_vec(), input.u2.to_vec(), 1e-12, 1e-3),
            ]
        },
    );
}

/// Every check above on `maps`.
pub fn check_all(maps: &impl VariantMaps) {
    thrust_rates_match_differences(maps);
    body_acceleration_matches_differences(maps);
    flat_state_moves_as_the_model_predicts(maps);
    state_to_flat_inverts_flat_to_state(maps);
    linearizing_law_equals_input_map(maps);
}
