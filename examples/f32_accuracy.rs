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

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let table = f32_accuracy::table(&f32_accuracy::measure());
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
            eprintln!("usage: f32_accuracy [--write BENCHMARKS.md]");
            ExitCode::from(2)
        }
    }
}

/// Replaces the table between the markers of the document at `path`.
fn write(path: &str, table: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let old = f32_accuracy::table_in(&text).ok_or_else(|| {
        format!(
            "{path} has no `{}` … `{}` markers",
            f32_accuracy::TABLE_BEGIN.trim_end(),
            f32_accuracy::TABLE_END
        )
    })?;
    let start = old.as_ptr() as usize - text.as_ptr() as usize;
    let updated = format!("{}{table}{}", &text[..start], &text[start + old.len()..]);
    let temporary = format!("{path}.tmp");
    std::fs::write(&temporary, updated).map_err(|e| format!("{temporary}: {e}"))?;
    std::fs::rename(&temporary, path).map_err(|e| format!("{path}: {e}"))
}
