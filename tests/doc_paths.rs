//! Every file or directory path the Markdown documentation names exists, so that a renamed or
//! deleted file cannot leave the docs pointing at nothing.
//!
//! A *path* is the text of an inline code span or a link target that has a `/`, no whitespace
//! or placeholder (`<…>`, `{…}`, `*`, `...`), and ends in a file extension or in `/` (a
//! directory); a trailing `:line` or `#anchor` is dropped. It must resolve relative to the
//! document, to the repository root, or to a workspace crate's directory (`benches/maps.rs` in
//! BENCHMARKS.md). Not checked, by design: bare file names (`contract.py` beside
//! `codegen/derive.py`), paths under `out/` (what `quadsim` writes, ignored by git) or with an
//! upper-case placeholder component (`OUT/runs.jsonl`), and paths outside the repository
//! (`../shared/paper/`, the paper's text, is not part of it).

use std::fs;
use std::path::{Path, PathBuf};

/// Directories relative to which a path may be written.
const CRATES: [&str; 5] = ["", "codegen", "controller", "sim", "bench"];

/// Directories that hold no documentation of ours.
const SKIPPED_DIRS: [&str; 3] = ["target", "node_modules", "out"];

fn markdown_files(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if entry.file_type().unwrap().is_dir() {
            if !name.starts_with('.') && !SKIPPED_DIRS.contains(&name.as_str()) {
                markdown_files(&path, found);
            }
        } else if name.ends_with(".md") {
            found.push(path);
        }
    }
}

/// The candidate paths of one document: code spans and link targets.
fn candidates(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    // Code spans: text between single backticks on one line (fences are ``` lines, skipped).
    for line in text.lines().filter(|l| !l.trim_start().starts_with("```")) {
        let mut parts = line.split('`');
        parts.next();
        while let (Some(inside), Some(_)) = (parts.next(), parts.next()) {
            out.push(inside.to_string());
        }
    }
    // Link targets: `](target)`.
    while let Some(at) = rest.find("](") {
        rest = &rest[at + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].to_string());
        }
    }
    out
}

/// The path a candidate names, if it is one (see the module documentation).
fn as_path(candidate: &str) -> Option<String> {
    let candidate = candidate.trim();
    if candidate.contains(char::is_whitespace)
        || candidate.contains("://")
        || candidate.contains("...")
        || candidate.contains(['<', '{', '*', '…', '$', '='])
        || !candidate.contains('/')
    {
        return None;
    }
    let mut path = candidate.split('#').next().unwrap_or("");
    if let Some((head, line)) = path.rsplit_once(':') {
        if line.chars().all(|c| c.is_ascii_digit()) {
            path = head;
        }
    }
    let path = path.trim_start_matches("./");
    let name = path.rsplit('/').next().unwrap_or("");
    let is_file = name.rsplit_once('.').is_some_and(|(stem, ext)| {
        !stem.is_empty() && ext.chars().all(|c| c.is_ascii_alphanumeric()) && !ext.is_empty()
    });
    let is_dir = path.ends_with('/');
    let outside = path.starts_with("../") || path.starts_with('/') || path.starts_with("out/");
    // An upper-case component is a placeholder: `OUT/runs.jsonl` is the `--out` directory's.
    let placeholder = path
        .split('/')
        .any(|part| part.len() > 1 && part.chars().all(|c| c.is_ascii_uppercase() || c == '_'));
    ((is_file || is_dir) && !outside && !placeholder).then(|| path.to_string())
}

#[test]
fn every_path_named_in_the_markdown_docs_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut documents = Vec::new();
    markdown_files(root, &mut documents);
    documents.sort();
    assert!(
        documents.iter().any(|d| d.ends_with("README.md")),
        "no Markdown found under {}",
        root.display()
    );
    let mut checked = 0;
    let mut missing = Vec::new();
    for document in &documents {
        let text = fs::read_to_string(document).unwrap();
        let here = document.parent().unwrap();
        for path in candidates(&text).iter().filter_map(|c| as_path(c)) {
            checked += 1;
            let bases = std::iter::once(here.to_path_buf()).chain(CRATES.map(|c| root.join(c)));
            if !bases.into_iter().any(|base| base.join(&path).exists()) {
                let relative = document.strip_prefix(root).unwrap_or(document);
                missing.push(format!("{}: `{path}`", relative.display()));
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} paths found: is the extraction broken?"
    );
    assert!(
        missing.is_empty(),
        "paths named in the docs that do not exist:\n{}",
        missing.join("\n")
    );
}

/// The extraction itself, on a made-up document.
#[test]
fn paths_are_recognised_and_placeholders_are_not() {
    let text = "See `src/maps.rs:12`, [the IR](codegen/IR.md#top), `generated/`, \
                `a/b`, `x / y`, `generated/<file>`, `out/paper/tables.md`, `contract.py`, \
                `../shared/paper/EQUATIONS.md`, `https://example.org/x.md`, `OUT/runs.jsonl`.\n\
                ```\nnot/a/span.rs\n```\n";
    let found: Vec<String> = candidates(text).iter().filter_map(|c| as_path(c)).collect();
    assert_eq!(found, ["src/maps.rs", "generated/", "codegen/IR.md"]);
}
