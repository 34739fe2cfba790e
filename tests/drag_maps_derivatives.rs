//! The flat maps of the model with linear rotor drag (`drag_*`, Faessler, Franchi, Scaramuzza,
//! RA-L 2018), checked as the paper's maps are in `flat_maps_derivatives.rs`: against finite
//! differences and against the hand-written model with drag
//! (`quadflat::model::state_derivative_with_drag`) along the same smooth trajectories, plus the
//! reduction to the paper's maps at zero drag.
//!
//! Step size and tolerance as in `flat_maps_derivatives.rs` (h = 1e-3, 1e-8 relative): the drag
//! terms add products of the jet with d ≤ 1 1/s, of the same order as the terms already there.
//! Two drag models: d_z < d_xy and d_z > d_xy, so that the thrust's along-axis term
//! (d_z − d_xy) z_B·q̇ enters with both signs.

mod support;

use quadflat::maps::layout::{chi, drag as d};
use quadflat::maps::{
    drag_flat_to_input, drag_flat_to_state, drag_linearizing_law, drag_state_to_flat,
    flat_to_input, flat_to_state, linearizing_law, split_jet, state_to_flat,
};
use quadflat::model::{state_derivative_with_drag, RotorDrag};
use support::{
    along_trajectories, central_difference, euler_angular_acceleration, max_relative_error, params,
    trajectories, PARAMS,
};

const H: f64 = 1e-3;
const TOL: f64 = 1e-8;

const DRAGS: [RotorDrag; 2] = [
    RotorDrag {
        horizontal: 0.4,
        vertical: 0.15,
    },
    RotorDrag {
        horizontal: 0.3,
        vertical: 0.9,
    },
];

#[test]
fn thrust_rate_and_acceleration_match_differences_of_thrust() {
    for drag in DRAGS.map(|r| r.to_array()) {
        along_trajectories("drag: u1_dot, u1_ddot vs differences", |traj, t| {
            let out = drag_flat_to_input(&traj.jet(t), &PARAMS, &drag);
            let u1 = |s: f64| drag_flat_to_input(&traj.jet(s), &PARAMS, &drag);
            let du1 = central_difference(|s| [u1(s).u1], t, H);
            let ddu1 = central_difference(|s| [u1(s).u1_dot], t, H);
            vec![
                ("u1_dot", vec![out.u1_dot], du1.to_vec(), TOL, 1.0),
                ("u1_ddot", vec![out.u1_ddot], ddu1.to_vec(), TOL, 1.0),
            ]
        });
    }
}

/// ω̇ implied by the torques, I⁻¹ (u2 − ω × I ω), must be the rate of change of the body rates
/// of the state map (the rotational dynamics are model (1)'s: no drag torque).
#[test]
fn body_acceleration_implied_by_u2_matches_differences_of_rates() {
    let inertia = params().inertia;
    for drag in DRAGS.map(|r| r.to_array()) {
        let rates = |jet: &[f64; 18]| {
            let chi = drag_flat_to_state(jet, &PARAMS, &drag).chi;
            [chi[chi::P], chi[chi::Q], chi[chi::R]]
        };
        along_trajectories("drag: ω̇ vs differences of rates", |traj, t| {
            let jet = traj.jet(t);
            let u2 = drag_flat_to_input(&jet, &PARAMS, &drag).u2;
            let implied = euler_angular_acceleration(u2, rates(&jet), inertia);
            let differenced = central_difference(|s| rates(&traj.jet(s)), t, H);
            vec![("ω̇", implied, differenced.to_vec(), TOL, 1.0)]
        });
    }
}

/// The decisive test that the drag maps invert the model with drag: along any smooth flat
/// trajectory, d/dt χ(σ(t)) equals the hand-written model with linear rotor drag at (χ, u1, u2)
/// from the maps.
#[test]
fn flat_state_moves_as_the_drag_model_predicts() {
    let params = params();
    for drag in DRAGS {
        let (array, diagonal) = (drag.to_array(), drag.diagonal());
        along_trajectories("drag: d/dt χ vs the drag model", |traj, t| {
            let jet = traj.jet(t);
            let state = drag_flat_to_state(&jet, &PARAMS, &array);
            let input = drag_flat_to_input(&jet, &PARAMS, &array);
            assert_eq!(state.u1.to_bits(), input.u1.to_bits(), "u1 differs");
            let model =
                state_derivative_with_drag(&state.chi, input.u1, &input.u2, &params, &diagonal);
            let differenced = central_difference(
                |s| drag_flat_to_state(&traj.jet(s), &PARAMS, &array).chi,
                t,
                H,
            );
            vec![("χ̇", model.to_vec(), differenced.to_vec(), TOL, 1.0)]
        });
    }
}

/// The test above can fail: the paper's maps, and the drag maps with the drag's sign flipped in
/// the model, miss the drag model's χ̇ by far more than the tolerance (worst over the
/// trajectories above 1e-2 relative, the size of d·|q̇| against |q̈|).
#[test]
fn the_drag_model_test_detects_a_missing_or_flipped_drag() {
    let params = params();
    let drag = DRAGS[0];
    let flipped = drag.diagonal().map(|x| -x);
    let (mut paper_worst, mut flipped_worst) = (0.0f64, 0.0f64);
    for traj in trajectories() {
        for t in support::sample_times() {
            let chi_of = |s: f64| flat_to_state(&traj.jet(s), &PARAMS).chi;
            let jet = traj.jet(t);
            let (state, input) = (flat_to_state(&jet, &PARAMS), flat_to_input(&jet, &PARAMS));
            let model = state_derivative_with_drag(
                &state.chi,
                input.u1,
                &input.u2,
                &params,
                &drag.diagonal(),
            );
            let differenced = central_difference(chi_of, t, H);
            paper_worst = paper_worst.max(max_relative_error(&model, &differenced, 1.0).0);

            let array = drag.to_array();
            let chi_of = |s: f64| drag_flat_to_state(&traj.jet(s), &PARAMS, &array).chi;
            let state = drag_flat_to_state(&jet, &PARAMS, &array);
            let input = drag_flat_to_input(&jet, &PARAMS, &array);
            let model =
                state_derivative_with_drag(&state.chi, input.u1, &input.u2, &params, &flipped);
            let differenced = central_difference(chi_of, t, H);
            flipped_worst = flipped_worst.max(max_relative_error(&model, &differenced, 1.0).0);
        }
    }
    println!("paper maps vs drag model {paper_worst:e}, flipped drag {flipped_worst:e}");
    assert!(
        paper_worst > 1e-2,
        "paper maps pass the drag model: {paper_worst:e}"
    );
    assert!(
        flipped_worst > 1e-2,
        "flipped drag passes: {flipped_worst:e}"
    );
}

/// The inverse map recovers z = [σ σ̇ σ̈ σ⁽³⁾ …, ψ ψ̇] from the state and ξ = u1, ξ̇ = u̇1:
/// rounding-level agreement (1e-12).
#[test]
fn drag_state_to_flat_inverts_drag_flat_to_state() {
    for drag in DRAGS.map(|r| r.to_array()) {
        along_trajectories("drag: state_to_flat ∘ flat_to_state", |traj, t| {
            let jet = traj.jet(t);
            let chi = drag_flat_to_state(&jet, &PARAMS, &drag).chi;
            let input = drag_flat_to_input(&jet, &PARAMS, &drag);
            let z = drag_state_to_flat(&chi, input.u1, input.u1_dot, &PARAMS, &drag).z;
            let (expected, _) = split_jet(&jet);
            vec![("z", z.to_vec(), expected.to_vec(), 1e-12, 1.0)]
        });
    }
}

/// The linearizing law on z and v of the same jet reproduces the input map (1e-12).
#[test]
fn drag_linearizing_law_equals_drag_input_map_on_matching_jets() {
    for drag in DRAGS.map(|r| r.to_array()) {
        along_trajectories("drag: linearizing_law vs flat_to_input", |traj, t| {
            let jet = traj.jet(t);
            let (z, v) = split_jet(&jet);
            let law = drag_linearizing_law(&z, &v, &PARAMS, &drag);
            let input = drag_flat_to_input(&jet, &PARAMS, &drag);
            vec![
                ("ξ̈", vec![law.xi_ddot], vec![input.u1_ddot], 1e-12, 1.0),
                ("u2", law.u2.to_vec(), input.u2.to_vec(), 1e-12, 1e-3),
            ]
        });
    }
}

/// At zero drag the variant is the paper's maps bit for bit: every drag term is a product with
/// d = 0 added to the paper's expression (x + 0·y = x), and CasADi keeps the paper's operation
/// order for the rest (also `codegen/selfcheck.py`, on the reference points).
#[test]
fn zero_drag_gives_the_papers_maps_bit_for_bit() {
    let zero = [0.0; d::LEN];
    let bits = |values: &[f64]| values.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut compared = 0;
    for traj in trajectories() {
        for t in support::sample_times() {
            let jet = traj.jet(t);
            let (paper, variant) = (
                flat_to_state(&jet, &PARAMS),
                drag_flat_to_state(&jet, &PARAMS, &zero),
            );
            assert_eq!(
                bits(&paper.chi),
                bits(&variant.chi),
                "{} t = {t}",
                traj.name()
            );
            assert_eq!(paper.u1.to_bits(), variant.u1.to_bits());
            let (paper_in, variant_in) = (
                flat_to_input(&jet, &PARAMS),
                drag_flat_to_input(&jet, &PARAMS, &zero),
            );
            assert_eq!(
                bits(&[
                    paper_in.u1,
                    paper_in.u1_dot,
                    paper_in.u1_ddot,
                    paper_in.u2[0],
                    paper_in.u2[1],
                    paper_in.u2[2]
                ]),
                bits(&[
                    variant_in.u1,
                    variant_in.u1_dot,
                    variant_in.u1_ddot,
                    variant_in.u2[0],
                    variant_in.u2[1],
                    variant_in.u2[2]
                ]),
                "{} t = {t}",
                traj.name()
            );
            let (z, v) = split_jet(&jet);
            let (law, variant_law) = (
                linearizing_law(&z, &v, &PARAMS),
                drag_linearizing_law(&z, &v, &PARAMS, &zero),
            );
            assert_eq!(law.xi_ddot.to_bits(), variant_law.xi_ddot.to_bits());
            assert_eq!(bits(&law.u2), bits(&variant_law.u2));
            let (xi, xi_dot) = (paper_in.u1, paper_in.u1_dot);
            let flat = state_to_flat(&paper.chi, xi, xi_dot, &PARAMS).z;
            let variant_flat = drag_state_to_flat(&paper.chi, xi, xi_dot, &PARAMS, &zero).z;
            assert_eq!(bits(&flat), bits(&variant_flat), "{} t = {t}", traj.name());
            compared += 1;
        }
    }
    assert!(compared > 100);
}
