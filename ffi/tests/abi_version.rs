//! `QUADFLAT_ABI_VERSION` follows the header: a digest of the declarations of the committed
//! `ffi/include/quadflat.h` (comments and layout of the text left out; `header_is_fresh` checks
//! that the header is the build's) is recorded beside each version in [`HISTORY`]. A change of
//! a type, a field, a function or a constant changes the digest, and this test fails until the
//! version is raised and the pair appended.
use std::fs;
use std::path::Path;

use quadflat_ffi::QUADFLAT_ABI_VERSION;

/// (version, digest of its declarations), oldest first.
const HISTORY: &[(u32, u64)] = &[(1, 0x2dd4_5ee9_3c09_b2df), (2, 0x6bab_bfce_e029_1da3)];

/// The header without its comments, one token run per line, blank lines dropped.
fn declarations(header: &str) -> String {
    let mut out = String::new();
    let mut rest = header;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        rest = rest[start..]
            .find("*/")
            .map_or("", |end| &rest[start + end + 2..]);
    }
    out.push_str(rest);
    out.lines()
        .map(|line| {
            line.split("//")
                .next()
                .unwrap_or("")
                .split_whitespace()
                .collect::<Vec<_>>()
        })
        .filter(|tokens| !tokens.is_empty())
        .map(|tokens| tokens.join(" ") + "\n")
        .collect()
}

/// FNV-1a, 64 bits.
fn digest(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn comments_do_not_change_the_declarations() {
    let a = "/* a\n * b */\nint f(void); // c\n\n  struct S {\n  float x;\n};\n";
    let b = "int   f(void);\nstruct S {\nfloat x;\n};\n";
    assert_eq!(declarations(a), declarations(b));
    assert_ne!(
        declarations(a),
        declarations("int f(int);\nstruct S {\nfloat x;\n};\n")
    );
}

#[test]
fn the_version_is_raised_when_the_declarations_change() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/quadflat.h");
    let header = fs::read_to_string(path).expect("ffi/include/quadflat.h is readable");
    let now = (QUADFLAT_ABI_VERSION, digest(&declarations(&header)));
    assert!(
        HISTORY
            .windows(2)
            .all(|w| w[0].0 < w[1].0 && w[0].1 != w[1].1),
        "HISTORY's versions rise and its digests differ"
    );
    assert_eq!(
        HISTORY.last().copied(),
        Some(now),
        "quadflat.h's declarations are (version, digest) = ({}, {:#018x}): if the digest changed, \
         raise QUADFLAT_ABI_VERSION (ffi/src/abi.rs) and append the pair to HISTORY",
        now.0,
        now.1
    );
}
