//! Support for the benchmarks in `benches/`: safe wrappers around the two CasADi C baselines
//! (compiled by `build.rs` from the C the root package's build derived), the benchmark input
//! points (taken from that build's reference vectors, so the timings cover the maps' real domain), and the check that the three
//! implementations of each map agree on those points (so that the benchmarks compare equal work).
//!
//! - [`casadi_c`]: CasADi's C code generator on the same derivation as `quadflat::maps`.
//! - [`paper_literal_c`]: CasADi's C for the paper's equations typed in literally (atan2/tan
//!   forms of Eq. (4), closed-form ü1): what a user would otherwise write.
//! - [`implementations`]: the three implementations of each map behind one trait.
//! - [`points`]: the input points.
//! - [`agreement`]: the three-way agreement check.

pub mod agreement;
mod baseline;
pub mod implementations;
pub mod points;

baseline::casadi_baseline! {
    /// CasADi's own C code generator on the same derivation as `quadflat::maps`
    /// (`generated/casadi_c/flat_maps_casadi.c`).
    casadi_c {
        flat_to_state: casadi_flat_to_state, casadi_flat_to_state_work;
        flat_to_input: casadi_flat_to_input, casadi_flat_to_input_work;
        state_to_flat: casadi_state_to_flat, casadi_state_to_flat_work;
        linearizing_law: casadi_linearizing_law, casadi_linearizing_law_work;
    }
}

baseline::casadi_baseline! {
    /// The paper's equations typed in literally in CasADi, through its C code generator
    /// (`generated/casadi_c/paper_literal.c`).
    paper_literal_c {
        flat_to_state: literal_flat_to_state, literal_flat_to_state_work;
        flat_to_input: literal_flat_to_input, literal_flat_to_input_work;
        state_to_flat: literal_state_to_flat, literal_state_to_flat_work;
        linearizing_law: literal_linearizing_law, literal_linearizing_law_work;
    }
}
