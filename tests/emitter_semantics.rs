//! The emitted code computes what each CasADi op means (`codegen/IR.md`): `build.rs` emits the
//! op-coverage fixture `tests/fixtures/every_op.ir.json` and this test compiles and runs it.
//!
//! Expected values are written here from the op table with `std`'s math, independently of the
//! emitter's `libm` calls. Arithmetic, selections and comparisons must match bit for bit;
//! transcendental functions may differ from `std` (glibc) by the last bit or two of `libm`
//! (musl's algorithms, < 1 ulp each), so those get 4 ulp-sized relative slack (4 · 2⁻⁵² ≈ 1e-15).
//!
//! The `f32` emission of the same fixture is checked against the `f64` one: on `f32` operands,
//! `+ − × /` and `√` in `f32` are the `f64` results rounded to `f32` (IEEE 754 rounds both
//! correctly, and 53 ≥ 2·24 + 2 bits make the double rounding innocuous), comparisons and
//! selections are exact, and the transcendental functions are within 2 `f32` ulp.

// The fixture's layout constants are emitted for every port; the tests below use a few.
#[allow(dead_code)]
mod every_op {
    include!(concat!(env!("OUT_DIR"), "/fixtures/every_op.rs"));

    pub mod f32 {
        include!(concat!(env!("OUT_DIR"), "/fixtures/every_op_f32.rs"));
    }
}

use every_op::{every_op, layout, LengthError, Map};

const TRANSCENDENTAL_SLACK: f64 = 4.0 * f64::EPSILON;

fn close(actual: f64, expected: f64) -> bool {
    approx::relative_eq!(
        actual,
        expected,
        epsilon = 0.0,
        max_relative = TRANSCENDENTAL_SLACK
    )
}

#[test]
fn unary_ops() {
    for a in [0.3_f64, 0.7, 0.95] {
        let out = every_op(&[a, 0.5], 1.5).unary;
        let exact = [-a, a * a, 2.0 * a, 1.0 / a, a.sqrt(), a.abs()];
        assert_eq!(out[..6], exact, "a = {a}");
        let transcendental = [
            a.sin(),
            a.cos(),
            a.tan(),
            a.asin(),
            a.acos(),
            a.atan(),
            a.exp(),
            a.ln(),
        ];
        for (k, (&actual, expected)) in out[6..14].iter().zip(transcendental).enumerate() {
            assert!(
                close(actual, expected),
                "a = {a}, op {}: {actual} vs {expected}",
                6 + k
            );
        }
        assert_eq!(out[14], 1.0, "sign({a})");
    }
}

#[test]
fn sign_follows_casadi() {
    let sign = |a: f64| every_op(&[a, 1.0], 1.0).unary[14];
    assert_eq!(sign(-2.5), -1.0);
    assert_eq!(sign(1e-300), 1.0);
    // CasADi's sign returns its argument at zero (and NaN): sign(±0) = ±0.
    assert_eq!(sign(0.0).to_bits(), 0.0_f64.to_bits());
    assert_eq!(sign(-0.0).to_bits(), (-0.0_f64).to_bits());
    assert!(sign(f64::NAN).is_nan());
}

#[test]
fn binary_ops() {
    for (a, b, s) in [
        (0.3_f64, 0.7_f64, 1.5_f64),
        (0.7, -0.3, 2.5),
        (0.5, 0.5, -0.5),
    ] {
        let out = every_op(&[a, b], s).binary;
        let indicator = |condition: bool| if condition { 1.0 } else { 0.0 };
        let exact = [a + b, a - b, a * b, a / b];
        assert_eq!(out[..4], exact, "({a}, {b})");
        let transcendental = [a.powf(b), a.powf(s), a.atan2(b), a.hypot(b)];
        for (k, (&actual, expected)) in out[4..8].iter().zip(transcendental).enumerate() {
            assert!(
                close(actual, expected),
                "({a}, {b}, {s}), op {}: {actual} vs {expected}",
                4 + k
            );
        }
        let rest = [
            a.min(b),
            a.max(b),
            a.copysign(b),
            indicator(a < b),
            indicator(a <= b),
            indicator(a == b),
            indicator(a != b),
            b, // IF_ELSE_ZERO with a != 0
        ];
        assert_eq!(out[8..], rest, "({a}, {b})");
    }
    // IF_ELSE_ZERO selects 0 when its condition is 0.
    assert_eq!(every_op(&[0.0, 3.0], 1.0).binary[15], 0.0);
}

#[test]
fn constants_assign_specialised_powers_and_scalar_input() {
    let b = 0.37_f64;
    let out = every_op(&[0.5, b], 7.25);
    // CONSTPOW by 2, 0.5 and -1 is emitted as b*b, sqrt(b), 1/b: exact equals of the pow.
    assert_eq!(out.misc, [-0.1, -0.1 * 1e-30, b * b, b.sqrt(), 1.0 / b]);
    assert_eq!(out.passthrough, 7.25);
}

/// The emitted layout constants name the components in port order, and the by-name dispatch
/// evaluates the same function on concatenated slices (bit-identical), refusing wrong lengths.
#[test]
fn layout_constants_and_dispatch() {
    assert_eq!(layout::x::LEN, 2);
    assert_eq!((layout::x::A, layout::x::B), (0, 1));
    assert_eq!(layout::unary::NAMES[layout::unary::SIGN], "sign");
    assert_eq!(layout::binary::IF_ELSE_ZERO, layout::binary::LEN - 1);

    let map = Map::from_name("every_op").unwrap();
    assert_eq!(
        (map, map.name(), Map::ALL),
        (Map::EveryOp, "every_op", [Map::EveryOp])
    );
    assert_eq!(Map::from_name("every_ops"), None);
    let names: Vec<(&str, usize)> = map.inputs().iter().map(|p| (p.name, p.len)).collect();
    assert_eq!(names, [("x", 2), ("s", 1)]);
    assert_eq!((map.input_len(), map.output_len()), (3, 15 + 16 + 5 + 1));
    assert_eq!((Map::MAX_INPUT_LEN, Map::MAX_OUTPUT_LEN), (3, 37));

    let (x, s) = ([0.3, 0.7], 1.5);
    let direct = every_op(&x, s);
    let mut outputs = vec![f64::NAN; map.output_len()];
    map.evaluate(&[x[0], x[1], s], &mut outputs).unwrap();
    let expected: Vec<f64> = [
        &direct.unary[..],
        &direct.binary,
        &direct.misc,
        &[direct.passthrough],
    ]
    .concat();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&outputs), bits(&expected));

    let before = outputs.clone();
    assert_eq!(
        map.evaluate(&[1.0, 2.0], &mut outputs),
        Err(LengthError::Inputs {
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        map.evaluate(&[1.0, 2.0, 3.0], &mut outputs[1..]),
        Err(LengthError::Outputs {
            expected: 37,
            got: 36
        })
    );
    assert_eq!(
        bits(&outputs),
        bits(&before),
        "a refused call writes nothing"
    );
    assert_eq!(
        LengthError::Inputs {
            expected: 3,
            got: 2
        }
        .to_string(),
        "2 input values for a map that takes 3"
    );
}

/// The f32 fixture against the f64 one (module doc): exact ops are the f64 results rounded,
/// transcendental ones within 2 f32 ulp, the constants rounded once (−0.1 to its nearest f32,
/// times 1e-30's), the dispatch the same function in f32.
#[test]
fn f32_emission_computes_the_same_ops_in_f32() {
    #[allow(clippy::cast_possible_truncation)]
    let round = |x: f64| x as f32;
    for (a, b, s) in [
        (0.3_f32, 0.7_f32, 1.5_f32),
        (0.7, -0.3, 2.5),
        (0.5, 0.5, -0.5),
    ] {
        let single = every_op::f32::every_op(&[a, b], s);
        let double = every_op(&[f64::from(a), f64::from(b)], f64::from(s));
        let pairs = |f: &[f32], d: &[f64]| -> Vec<(f32, f64)> {
            f.iter().copied().zip(d.iter().copied()).collect()
        };
        let unary = pairs(&single.unary, &double.unary);
        let binary = pairs(&single.binary, &double.binary);
        // neg sq twice inv sqrt fabs | sin … log | sign; add sub mul div | pow constpow atan2
        // hypot | fmin … if_else_zero.
        let exact = unary[..6]
            .iter()
            .chain(&unary[14..])
            .chain(&binary[..4])
            .chain(&binary[8..]);
        for &(single, double) in exact {
            assert_eq!(
                single.to_bits(),
                round(double).to_bits(),
                "({a}, {b}): {single} vs {double}"
            );
        }
        for &(single, double) in unary[6..14].iter().chain(&binary[4..8]) {
            let ulp = f64::from(f32::EPSILON) * double.abs();
            assert!(
                (f64::from(single) - double).abs() <= 2.0 * ulp,
                "({a}, {b}): {single} vs {double}"
            );
        }
    }
    let b = 0.37_f32;
    let out = every_op::f32::every_op(&[0.5, b], 7.25);
    let tenth = round(-0.1);
    assert_eq!(
        out.misc,
        [tenth, tenth * round(1e-30), b * b, b.sqrt(), 1.0 / b]
    );
    assert_eq!(out.passthrough, 7.25);

    let mut outputs = vec![f32::NAN; Map::EveryOp.output_len()];
    Map::EveryOp
        .evaluate(&[0.3_f32, 0.7, 1.5], &mut outputs)
        .unwrap();
    let direct = every_op::f32::every_op(&[0.3, 0.7], 1.5);
    let expected: Vec<f32> = [
        &direct.unary[..],
        &direct.binary,
        &direct.misc,
        &[direct.passthrough],
    ]
    .concat();
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&outputs), bits(&expected));
}
