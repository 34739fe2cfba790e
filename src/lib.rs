//! Differential-flatness maps of a quadrotor, after L. Bascetta and G. P. Incremona, "Design of
//! Sliding Mode Controllers for Quadrotor Vehicles via Flatness-based Feedback and Feedforward
//! Linearization Strategies", ECC 2021.
//!
//! - [`maps`]: the flat maps, Eq. (3)–(7), generated from the CasADi derivation (`build.rs`),
//!   with their layouts ([`maps::layout`]) and a by-name dispatch ([`maps::Map`]).
//! - [`domain`]: the maps' documented domain, checked on the inputs of a [`maps::Map`].
//! - [`f32_math`]: sine, cosine and cube root in `f32` arithmetic only, for the `f32` maps and
//!   controller (on a single-precision FPU).
//! - [`model`]: the quadrotor model, Eq. (1), written by hand (the oracle of the maps).
//! - [`trajectory`]: the helix reference of Section V as a flat-output jet.
//! - `testing` (feature `testing`): support shared by the workspace's tests.
//!
//! From a reference jet to the state, the thrust and the torques that fly it, and back:
//!
//! ```
//! use quadflat::maps::{self, layout::{chi, jet}};
//! use quadflat::model::{state_derivative, Params};
//! use quadflat::trajectory::Helix;
//!
//! let params = Params::PAPER;
//! let reference = Helix::PAPER.jet(7.0);
//! // Eq. (3)–(6): state, thrust and torques along the reference.
//! let state = maps::flat_to_state(&reference, &params.to_array());
//! let input = maps::flat_to_input(&reference, &params.to_array());
//! // Model (1) driven by them accelerates as the reference does.
//! let rate = state_derivative(&state.chi, input.u1, &input.u2, &params);
//! let acceleration = [rate[chi::X_D1], rate[chi::Y_D1], rate[chi::Z_D1]];
//! let wanted = [reference[jet::X_D2], reference[jet::Y_D2], reference[jet::Z_D2]];
//! for (got, want) in acceleration.iter().zip(wanted) {
//!     assert!((got - want).abs() < 1e-12);
//! }
//! // The inverse map recovers the reference's flat state z from the state and the thrust.
//! let z = maps::state_to_flat(&state.chi, input.u1, input.u1_dot, &params.to_array()).z;
//! assert!((z[maps::layout::z::X_D3] - reference[jet::X_D3]).abs() < 1e-9);
//! ```
#![no_std]

// The f32 maps call `quadflat::f32_math` by that path, which then resolves here as in the tests
// that compile the emitter's fixtures.
extern crate self as quadflat;

pub mod domain;
pub mod f32_math;
pub mod maps;
pub mod model;
#[cfg(feature = "testing")]
pub mod testing;
pub mod trajectory;
