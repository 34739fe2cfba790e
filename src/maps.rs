//! The flat maps of the quadrotor, generated from the CasADi derivation in `codegen/`.
//!
//! `build.rs` derives them symbolically (`codegen/derive.py`, or the committed
//! `generated/flat_maps.ir.json` where CasADi is missing) and emits straight-line Rust with
//! `quadflat-codegen`; the review copy of exactly what is compiled here is
//! `generated/flat_maps.rs`.
//!
//! - [`flat_to_state`]: flat-output jet → state χ and thrust u1, Eq. (3)–(5).
//! - [`flat_to_input`]: jet → u1, u̇1, ü1 and torques u2, Eq. (5)–(6).
//! - [`state_to_flat`]: (χ, ξ, ξ̇) → Brunovsky state z, the inverse map of feedback
//!   linearization.
//! - [`linearizing_law`]: (z, v) → ξ̈ and u2, Eq. (7).
//!
//! Layouts: `jet` = [x ẋ ẍ x⃛ x⁗, y …, z …, ψ ψ̇ ψ̈] (18), `params` = [m g Ixx Iyy Izz],
//! `chi` = [x y z φ θ ψ ẋ ẏ ż p q r] (ZXY Euler angles, R = Rz(ψ) Rx(φ) Ry(θ), body rates),
//! `z` = [x ẋ ẍ x⃛, y ẏ ÿ y⃛, z ż z̈ z⃛, ψ ψ̇] (14), `v` = [x⁗ y⁗ z⁗ ψ̈]. Each is named once, in
//! [`layout`]: e.g. `jet[layout::jet::Z_D2]`, `chi[layout::chi::PHI]`, `layout::z::LEN`, and for
//! the chained layouts `jet` and `z` the start and length of each flat output's chain
//! (`layout::jet::CHAIN_START[c] + k` is the k-th derivative of flat output c = x, y, z, ψ).
//!
//! By name: [`Map`] lists the maps with their [`Port`]s and evaluates one on flat slices
//! ([`Map::evaluate`]), for cross-checks, bindings and benchmarks.
//!
//! ```
//! use quadflat::maps::{layout, Map};
//!
//! // Hover at (1, 2, 3) with yaw 0.25: every derivative zero.
//! let mut jet = [0.0; layout::jet::LEN];
//! jet[layout::jet::X] = 1.0;
//! jet[layout::jet::Y] = 2.0;
//! jet[layout::jet::Z] = 3.0;
//! jet[layout::jet::PSI] = 0.25;
//! let params = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3];
//! let out = quadflat::maps::flat_to_state(&jet, &params);
//! assert_eq!(out.chi[layout::chi::PSI], 0.25);
//! assert!((out.u1 - params[layout::params::M] * params[layout::params::G]).abs() < 1e-14);
//!
//! // The same call by name, on flat slices: inputs jet ++ params, outputs chi ++ u1.
//! let map = Map::from_name("flat_to_state").unwrap();
//! let mut outputs = vec![0.0; map.output_len()];
//! map.evaluate(&[&jet[..], &params[..]].concat(), &mut outputs).unwrap();
//! assert_eq!(outputs[..layout::chi::LEN], out.chi);
//! assert_eq!(outputs[layout::chi::LEN], out.u1);
//! ```
//!
//! # Domain
//! The maps are valid for positive thrust (u1 > 0, i.e. α = [ẍ, ÿ, z̈ + g] ≠ 0) and
//! |φ|, |θ| < 90°. They contain no guards: outside the domain their results are non-finite (or
//! meaningless), and callers must check the domain themselves — [`crate::domain::check`] does,
//! on the inputs of a [`Map`].

// The generated code is straight-line arithmetic on exact float literals: long function bodies
// (pedantic `too_many_lines`) are intended, and a literal equal or close to a constant like π
// (`approx_constant`) is the derivation's exact value, not an approximation typed by hand.
#[allow(clippy::too_many_lines, clippy::approx_constant)]
mod generated {
    include!(concat!(env!("OUT_DIR"), "/generated/flat_maps.rs"));

    /// The maps in `f32`, from the same IR (review copy `generated/flat_maps_f32.rs`): the same
    /// tapes, names and signatures with `f32` for `f64`, every constant of the tape rounded to
    /// `f32` once at emission, `f32` arithmetic throughout ([`crate::f32_math::sincos`],
    /// `libm`'s `atan2f`, `sqrtf`); outputs
    /// in the shared structs (`FlatToState<f32>`, …). Generic code reaches either set through
    /// [`Scalar`] (`R::flat_to_state(&jet, &params)`); their accuracy against the `f64` maps is
    /// in BENCHMARKS.md.
    pub mod f32 {
        include!(concat!(env!("OUT_DIR"), "/generated/flat_maps_f32.rs"));
    }
}

pub use generated::*;

/// The Brunovsky state z and the virtual input v that a flat-output jet determines (Eq. 7–8):
/// per flat output x, y, z, ψ, the derivatives below the highest (z) and the highest (v). In
/// either scalar (every component is copied).
#[must_use]
pub fn split_jet<R: Scalar + Default>(
    jet: &[R; layout::jet::LEN],
) -> ([R; layout::z::LEN], [R; layout::v::LEN]) {
    let mut z = [R::default(); layout::z::LEN];
    let mut v = [R::default(); layout::v::LEN];
    for (c, highest) in v.iter_mut().enumerate() {
        let (from, to, len) = (
            layout::jet::CHAIN_START[c],
            layout::z::CHAIN_START[c],
            layout::z::CHAIN_LEN[c],
        );
        z[to..to + len].copy_from_slice(&jet[from..from + len]);
        *highest = jet[from + len];
    }
    (z, v)
}

#[cfg(test)]
mod tests {
    use super::layout::{jet, v, z};

    /// z and v take every jet component once, by name: z the chains without their last entry,
    /// v the last entries (what the layouts' names say, checked here against `split_jet`).
    #[test]
    fn split_jet_moves_each_component_by_name() {
        let input: [f64; jet::LEN] = core::array::from_fn(|i| i as f64);
        let (flat, virtual_input) = super::split_jet(&input);
        for (k, name) in z::NAMES.iter().enumerate() {
            let at = jet::NAMES.iter().position(|n| n == name).unwrap();
            assert_eq!(flat[k], input[at], "{name}");
        }
        for (k, name) in v::NAMES.iter().enumerate() {
            let at = jet::NAMES.iter().position(|n| n == name).unwrap();
            assert_eq!(virtual_input[k], input[at], "{name}");
        }
        assert_eq!(z::LEN + v::LEN, jet::LEN);
        assert_eq!(
            (z::CHAINS, jet::CHAINS),
            (jet::CHAINS, ["x", "y", "z", "psi"])
        );
    }
}
