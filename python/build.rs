//! Writes the docstrings of the maps from the IR the `quadflat` build derived (its
//! `$OUT_DIR/generated/flat_maps.ir.json`, handed over as `DEP_QUADFLAT_GENERATED` like the
//! bench crate's baselines: what the extension compiles is what its docstrings describe; the
//! committed `generated/flat_maps.ir.json` is a review copy of it), one text file per map of the
//! IR in `$OUT_DIR/docs/`, included by `src/maps.rs`, so that `help(quadflat.flat_to_state)`
//! reads like the generated Rust doc header.

use std::fmt::Write as _;
use std::path::PathBuf;

use quadflat_codegen::ir::{self, IrFunction, Port};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=DEP_QUADFLAT_GENERATED");
    let generated = PathBuf::from(
        std::env::var_os("DEP_QUADFLAT_GENERATED")
            .expect("the quadflat build script exports its generated directory"),
    );
    let ir_path = generated.join("flat_maps.ir.json");
    println!("cargo:rerun-if-changed={}", ir_path.display());
    let text =
        std::fs::read_to_string(&ir_path).unwrap_or_else(|e| panic!("{}: {e}", ir_path.display()));
    let file = ir::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", ir_path.display()));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR")).join("docs");
    std::fs::create_dir_all(&out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    for function in &file.functions {
        let path = out.join(format!("{}.txt", function.name));
        std::fs::write(&path, docstring(function))
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

fn port_line(port: &Port) -> String {
    let size = if port.size == 1 {
        "scalar".to_string()
    } else {
        format!("{} components", port.size)
    };
    let components = if port.size == 1 {
        String::new()
    } else {
        format!(" Components: {}.", port.components.join(", "))
    };
    format!("    {} ({size}): {}.{components}\n", port.name, port.doc)
}

fn docstring(f: &IrFunction) -> String {
    let mut doc = String::new();
    let _ = writeln!(doc, "{}\n\nPaper: {}.\n", f.summary, f.equations);
    doc.push_str(
        "Each input is one point (a 1-D array of its components) or a batch (an (N, size) \
         array);\n1-D inputs are broadcast over the batch, batched ones must share N. \
         Any array numpy casts\nto float64 safely is accepted, in any memory layout (read in \
         logical order). The loop\nruns in Rust without the GIL.\n\nInputs (keyword names):\n",
    );
    f.inputs.iter().for_each(|p| doc.push_str(&port_line(p)));
    doc.push_str(
        "\nReturns a dict of numpy float64 arrays, by output name (shape (size,) or () for one \
         point,\n(N, size) or (N,) for a batch):\n",
    );
    f.outputs.iter().for_each(|p| doc.push_str(&port_line(p)));
    doc.push_str(
        "\nRaises ValueError (naming the argument) for a complex, object or other dtype, a \
         wrong shape,\nmismatched batch sizes, a non-finite input, or a point outside the \
         maps' domain\n(quadflat::domain, the check of eval_maps: m, g, Ixx, Iyy, Izz > 0, \
         drag >= 0, a thrust\ndirection with z'' + g (+ d_xy z') > 0 and positive thrust, \
         |phi|, |theta| < 90 deg).",
    );
    doc
}
