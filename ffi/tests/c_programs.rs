//! The C programs of `ffi/tests/c/`, compiled by the host's C compiler (`$CC`, else `cc`)
//! against `ffi/include/quadflat.h` and linked with this build's `libquadflat_ffi.a` and
//! `libquadflat_ffi.so`, run:
//!
//! - `closed_loop.c`: a loop closed through the C ABI on model (1) in C must converge, statically
//!   and dynamically linked; with the body rates in deg/s (a convention error) it must not; with
//!   the estimator and its accelerometer it must converge, with the accelerometer in g not;
//! - `crazyflie_loop.c` with `examples/crazyflie/controller_quadflat.c`: the Crazyflie
//!   out-of-tree controller, driven through the firmware's types (minimal headers in
//!   `examples/crazyflie/include`) at 1 kHz, must fly the plant along a setpoint trajectory; with
//!   the quaternion given as world-to-body (its conjugate) it must not.
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where cargo put this build's libraries: beside the test executable, in `target/<profile>/deps`
/// (cargo builds every crate type of the library for its integration tests because one of them
/// is an rlib).
fn artifacts() -> PathBuf {
    let exe = std::env::current_exe().expect("the test knows its path");
    let dir = exe.parent().expect("target/<profile>/deps/<test>");
    for lib in ["libquadflat_ffi.a", "libquadflat_ffi.so"] {
        assert!(
            dir.join(lib).exists(),
            "{} not built",
            dir.join(lib).display()
        );
    }
    dir.to_path_buf()
}

#[derive(Clone, Copy)]
enum Link {
    Static,
    Dynamic,
}

/// Compile `sources` (relative to the workspace root) into an executable `name`.
fn compile(name: &str, sources: &[&str], link: Link) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let libs = artifacts();
    let out = libs.join(format!("ffi-test-{name}"));
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let mut cc = Command::new(&compiler);
    cc.args([
        "-std=c11",
        "-O2",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-DCONFIG_CONTROLLER_OOT",
    ])
    .arg("-I")
    .arg(root.join("ffi/include"))
    .arg("-I")
    .arg(root.join("ffi/tests/c"))
    .arg("-I")
    .arg(root.join("examples/crazyflie/include"));
    for source in sources {
        cc.arg(root.join(source));
    }
    cc.arg("-o").arg(&out);
    match link {
        // The static library carries std: link what it needs (rustc --print native-static-libs).
        Link::Static => cc.arg(libs.join("libquadflat_ffi.a")).args([
            "-lgcc_s",
            "-lutil",
            "-lrt",
            "-lpthread",
            "-lm",
            "-ldl",
            "-lc",
        ]),
        // DT_RPATH (not RUNPATH): searched before LD_LIBRARY_PATH, which cargo test sets to
        // target/<profile> too, where a `cargo build` leaves a copy of the library that
        // `cargo test` does not refresh.
        Link::Dynamic => cc
            .arg("-L")
            .arg(&libs)
            .arg(format!("-Wl,--disable-new-dtags,-rpath,{}", libs.display()))
            .args(["-lquadflat_ffi", "-lm"]),
    };
    let status = cc.status().unwrap_or_else(|e| panic!("{compiler}: {e}"));
    assert!(status.success(), "{compiler} failed on {sources:?}");
    out
}

/// Run `program` with `args`: its exit status and output.
fn run(program: &Path, args: &[&str]) -> (i32, String) {
    let output = Command::new(program).args(args).output().unwrap();
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    print!("{text}");
    (output.status.code().unwrap_or(-1), text)
}

#[test]
fn a_c_closed_loop_converges_and_a_convention_error_does_not() {
    let program = compile(
        "closed-loop-static",
        &["ffi/tests/c/closed_loop.c"],
        Link::Static,
    );
    let (status, text) = run(&program, &[]);
    assert_eq!(status, 0, "{text}");
    assert!(text.contains(": converged"), "{text}");
    let (status, text) = run(&program, &["degrees"]);
    assert_eq!(status, 1, "the rates in deg/s were not caught: {text}");
}

#[test]
fn the_c_estimator_closes_the_loop_with_its_accelerometer_and_not_in_g() {
    let program = compile(
        "closed-loop-estimator",
        &["ffi/tests/c/closed_loop.c"],
        Link::Static,
    );
    let (status, text) = run(&program, &["estimator"]);
    assert_eq!(status, 0, "{text}");
    assert!(text.contains("(estimator, accelerometer): "), "{text}");
    assert!(text.contains(": converged"), "{text}");
    let (status, text) = run(&program, &["estimator-in-g"]);
    assert_eq!(status, 1, "the accelerometer in g was not caught: {text}");
}

#[test]
fn the_shared_library_closes_the_same_loop() {
    let program = compile(
        "closed-loop-dynamic",
        &["ffi/tests/c/closed_loop.c"],
        Link::Dynamic,
    );
    let (status, text) = run(&program, &[]);
    assert_eq!(status, 0, "{text}");
}

#[test]
fn the_crazyflie_example_flies_and_a_wrong_quaternion_does_not() {
    let program = compile(
        "crazyflie-loop",
        &[
            "ffi/tests/c/crazyflie_loop.c",
            "examples/crazyflie/controller_quadflat.c",
        ],
        Link::Static,
    );
    let (status, text) = run(&program, &[]);
    assert_eq!(status, 0, "{text}");
    assert!(text.contains(": converged"), "{text}");
    let (status, text) = run(&program, &["conjugate"]);
    assert_eq!(status, 1, "the conjugate quaternion was not caught: {text}");
}
