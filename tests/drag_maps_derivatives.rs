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

use quadflat::maps::layout::drag as d;
use quadflat::maps::{
    drag_flat_to_input, drag_flat_to_state, drag_linearizing_law, drag_state_to_flat,
    flat_to_input, flat_to_state, linearizing_law, split_jet, state_to_flat,
};
use quadflat::model::{state_derivative_with_drag, RotorDrag};
use support::variants::{self, Input, VariantMaps};
use support::{central_difference, max_relative_error, params, trajectories, PARAMS};

const H: f64 = 1e-3;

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

/// The drag maps at one drag and the hand-written model with linear rotor drag.
struct Drag(RotorDrag);

impl VariantMaps for Drag {
    fn name(&self) -> String {
        format!("drag {:?}", self.0.to_array())
    }
    fn flat_to_state(&self, jet: &[f64; 18]) -> ([f64; 12], f64) {
        let state = drag_flat_to_state(jet, &PARAMS, &self.0.to_array());
        (state.chi, state.u1)
    }
    fn flat_to_input(&self, jet: &[f64; 18]) -> Input {
        let i = drag_flat_to_input(jet, &PARAMS, &self.0.to_array());
        Input::new([i.u1, i.u1_dot, i.u1_ddot], i.u2)
    }
    fn state_to_flat(&self, chi: &[f64; 12], xi: f64, xi_dot: f64) -> [f64; 14] {
        drag_state_to_flat(chi, xi, xi_dot, &PARAMS, &self.0.to_array()).z
    }
    fn linearizing_law(&self, z: &[f64; 14], v: &[f64; 4]) -> (f64, [f64; 3]) {
        let law = drag_linearizing_law(z, v, &PARAMS, &self.0.to_array());
        (law.xi_ddot, law.u2)
    }
    fn model(&self, chi: &[f64; 12], u1: f64, u2: &[f64; 3]) -> [f64; 12] {
        state_derivative_with_drag(chi, u1, u2, &params(), &self.0.diagonal())
    }
}

/// The checks of every variant (`support::variants`: finite differences, the model with drag,
/// the inverse map, the linearizing law against the input map) on the drag maps, at both drags.
#[test]
fn the_drag_maps_pass_the_variant_checks() {
    for drag in DRAGS {
        variants::check_all(&Drag(drag));
    }
}

/// The model check of [`variants::flat_state_moves_as_the_model_predicts`] can fail: the paper's maps, and the drag maps with the drag's sign flipped in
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
