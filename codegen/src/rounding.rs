//! How far a map evaluated in `f32` may be from the same map in `f64`: a forward error bound of
//! the tape, by running error analysis (Wilkinson; Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., §3.3).
//!
//! [`BoundedTape::evaluate`] evaluates a checked tape in `f64` and carries, for every value `v`, a
//! bound `E(v)` on `|v̂ − v|`, where `v̂` is the value the emitted `f32` code computes and `v` the
//! exact one. Each instruction adds its own rounding and passes its operands' bounds on, weighted
//! by the operation's sensitivity, which is where the condition of the map enters:
//!
//! | op | propagated `P` (exact, not first order) |
//! |---|---|
//! | `a ± b` | `A + B` |
//! | `a b` | `|a| B + |b| A + A B` |
//! | `a / b` | `(|b| A + |a| B) / (|b| (|b| − B))`, unbounded if `B ≥ |b|` |
//! | `1/a`, `a²`, `2a`, `−a` | as the quotient, `2|a|A + A²`, `2A`, `A` |
//! | `√a` | `min(A / √a, √A)`, unbounded if `A ≥ a` (the `f32` radicand may be negative) |
//! | `sin a`, `cos a` | `min(A, 2)` |
//! | `atan2(y, x)` | `D / (r − D)` with `r = |(x, y)|`, `D = |(X, Y)|`; unbounded if `D ≥ r` or the operands may cross the branch cut |
//!
//! (`A`, `B`, `X`, `Y` are the operands' bounds; the quotient's and `atan2`'s are the mean value
//! theorem on the segment between the exact and the computed operands.) The result of the
//! operation is then rounded: `E = P + k u (|v| + P)`, with the unit roundoff `u` of `f32`
//! (2⁻²⁴) and `k = 1` for the correctly rounded `+ − × / √` of IEEE 754, `k = 4` (2 ulp, an ulp
//! being at most `2u|v|`) for the sine and cosine the `f32` maps call (`quadflat::f32_math`'s,
//! checked by its tests against the `f64` functions, there because `quadflat`'s build runs this
//! crate) and `libm`'s `atan2f` (checked by this module's tests) — assumptions about those
//! functions, not derived here. Negation, `fabs` and `2a`
//! are exact. The tape's constants start with the error of their rounding to `f32` and the
//! inputs with that of theirs (zero for inputs that are `f32` values).
//!
//! The `f64` evaluation has its own error, bounded by the same rules with `u = 2⁻⁵³`; the bound
//! on `|f32 map − f64 map|` is the sum of the two ([`Bounded::bound`]). The analysis uses the `f64`
//! values in place of the exact ones; they differ by that `f64` bound, some 10⁹ times less than
//! the `f32` one, which changes the bounds by as little. Ops the maps do not use (`POW`, `EXP`,
//! comparisons, …) get an unbounded error: the bound does not claim what it does not derive.

use crate::emit::{live_values, lower};
use crate::ops::{BinaryOp, UnaryOp};
use crate::validate::{Expr, Function, ValueId};

/// Unit roundoff of `f32`, 2⁻²⁴.
pub const F32_UNIT_ROUNDOFF: f64 = 1.0 / 16_777_216.0;
/// Unit roundoff of `f64`, 2⁻⁵³.
pub const F64_UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;
/// The error budget of `libm`'s transcendental functions, in units of the unit roundoff: 2 ulp.
pub const TRANSCENDENTAL_ROUNDINGS: f64 = 4.0;

/// One output component: its `f64` value and the bound on `|f32 value − f64 value|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounded {
    pub value: f64,
    /// `E₃₂ + E₆₄`: the bounds of the `f32` and the `f64` evaluation against the exact value.
    pub bound: f64,
}

/// A value's bound for each of the two evaluations.
#[derive(Clone, Copy, Debug)]
struct Errors {
    f32: f64,
    f64: f64,
}

/// A function's live tape, ready for [`BoundedTape::evaluate`] at many points.
#[derive(Clone, Debug)]
pub struct BoundedTape {
    name: String,
    /// Live values in tape order (after the emitter's lowering: the ops the emitted code runs).
    steps: Vec<(ValueId, Expr)>,
    /// Offset of each input port in the concatenated inputs.
    input_starts: Vec<usize>,
    input_len: usize,
    /// The value of every output component, ports concatenated.
    outputs: Vec<ValueId>,
    /// One more than the largest value id.
    slots: usize,
}

impl BoundedTape {
    #[must_use]
    pub fn new(function: &Function) -> Self {
        let exprs = lower(function);
        let steps: Vec<(ValueId, Expr)> = live_values(function, &exprs)
            .into_iter()
            .map(|id| (id, exprs[&id]))
            .collect();
        let mut input_starts = Vec::with_capacity(function.inputs.len());
        let mut input_len = 0;
        for port in &function.inputs {
            input_starts.push(input_len);
            input_len += port.size;
        }
        BoundedTape {
            name: function.name.clone(),
            slots: steps.iter().map(|&(id, _)| id + 1).max().unwrap_or(0),
            steps,
            input_starts,
            input_len,
            outputs: function.output_values.iter().flatten().copied().collect(),
        }
    }

    /// Evaluates the tape at `inputs` (every input port's components concatenated, as
    /// `Map::evaluate` takes them) and returns every output component (ports concatenated) with
    /// its bound. An input that is not an `f32` value starts with the error of its rounding to
    /// `f32` (the bound then covers the `f32` map at the rounded inputs against the `f64` map at
    /// `inputs`).
    ///
    /// # Panics
    /// If `inputs` does not have the function's total input length.
    #[must_use]
    pub fn evaluate(&self, inputs: &[f64]) -> Vec<Bounded> {
        assert_eq!(inputs.len(), self.input_len, "inputs of `{}`", self.name);
        let unset = (
            f64::NAN,
            Errors {
                f32: f64::NAN,
                f64: f64::NAN,
            },
        );
        let mut values = vec![unset; self.slots];
        for &(id, expr) in &self.steps {
            values[id] = match expr {
                Expr::Input { input, nz } => {
                    let value = inputs[self.input_starts[input] + nz];
                    (
                        value,
                        Errors {
                            f32: rounding_to_f32(value),
                            f64: 0.0,
                        },
                    )
                }
                Expr::Const(value) => (
                    value,
                    Errors {
                        f32: rounding_to_f32(value),
                        f64: 0.0,
                    },
                ),
                Expr::Unary(op, a) => {
                    let (a, ea) = values[a];
                    let (value, [p32, p64], roundings) = unary(op, a, [ea.f32, ea.f64]);
                    (value, rounded(value, p32, p64, roundings))
                }
                Expr::Binary(op, a, b) => {
                    let ((a, ea), (b, eb)) = (values[a], values[b]);
                    let (value, [p32, p64], roundings) =
                        binary(op, a, b, [ea.f32, ea.f64], [eb.f32, eb.f64]);
                    (value, rounded(value, p32, p64, roundings))
                }
            };
        }
        self.outputs
            .iter()
            .map(|&id| {
                let (value, errors) = values[id];
                Bounded {
                    value,
                    bound: errors.f32 + errors.f64,
                }
            })
            .collect()
    }
}

/// [`BoundedTape::evaluate`] of `function` at one point.
///
/// # Panics
/// If `inputs` does not have the function's total input length.
#[must_use]
pub fn evaluate_with_bound(function: &Function, inputs: &[f64]) -> Vec<Bounded> {
    BoundedTape::new(function).evaluate(inputs)
}

/// `|x − fl₃₂(x)|`: what rounding `x` to the nearest `f32` changes.
fn rounding_to_f32(x: f64) -> f64 {
    #[allow(clippy::cast_possible_truncation)] // the rounding is the point
    let rounded = f64::from(x as f32);
    (x - rounded).abs()
}

/// The bounds after rounding a result of propagated bounds `p32`, `p64` that costs `roundings`
/// unit roundoffs (unbounded where the value or a propagated bound is not finite).
fn rounded(value: f64, p32: f64, p64: f64, roundings: f64) -> Errors {
    let bound = |p: f64, unit: f64| {
        let e = p + roundings * unit * (value.abs() + p);
        if e.is_finite() {
            e
        } else {
            f64::INFINITY
        }
    };
    Errors {
        f32: bound(p32, F32_UNIT_ROUNDOFF),
        f64: bound(p64, F64_UNIT_ROUNDOFF),
    }
}

/// `(f64 value, propagated bounds for f32 and f64, roundings of the result)` of a unary op.
fn unary(op: UnaryOp, a: f64, bounds: [f64; 2]) -> (f64, [f64; 2], f64) {
    let each = |f: &dyn Fn(f64) -> f64| bounds.map(f);
    match op {
        UnaryOp::Neg => (-a, bounds, 0.0),
        UnaryOp::Fabs => (a.abs(), bounds, 0.0),
        UnaryOp::Twice => (2.0 * a, each(&|e| 2.0 * e), 0.0),
        UnaryOp::Sq => (a * a, each(&|e| 2.0 * a.abs() * e + e * e), 1.0),
        UnaryOp::Inv => (1.0 / a, each(&|e| quotient(1.0, a, 0.0, e)), 1.0),
        UnaryOp::Sqrt => (
            a.sqrt(),
            each(&|e| {
                if e < a {
                    (e / a.sqrt()).min(e.sqrt())
                } else {
                    f64::INFINITY
                }
            }),
            1.0,
        ),
        UnaryOp::Sin => (a.sin(), each(&|e| e.min(2.0)), TRANSCENDENTAL_ROUNDINGS),
        UnaryOp::Cos => (a.cos(), each(&|e| e.min(2.0)), TRANSCENDENTAL_ROUNDINGS),
        UnaryOp::Tan
        | UnaryOp::Asin
        | UnaryOp::Acos
        | UnaryOp::Atan
        | UnaryOp::Exp
        | UnaryOp::Log
        | UnaryOp::Sign => (f64::NAN, [f64::INFINITY; 2], 0.0),
    }
}

/// `(f64 value, propagated bounds for f32 and f64, roundings of the result)` of a binary op.
fn binary(op: BinaryOp, a: f64, b: f64, ea: [f64; 2], eb: [f64; 2]) -> (f64, [f64; 2], f64) {
    let each = |f: &dyn Fn(f64, f64) -> f64| [f(ea[0], eb[0]), f(ea[1], eb[1])];
    match op {
        BinaryOp::Add => (a + b, each(&|x, y| x + y), 1.0),
        BinaryOp::Sub => (a - b, each(&|x, y| x + y), 1.0),
        BinaryOp::Mul => (a * b, each(&|x, y| a.abs() * y + b.abs() * x + x * y), 1.0),
        BinaryOp::Div => (a / b, each(&|x, y| quotient(a, b, x, y)), 1.0),
        BinaryOp::Atan2 => (
            a.atan2(b),
            each(&|y_error, x_error| {
                let radius = a.hypot(b);
                let distance = y_error.hypot(x_error);
                // The segment from (x, y) to the computed operands may cross the cut x < 0, y = 0.
                let may_cross_cut = b - x_error < 0.0 && a.abs() <= y_error;
                if distance < radius && !may_cross_cut {
                    distance / (radius - distance)
                } else {
                    f64::INFINITY
                }
            }),
            TRANSCENDENTAL_ROUNDINGS,
        ),
        BinaryOp::Pow
        | BinaryOp::ConstPow
        | BinaryOp::Hypot
        | BinaryOp::Fmin
        | BinaryOp::Fmax
        | BinaryOp::Copysign
        | BinaryOp::Lt
        | BinaryOp::Le
        | BinaryOp::Eq
        | BinaryOp::Ne
        | BinaryOp::IfElseZero => (f64::NAN, [f64::INFINITY; 2], 0.0),
    }
}

/// `sup |â/b̂ − a/b|` over `|â − a| ≤ ea`, `|b̂ − b| ≤ eb`: `(|b| ea + |a| eb) / (|b| (|b| − eb))`.
fn quotient(a: f64, b: f64, ea: f64, eb: f64) -> f64 {
    if eb < b.abs() {
        (b.abs() * ea + a.abs() * eb) / (b.abs() * (b.abs() - eb))
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ir, validate};

    /// A one-function IR `f(x[2]) -> y[n]` with the given tape.
    fn function(outputs: usize, n_work: usize, instructions: &[&str]) -> Function {
        let components: Vec<String> = (0..outputs).map(|k| format!("\"y{k}\"")).collect();
        let text = format!(
            r#"{{"generated": "test", "format": "quadflat-ir", "version": 1, "casadi_version": "3.8.2",
            "source_sha256": "abc", "functions": [{{"name": "f", "equations": "Eq. (0)",
            "summary": "Test", "inputs": [{{"name": "x", "size": 2, "doc": "In",
            "components": ["a", "b"]}}], "outputs": [{{"name": "y", "size": {outputs}, "doc": "Out",
            "components": [{}]}}], "n_work": {n_work}, "instructions": [{}]}}]}}"#,
            components.join(","),
            instructions.join(",")
        );
        validate::validate(ir::parse(&text).unwrap())
            .unwrap()
            .functions
            .remove(0)
    }

    const IN0: &str = r#"{"op": "INPUT", "out": 0, "input": 0, "nz": 0}"#;
    const IN1: &str = r#"{"op": "INPUT", "out": 1, "input": 0, "nz": 1}"#;

    /// One rounding of a sum of f32 values: `u |a + b|` (plus the f64 part, 2⁻²⁹ of it).
    #[test]
    fn a_sum_of_f32_values_costs_one_rounding() {
        let add = r#"{"op": "ADD", "out": 2, "in": [0, 1]}"#;
        let out = r#"{"op": "OUTPUT", "in": 2, "output": 0, "nz": 0}"#;
        let f = function(1, 3, &[IN0, IN1, add, out]);
        let [y] = evaluate_with_bound(&f, &[1.5, 0.25])[..] else {
            panic!()
        };
        assert_eq!(y.value, 1.75);
        let expected = (F32_UNIT_ROUNDOFF + F64_UNIT_ROUNDOFF) * 1.75;
        assert!((y.bound - expected).abs() < 1e-6 * expected, "{y:?}");
    }

    /// Cancellation: `(a + b) − a` with `b ≪ a` carries the rounding of `a + b`, relative to
    /// `a`, so its relative bound is about `u |a| / |b|` (the condition of the difference).
    #[test]
    fn cancellation_shows_as_the_condition_of_the_difference() {
        let add = r#"{"op": "ADD", "out": 2, "in": [0, 1]}"#;
        let sub = r#"{"op": "SUB", "out": 2, "in": [2, 0]}"#;
        let out = r#"{"op": "OUTPUT", "in": 2, "output": 0, "nz": 0}"#;
        let f = function(1, 3, &[IN0, IN1, add, sub, out]);
        let y = evaluate_with_bound(&f, &[1000.0, 0.001])[0];
        let relative = y.bound / y.value.abs();
        assert!(relative > 1e6 * F32_UNIT_ROUNDOFF, "{y:?}");
        // And what f32 actually does there is within it.
        let (a, b) = (1000.0_f32, 0.001_f64 as f32);
        let actual = f64::from((a + b) - a);
        assert!((actual - y.value).abs() <= y.bound, "{actual} vs {y:?}");
    }

    /// A quotient by a value whose bound reaches it, and a root of a radicand whose bound
    /// reaches it, are unbounded (the f32 code may divide by zero or take the root of a negative).
    #[test]
    fn singular_operations_are_unbounded() {
        let sub = r#"{"op": "SUB", "out": 2, "in": [0, 1]}"#;
        let div = r#"{"op": "DIV", "out": 2, "in": [0, 2]}"#;
        let sqrt = r#"{"op": "SQRT", "out": 2, "in": [2]}"#;
        let out = r#"{"op": "OUTPUT", "in": 2, "output": 0, "nz": 0}"#;
        // 0.1 is no f32: its rounding error makes 0.1 − 0.1f32 uncertain to the level of itself.
        let tenth_f32 = f64::from(0.1_f32);
        let f = function(1, 3, &[IN0, IN1, sub, div, out]);
        let y = evaluate_with_bound(&f, &[0.1, tenth_f32])[0];
        assert!(y.bound.is_infinite(), "{y:?}");
        let f = function(1, 3, &[IN0, IN1, sub, sqrt, out]);
        assert!(evaluate_with_bound(&f, &[0.1, tenth_f32])[0]
            .bound
            .is_infinite());
        // With f32 inputs the difference is exact in both types: bounded (one rounding of the
        // root).
        let y = evaluate_with_bound(&f, &[1.0, 0.25])[0];
        assert!(
            y.bound.is_finite() && y.bound < 2.0 * F32_UNIT_ROUNDOFF,
            "{y:?}"
        );
    }

    /// The 2-ulp budget of `libm`'s f32 `atan2f` (an error of at most `TRANSCENDENTAL_ROUNDINGS ·
    /// u · |exact|`) holds on a sweep of arguments, against the f64 function at the same
    /// arguments (the assumption of the module doc; `quadflat::f32_math`'s tests check the sine
    /// and cosine against the same constant).
    #[test]
    fn libm_atan2f_is_within_its_budget() {
        let mut worst = 0.0_f64;
        for k in 0..200_000_i32 {
            #[allow(clippy::cast_possible_truncation)]
            let x = ((f64::from(k) - 100_000.0) * 1.37e-4 * f64::from(1 + k % 7)) as f32;
            #[allow(clippy::cast_possible_truncation)]
            let y = ((f64::from(k % 1000) - 500.0) * 0.013 + 1e-3) as f32;
            let exact = libm::atan2(f64::from(y), f64::from(x));
            let got = libm::atan2f(y, x);
            worst = worst.max((f64::from(got) - exact).abs() / (F32_UNIT_ROUNDOFF * exact.abs()));
        }
        assert!(
            worst <= TRANSCENDENTAL_ROUNDINGS,
            "worst {worst} unit roundoffs, budget {TRANSCENDENTAL_ROUNDINGS}"
        );
    }
}
