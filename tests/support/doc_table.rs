//! A generated table kept between two markers of a document (BENCHMARKS.md): found there by the
//! test that checks it is current, printed or rewritten in place by the example that generates it.
//! Included by `#[path]` from the crates' tests and examples that generate tables.
use std::process::ExitCode;

/// The text between `begin` and `end` in `document`, if it has both.
pub fn table_between<'a>(document: &'a str, begin: &str, end: &str) -> Option<&'a str> {
    let start = document.find(begin)? + begin.len();
    let stop = start + document[start..].find(end)?;
    Some(&document[start..stop])
}

/// Replaces the text between `begin` and `end` in the document at `path` by `table` (written to
/// a temporary file beside it, then renamed over it: never a half-written document).
pub fn write_between(path: &str, begin: &str, end: &str, table: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let old = table_between(&text, begin, end)
        .ok_or_else(|| format!("{path} has no `{}` … `{end}` markers", begin.trim_end()))?;
    let start = old.as_ptr() as usize - text.as_ptr() as usize;
    let updated = format!("{}{table}{}", &text[..start], &text[start + old.len()..]);
    let temporary = format!("{path}.tmp");
    std::fs::write(&temporary, updated).map_err(|e| format!("{temporary}: {e}"))?;
    std::fs::rename(&temporary, path).map_err(|e| format!("{path}: {e}"))
}

/// The command line of a table's example `name`: no argument prints the table, `--write PATH`
/// rewrites it between the markers in PATH; anything else is a usage error (status 2).
pub fn main(name: &str, begin: &str, end: &str, table: impl FnOnce() -> String) -> ExitCode {
    main_tables(name, &[(begin, end)], || vec![table()])
}

/// [`main`] for an example that generates several tables, each between its own `(begin, end)`
/// markers of one document: `tables` gives them in the order of `markers`.
pub fn main_tables(
    name: &str,
    markers: &[(&str, &str)],
    tables: impl FnOnce() -> Vec<String>,
) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => {
            for table in tables() {
                print!("{table}");
            }
            ExitCode::SUCCESS
        }
        [flag, path] if flag == "--write" => {
            let written = markers
                .iter()
                .zip(tables())
                .try_for_each(|((begin, end), table)| write_between(path, begin, end, &table));
            match written {
                Ok(()) => ExitCode::SUCCESS,
                Err(message) => {
                    eprintln!("error: {message}");
                    ExitCode::FAILURE
                }
            }
        }
        _ => {
            eprintln!("usage: {name} [--write BENCHMARKS.md]");
            ExitCode::from(2)
        }
    }
}
