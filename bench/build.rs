//! Compiles the two CasADi C baselines the root package's build generated (its
//! `$OUT_DIR/generated/casadi_c/`, handed over as `DEP_QUADFLAT_GENERATED`; the committed
//! `generated/casadi_c/` is a review copy of it) into one static library linked into this crate
//! only, and passes the same directory on as `QUADFLAT_GENERATED` so that `src/points.rs` embeds
//! the reference vectors of that build.
//!
//! Flags, chosen to match what cargo gives the Rust side of the comparison: `-O3` (cargo's bench
//! profile is `opt-level = 3`), no `-march`/`-ffast-math` (the Rust code is compiled for the
//! baseline x86-64 target without fast-math either), and gcc's default `-fmath-errno`/IEEE
//! semantics. `cc` adds `-ffunction-sections -fdata-sections -fPIC -m64`. CasADi's generated code
//! does not use some of its parameters (`iw`, `w`, `mem`), hence the warnings are off.

use std::path::PathBuf;

/// The baselines, relative to the generated directory.
const SOURCES: [&str; 2] = ["casadi_c/flat_maps_casadi.c", "casadi_c/paper_literal.c"];

fn main() {
    let generated = PathBuf::from(
        std::env::var_os("DEP_QUADFLAT_GENERATED")
            .expect("the quadflat build script exports its generated directory"),
    );
    println!("cargo:rerun-if-env-changed=DEP_QUADFLAT_GENERATED");
    println!("cargo:rustc-env=QUADFLAT_GENERATED={}", generated.display());
    let mut build = cc::Build::new();
    build.opt_level(3).warnings(false);
    for source in SOURCES {
        let path = generated.join(source);
        println!("cargo:rerun-if-changed={}", path.display());
        build.file(path);
    }
    build.compile("casadi_baselines");
}
