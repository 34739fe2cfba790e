//! The closed-loop tables of the f32 controller (BENCHMARKS.md, "f32 controller in closed loop"):
//! the paper's scenarios under both committed readings, and the estimator's flights, flown by the
//! f64 controller, the f32 controller and the f64 controller fed the f32 inputs
//! (`paper/tests/support/f32_closed_loop.rs`, which `paper/tests/f32_controller.rs` shares; that
//! test also checks that BENCHMARKS.md holds these tables).
//!
//! ```sh
//! cargo run --release -p quadsim-paper --example f32_closed_loop                           # prints them
//! cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md  # rewrites them
//! ```
#[path = "../tests/support/f32_closed_loop.rs"]
mod f32_closed_loop;

#[path = "../../tests/support/doc_table.rs"]
#[allow(dead_code)] // its one-table `main` is the other examples'
mod doc_table;

use std::process::ExitCode;

fn main() -> ExitCode {
    doc_table::main_tables(
        "f32_closed_loop",
        &[
            (f32_closed_loop::TABLE_BEGIN, f32_closed_loop::TABLE_END),
            (
                f32_closed_loop::ESTIMATOR_TABLE_BEGIN,
                f32_closed_loop::ESTIMATOR_TABLE_END,
            ),
        ],
        || {
            vec![
                f32_closed_loop::table(&f32_closed_loop::flights()),
                f32_closed_loop::estimator_table(&f32_closed_loop::estimator_flights()),
            ]
        },
    )
}
