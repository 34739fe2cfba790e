//! The accuracy table of the f32 maps (BENCHMARKS.md, "f32 maps"): every map in f32 against the
//! f64 one over the reference vectors and seeded in-domain and low-thrust batches
//! (`tests/support/f32_accuracy.rs`, which `tests/f32_maps.rs` shares; that test also checks
//! that BENCHMARKS.md holds this table).
//!
//! ```sh
//! cargo run --release --example f32_accuracy                          # prints the table
//! cargo run --release --example f32_accuracy -- --write BENCHMARKS.md # rewrites it there
//! ```
#[path = "../tests/support/f32_accuracy.rs"]
mod f32_accuracy;

#[path = "../tests/support/doc_table.rs"]
mod doc_table;

use std::process::ExitCode;

fn main() -> ExitCode {
    doc_table::main(
        "f32_accuracy",
        f32_accuracy::TABLE_BEGIN,
        f32_accuracy::TABLE_END,
        || f32_accuracy::table(&f32_accuracy::measure()),
    )
}
