//! Cross-language check: every generated map against CasADi's own numeric evaluation of the same
//! derivation, as this build's derivation wrote them (`$QUADFLAT_OUT_DIR/reference_vectors.json`,
//! from `codegen/derive.py` or, without CasADi, the committed copy; the review copy
//! `generated/reference_vectors.json` is kept equal to it by `tests/generated_is_fresh.rs`).
//!
//! Tolerance 1e-12, normwise relative (see `support::max_relative_error`, floor 1e-6 so that
//! exact zeros compare absolutely). The Rust follows CasADi's instruction tape operation by
//! operation, so the only differences are libm's versus the C library's last-bit rounding of
//! sin/cos/atan2/sqrt, amplified by the conditioning of the maps; 1e-12 bounds that with margin
//! while any wrong operation shows up at 1e-3 or worse.

mod support;

use quadflat::maps::Map;
use serde_json::Value;
use support::max_relative_error;

const TOL: f64 = 1e-12;

/// The values of the named ports of `ports` in `values`, concatenated in port order (a scalar is
/// a JSON number, a vector an array of the port's length).
fn concatenated(ports: &[quadflat::maps::Port], values: &Value, what: &str) -> Vec<f64> {
    let mut flat = Vec::new();
    for port in ports {
        let value = &values[port.name];
        match value.as_array() {
            Some(items) => {
                assert_eq!(
                    items.len(),
                    port.len,
                    "{what} `{}`: wrong length",
                    port.name
                );
                flat.extend(items.iter().map(|x| x.as_f64().expect("number")));
            }
            None => {
                assert_eq!(port.len, 1, "{what} `{}`: not an array", port.name);
                flat.push(value.as_f64().expect("number"));
            }
        }
    }
    flat
}

#[test]
fn generated_maps_match_casadi_reference_vectors() {
    let text = include_str!(concat!(env!("QUADFLAT_OUT_DIR"), "/reference_vectors.json"));
    let doc: Value = serde_json::from_str(text).expect("reference vectors are JSON");
    assert_eq!(doc["format"], "quadflat-reference-vectors");
    let functions = doc["functions"].as_object().expect("functions object");
    let mut names: Vec<&str> = functions.keys().map(String::as_str).collect();
    let mut expected: Vec<&str> = Map::ALL.iter().map(|map| map.name()).collect();
    names.sort_unstable();
    expected.sort_unstable();
    assert_eq!(names, expected, "one set of reference vectors per map");

    let mut report = Vec::new();
    for (function, cases) in functions {
        let cases = cases.as_array().expect("cases array");
        assert!(cases.len() >= 50, "{function}: only {} cases", cases.len());
        let map = Map::from_name(function).expect("a map of this name");
        let mut worst = 0.0f64;
        for (k, case) in cases.iter().enumerate() {
            let inputs = concatenated(map.inputs(), &case["inputs"], "input");
            let expected_all = concatenated(map.outputs(), &case["outputs"], "output");
            let mut got_all = vec![0.0; map.output_len()];
            map.evaluate(&inputs, &mut got_all)
                .expect("lengths of the map");
            let mut offset = 0;
            for port in map.outputs() {
                let range = offset..offset + port.len;
                offset += port.len;
                let (got, expected) = (&got_all[range.clone()], &expected_all[range]);
                let (err, at) = max_relative_error(got, expected, 1e-6);
                assert!(
                    err <= TOL,
                    "{function} case {k} output {}[{at}]: rust {} casadi {} (error {err:e})",
                    port.name,
                    got[at],
                    expected[at]
                );
                worst = worst.max(err);
            }
        }
        report.push(format!(
            "{function}: {} cases, worst error {worst:e}",
            cases.len()
        ));
    }
    // Visible with --nocapture; quoted in the closing notes.
    println!("{}", report.join("\n"));
}
