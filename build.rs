//! Regenerates the flat maps on every build whose inputs changed.
//!
//! 1. With `python3` (or `$QUADFLAT_PYTHON`) able to import CasADi, runs the derivation
//!    `codegen/derive.py --out $OUT_DIR/generated` (IR, reference vectors, CasADi C baselines).
//!    Otherwise copies the committed `generated/` inputs there and says why in a cargo warning;
//!    `QUADFLAT_REQUIRE_DERIVATION=1` (set by CI) turns that fallback into a build error.
//! 2. Emits `$OUT_DIR/generated/flat_maps.rs` (the f64 maps and what both scalars share) and
//!    `flat_maps_f32.rs` (the f32 maps) from that IR with `quadflat-codegen`; `src/maps.rs`
//!    includes them. An IR the emitter rejects fails the build with the emitter's message.
//! 3. Emits the op-coverage fixture `tests/fixtures/every_op.ir.json` to
//!    `$OUT_DIR/fixtures/every_op.rs` and `every_op_f32.rs` for the emitter's semantic test.
//!
//! `$OUT_DIR/generated` thus mirrors `generated/` exactly as compiled, and it is what every
//! consumer reads: this package's tests and examples through `env!("QUADFLAT_OUT_DIR")`, the
//! build scripts of dependents (the benchmarks' CasADi C) through `DEP_QUADFLAT_GENERATED`
//! (`links = "quadflat"`). The committed `generated/` is a review copy, kept identical to it by
//! `tests/generated_is_fresh.rs`. Nothing is written outside `OUT_DIR`.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const REQUIRE_DERIVATION: &str = "QUADFLAT_REQUIRE_DERIVATION";
const PYTHON: &str = "QUADFLAT_PYTHON";
/// The committed IR, as named in the generated-file header.
const COMMITTED_IR: &str = "generated/flat_maps.ir.json";
/// The committed derivation outputs the fallback copies: (path in `generated/`, is a directory).
const DERIVED: [(&str, bool); 3] = [
    ("flat_maps.ir.json", false),
    ("reference_vectors.json", false),
    ("casadi_c", true),
];
const FIXTURE: &str = "tests/fixtures/every_op.ir.json";
/// The emission of each scalar and the suffix of its file name (`flat_maps.rs`,
/// `flat_maps_f32.rs`).
type Emitter = fn(&str, &str) -> Result<String, quadflat_codegen::EmitError>;
const EMITTERS: [(Emitter, &str); 2] = [
    (quadflat_codegen::emit, ""),
    (quadflat_codegen::emit_f32, "_f32"),
];

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let root = PathBuf::from(env_var("CARGO_MANIFEST_DIR")?);
    let out_dir = PathBuf::from(env_var("OUT_DIR")?);
    declare_inputs(&root)?;

    let mirror = out_dir.join("generated");
    let required = derivation_required()?;
    reset_dir(&mirror)?;
    let mut ir_origin = "the derived IR";
    if let Err(reason) = derive(&root, &mirror) {
        if required {
            return Err(format!(
                "{REQUIRE_DERIVATION}=1 but the CasADi derivation failed: {reason}"
            ));
        }
        println!(
            "cargo:warning=CasADi derivation not run ({reason}); building the maps from the \
             committed {COMMITTED_IR}"
        );
        reset_dir(&mirror)?;
        ir_origin = "the committed IR";
        for (name, is_dir) in DERIVED {
            copy(
                &root.join("generated").join(name),
                &mirror.join(name),
                is_dir,
            )?;
        }
    }

    let ir = read(&mirror.join("flat_maps.ir.json"))?;
    let fixture = read(&root.join(FIXTURE))?;
    let fixtures = out_dir.join("fixtures");
    fs::create_dir_all(&fixtures).map_err(|e| format!("{}: {e}", fixtures.display()))?;
    for (emit, suffix) in EMITTERS {
        let source = emit(&ir, COMMITTED_IR)
            .map_err(|error| format!("cannot emit the flat maps from {ir_origin}: {error}"))?;
        write(&mirror.join(format!("flat_maps{suffix}.rs")), &source)?;
        let source =
            emit(&fixture, FIXTURE).map_err(|error| format!("cannot emit {FIXTURE}: {error}"))?;
        write(&fixtures.join(format!("every_op{suffix}.rs")), &source)?;
    }

    println!("cargo:rustc-env=QUADFLAT_OUT_DIR={}", mirror.display());
    println!("cargo:generated={}", mirror.display());
    Ok(())
}

/// Tells cargo what this script reads, so it reruns exactly when one of them changes.
fn declare_inputs(root: &Path) -> Result<(), String> {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed={REQUIRE_DERIVATION}");
    println!("cargo:rerun-if-env-changed={PYTHON}");
    let codegen = root.join("codegen");
    let entries = fs::read_dir(&codegen).map_err(|e| format!("{}: {e}", codegen.display()))?;
    let mut python_files: Vec<String> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".py") || name == "requirements.txt")
        .collect();
    python_files.sort();
    for name in python_files {
        println!("cargo:rerun-if-changed=codegen/{name}");
    }
    for (name, _) in DERIVED {
        println!("cargo:rerun-if-changed=generated/{name}");
    }
    println!("cargo:rerun-if-changed={FIXTURE}");
    Ok(())
}

fn derivation_required() -> Result<bool, String> {
    match env::var(REQUIRE_DERIVATION) {
        Err(env::VarError::NotPresent) => Ok(false),
        Ok(value) if value.is_empty() || value == "0" => Ok(false),
        Ok(value) if value == "1" => Ok(true),
        Ok(value) => Err(format!(
            "{REQUIRE_DERIVATION} must be 0 or 1, not `{value}`"
        )),
        Err(error) => Err(format!("{REQUIRE_DERIVATION}: {error}")),
    }
}

/// Runs the derivation into `out`; the error is the reason it could not run or failed.
fn derive(root: &Path, out: &Path) -> Result<(), String> {
    let python = env::var(PYTHON).unwrap_or_else(|_| "python3".to_string());
    let output = Command::new(&python)
        .arg(root.join("codegen").join("derive.py"))
        .arg("--out")
        .arg(out)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(out)
        .output()
        .map_err(|error| format!("`{python}` could not be started: {error}"))?;
    if output.status.success() {
        return Ok(());
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    let last_line = stderr
        .lines()
        .rev()
        .find(|line| !line.trim().is_empty())
        .unwrap_or("no message");
    Err(format!(
        "`{python} codegen/derive.py` exited with {}: {}",
        output.status,
        last_line.trim()
    ))
}

fn env_var(name: &str) -> Result<String, String> {
    env::var(name).map_err(|error| format!("{name}: {error}"))
}

fn reset_dir(dir: &Path) -> Result<(), String> {
    if dir.exists() {
        fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))
}

/// Copies a file, or the files of a directory (not recursive: `generated/casadi_c` is flat).
fn copy(from: &Path, to: &Path, is_dir: bool) -> Result<(), String> {
    let error = |e: std::io::Error| format!("{} → {}: {e}", from.display(), to.display());
    if !is_dir {
        return fs::copy(from, to).map(|_| ()).map_err(error);
    }
    fs::create_dir_all(to).map_err(error)?;
    for entry in fs::read_dir(from).map_err(error)? {
        let entry = entry.map_err(error)?;
        fs::copy(entry.path(), to.join(entry.file_name())).map_err(error)?;
    }
    Ok(())
}

fn read(path: &Path) -> Result<String, String> {
    fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}
