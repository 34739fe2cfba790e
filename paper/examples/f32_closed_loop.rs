//! The closed-loop table of the f32 controller (BENCHMARKS.md, "f32 controller in closed loop"):
//! the paper's scenarios under both committed readings, flown by the f64 controller, the f32
//! controller and the f64 controller fed the f32 inputs (`paper/tests/support/f32_closed_loop.rs`,
//! which `paper/tests/f32_controller.rs` shares; that test also checks that BENCHMARKS.md holds
//! this table).
//!
//! ```sh
//! cargo run --release -p quadsim-paper --example f32_closed_loop                           # prints it
//! cargo run --release -p quadsim-paper --example f32_closed_loop -- --write BENCHMARKS.md  # rewrites it
//! ```
#[path = "../tests/support/f32_closed_loop.rs"]
mod f32_closed_loop;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let table = f32_closed_loop::table(&f32_closed_loop::flights());
    match args.as_slice() {
        [] => {
            print!("{table}");
            ExitCode::SUCCESS
        }
        [flag, path] if flag == "--write" => match write(path, &table) {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                eprintln!("error: {message}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!("usage: f32_closed_loop [--write BENCHMARKS.md]");
            ExitCode::from(2)
        }
    }
}

/// Replaces the table between the markers of the document at `path`.
fn write(path: &str, table: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let old = f32_closed_loop::table_in(&text).ok_or_else(|| {
        format!(
            "{path} has no `{}` … `{}` markers",
            f32_closed_loop::TABLE_BEGIN.trim_end(),
            f32_closed_loop::TABLE_END
        )
    })?;
    let start = old.as_ptr() as usize - text.as_ptr() as usize;
    let updated = format!("{}{table}{}", &text[..start], &text[start + old.len()..]);
    let temporary = format!("{path}.tmp");
    std::fs::write(&temporary, updated).map_err(|e| format!("{temporary}: {e}"))?;
    std::fs::rename(&temporary, path).map_err(|e| format!("{path}: {e}"))
}
