//! Snapshots of the emitter's output (review them like code: `cargo insta review`) and its
//! determinism.

use std::fs;
use std::path::Path;

fn read(relative: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_op_fixture() {
    let source = quadflat_codegen::emit(
        &read("tests/fixtures/every_op.ir.json"),
        "tests/fixtures/every_op.ir.json",
    )
    .unwrap();
    insta::assert_snapshot!(source);
}

/// The same fixture in f32: what differs from the f64 snapshot is the scalar type, the `libm`
/// names (`sinf`, …), the constants (rounded to f32: `-0.1f32`) and no shared items.
#[test]
fn every_op_fixture_f32() {
    let source = quadflat_codegen::emit_f32(
        &read("tests/fixtures/every_op.ir.json"),
        "tests/fixtures/every_op.ir.json",
    )
    .unwrap();
    insta::assert_snapshot!(source);
}

/// Emitting the IR this build derived twice gives the same text, the one that was compiled, in
/// both scalars. (The real maps need no snapshot of their own: their review copies
/// `generated/flat_maps.rs` and `flat_maps_f32.rs` are one, kept equal to what was compiled by
/// `tests/generated_is_fresh.rs`.)
#[test]
fn emitting_is_deterministic_and_gives_the_compiled_source() {
    let built = Path::new(env!("QUADFLAT_OUT_DIR"));
    let read_built =
        |name: &str| fs::read_to_string(built.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let ir = read_built("flat_maps.ir.json");
    type Emit = fn(&str, &str) -> Result<String, quadflat_codegen::EmitError>;
    let emitters: [(Emit, &str); 2] = [
        (quadflat_codegen::emit, "flat_maps.rs"),
        (quadflat_codegen::emit_f32, "flat_maps_f32.rs"),
    ];
    for (emit, file) in emitters {
        let first = emit(&ir, "generated/flat_maps.ir.json").unwrap();
        let second = emit(&ir, "generated/flat_maps.ir.json").unwrap();
        assert!(first == second, "two emissions of {file} differ");
        assert!(
            first == read_built(file),
            "the compiled {file} is not the emission of the IR beside it"
        );
    }
}

#[test]
fn generated_header() {
    let source =
        fs::read_to_string(Path::new(env!("QUADFLAT_OUT_DIR")).join("flat_maps.rs")).unwrap();
    let first = source.lines().next().unwrap();
    assert!(first.starts_with("// @generated"), "{first}");
    assert!(first.to_lowercase().contains("do not edit"), "{first}");
}
