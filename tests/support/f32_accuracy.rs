//! The `f32` maps against the `f64` ones, shared by `tests/f32_maps.rs` (which bounds the
//! difference) and `examples/f32_accuracy.rs` (which tabulates it for BENCHMARKS.md).
//!
//! Points: the reference vectors of this build's derivation (drawn by `codegen/reference.py`
//! inside the domain: thrust ≥ 0.3 g, |φ|, |θ| < 80°), seeded batches drawn from the same
//! distributions in Rust, and a batch at low thrust (0.01 g to 0.3 g per unit mass; ξ from 5 mN
//! to 0.5 N for the inverse map), where α = [ẍ, ÿ, z̈ + g] and ξ are small.
//!
//! At each point the `f32` map runs on the inputs rounded to `f32`; it is compared with the `f64`
//! map on the same (rounded) inputs — the arithmetic's own error, bounded by
//! `quadflat_codegen::rounding` — and on the original inputs, which adds the conditioning of
//! the map to the rounding of its inputs (what a controller fed `f32` measurements sees),
//! bounded the same way with each input's rounding as its initial error.
#![allow(dead_code)] // the test and the example use different parts

use quadflat::maps::{self, layout, Map};
use quadflat::testing::XorShift;
use quadflat_codegen::rounding::BoundedTape;

/// Which points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointSet {
    Reference,
    Random,
    LowThrust,
}

impl PointSet {
    pub const ALL: [PointSet; 3] = [PointSet::Reference, PointSet::Random, PointSet::LowThrust];

    pub fn label(self) -> &'static str {
        match self {
            PointSet::Reference => "reference vectors",
            PointSet::Random => "random, in domain",
            PointSet::LowThrust => "random, low thrust",
        }
    }
}

/// Random points per map and batch.
pub const BATCH: usize = 10_000;
/// The batches' seeds (one per map and batch, from this).
pub const SEED: u64 = 1622;

/// One component of one point: the `f32` value and the `f64` values with their bounds.
#[derive(Clone, Copy, Debug)]
pub struct Component {
    pub single: f64,
    /// The `f64` map at the rounded inputs, and the bound on `|single − same|`.
    pub same: f64,
    pub same_bound: f64,
    /// The `f64` map at the original inputs, and the bound on `|single − original|`.
    pub original: f64,
    pub original_bound: f64,
}

/// The IR of this build, as the bound's tapes, one per map in [`Map::ALL`] order.
pub fn tapes() -> Vec<BoundedTape> {
    let text = include_str!(concat!(env!("QUADFLAT_OUT_DIR"), "/flat_maps.ir.json"));
    let module = quadflat_codegen::validate::validate(
        quadflat_codegen::ir::parse(text).expect("the IR parses"),
    )
    .expect("the IR is valid");
    Map::ALL
        .iter()
        .map(|map| {
            let function = module
                .functions
                .iter()
                .find(|f| f.name == map.name())
                .expect("every map has a tape");
            BoundedTape::new(function)
        })
        .collect()
}

/// Every output component of `map` at `inputs`, in `f32` and `f64` (ports concatenated, as
/// `Map::evaluate` writes them).
pub fn compare(map: Map, tape: &BoundedTape, inputs: &[f64]) -> Vec<Component> {
    #[allow(clippy::cast_possible_truncation)] // the rounding to f32 is the point
    let single_inputs: Vec<f32> = inputs.iter().map(|&x| x as f32).collect();
    let rounded: Vec<f64> = single_inputs.iter().map(|&x| f64::from(x)).collect();
    let mut single = vec![0.0_f32; map.output_len()];
    map.evaluate(&single_inputs, &mut single).expect("lengths");
    let mut same = vec![0.0; map.output_len()];
    map.evaluate(&rounded, &mut same).expect("lengths");
    let mut original = vec![0.0; map.output_len()];
    map.evaluate(inputs, &mut original).expect("lengths");
    let same_bound = tape.evaluate(&rounded);
    let original_bound = tape.evaluate(inputs);
    (0..map.output_len())
        .map(|k| Component {
            single: f64::from(single[k]),
            same: same[k],
            same_bound: same_bound[k].bound,
            original: original[k],
            original_bound: original_bound[k].bound,
        })
        .collect()
}

/// `(port, component)` names of the outputs of `map`, in `Map::evaluate`'s order.
pub fn output_names(map: Map) -> Vec<(&'static str, &'static str)> {
    map.outputs()
        .iter()
        .flat_map(|port| {
            port.components
                .iter()
                .map(move |component| (port.name, *component))
        })
        .collect()
}

/// The inputs of every reference vector of `map` (ports concatenated).
pub fn reference_points(map: Map) -> Vec<Vec<f64>> {
    let text = include_str!(concat!(env!("QUADFLAT_OUT_DIR"), "/reference_vectors.json"));
    let doc: serde_json::Value = serde_json::from_str(text).expect("reference vectors are JSON");
    doc["functions"][map.name()]
        .as_array()
        .expect("cases of every map")
        .iter()
        .map(|case| {
            let mut flat = Vec::with_capacity(map.input_len());
            for port in map.inputs() {
                let value = &case["inputs"][port.name];
                match value.as_array() {
                    Some(items) => flat.extend(items.iter().map(|x| x.as_f64().expect("number"))),
                    None => flat.push(value.as_f64().expect("number")),
                }
            }
            flat
        })
        .collect()
}

/// The points of `set` for `map`.
pub fn points(map: Map, set: PointSet) -> Vec<Vec<f64>> {
    match set {
        PointSet::Reference => reference_points(map),
        PointSet::Random | PointSet::LowThrust => {
            let index = Map::ALL.iter().position(|&m| m == map).expect("a map") as u64;
            let seed = SEED + 100 * index + u64::from(set == PointSet::LowThrust);
            let mut sampler = Sampler(XorShift::new(seed));
            (0..BATCH).map(|_| sampler.inputs(map, set)).collect()
        }
    }
}

/// Table I of the paper (g = 9.81): every sampled parameter within ±30 % (`codegen/reference.py`).
const PAPER_PARAMS: [f64; 5] = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3];
/// Magnitude bounds of the jet by order: position (m) … snap; yaw rate, yaw acceleration.
const POSITION_BOUNDS: [f64; 5] = [10.0, 5.0, 8.0, 20.0, 100.0];
const YAW_RATE_BOUNDS: [f64; 2] = [3.0, 10.0];
const MAX_TILT_DEG: f64 = 80.0;

/// The distributions of `codegen/reference.py`, seeded.
struct Sampler(XorShift);

impl Sampler {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * 0.5 * (self.0.symmetric() + 1.0)
    }

    fn params(&mut self) -> [f64; layout::params::LEN] {
        PAPER_PARAMS.map(|p| p * self.uniform(0.7, 1.3))
    }

    fn drag(&mut self) -> [f64; layout::drag::LEN] {
        [self.uniform(0.0, 1.0), self.uniform(0.0, 1.0)]
    }

    /// A jet with |φ|, |θ| < 80° and a thrust per unit mass of at least 0.3 g, or with `low`
    /// of 0.01 g to 0.3 g (rejection sampling, judged by the f64 flat map of the model, with
    /// `drag` if given).
    fn jet(
        &mut self,
        params: &[f64; layout::params::LEN],
        drag: Option<&[f64; layout::drag::LEN]>,
        low: bool,
    ) -> [f64; layout::jet::LEN] {
        use layout::{chi, jet, params as p};
        let weight = params[p::M] * params[p::G];
        let (lo, hi) = if low {
            (0.01, 0.3)
        } else {
            (0.3, f64::INFINITY)
        };
        loop {
            let mut jet = [0.0; jet::LEN];
            for c in 0..3 {
                for (k, bound) in POSITION_BOUNDS.iter().enumerate() {
                    jet[jet::CHAIN_START[c] + k] = bound * self.0.symmetric();
                }
            }
            jet[jet::PSI] = core::f64::consts::PI * self.0.symmetric();
            jet[jet::PSI_D1] = YAW_RATE_BOUNDS[0] * self.0.symmetric();
            jet[jet::PSI_D2] = YAW_RATE_BOUNDS[1] * self.0.symmetric();
            if low {
                // Low thrust: |α| < 0.3 g needs z̈ near −g, ẍ and ÿ small (else almost
                // nothing is accepted).
                let g = params[p::G];
                jet[jet::X_D2] = 0.3 * g * self.0.symmetric();
                jet[jet::Y_D2] = 0.3 * g * self.0.symmetric();
                jet[jet::Z_D2] = -g + 0.3 * g * self.0.symmetric();
            }
            let (state, u1) = match drag {
                None => {
                    let out = maps::flat_to_state(&jet, params);
                    (out.chi, out.u1)
                }
                Some(drag) => {
                    let out = maps::drag_flat_to_state(&jet, params, drag);
                    (out.chi, out.u1)
                }
            };
            let tilt_ok = [chi::PHI, chi::THETA]
                .iter()
                .all(|&i| state[i].abs() < MAX_TILT_DEG.to_radians());
            if tilt_ok && u1 >= lo * weight && u1 < hi * weight {
                return jet;
            }
        }
    }

    /// χ, ξ, ξ̇ of the inverse map's points: |φ|, |θ| < 80°, ξ in `xi_range`.
    fn state(&mut self, xi_range: (f64, f64)) -> ([f64; layout::chi::LEN], f64, f64) {
        let tilt = MAX_TILT_DEG.to_radians();
        let mut chi = [0.0; layout::chi::LEN];
        use layout::chi as c;
        for i in [c::X, c::Y, c::Z] {
            chi[i] = POSITION_BOUNDS[0] * self.0.symmetric();
        }
        chi[c::PHI] = tilt * self.0.symmetric();
        chi[c::THETA] = tilt * self.0.symmetric();
        chi[c::PSI] = core::f64::consts::PI * self.0.symmetric();
        for i in [c::X_D1, c::Y_D1, c::Z_D1] {
            chi[i] = POSITION_BOUNDS[1] * self.0.symmetric();
        }
        for i in [c::P, c::Q, c::R] {
            chi[i] = 3.0 * self.0.symmetric();
        }
        let xi = self.uniform(xi_range.0, xi_range.1);
        (chi, xi, 20.0 * self.0.symmetric())
    }

    /// One point's inputs, concatenated in port order.
    fn inputs(&mut self, map: Map, set: PointSet) -> Vec<f64> {
        let low = set == PointSet::LowThrust;
        let params = self.params();
        let drag = self.drag();
        let drag_model = map.inputs().iter().any(|port| port.name == "drag");
        let model = |inputs: &mut Vec<f64>| {
            inputs.extend(params);
            if drag_model {
                inputs.extend(drag);
            }
        };
        let drag_of_jet = drag_model.then_some(&drag);
        let mut inputs = Vec::with_capacity(map.input_len());
        match map.inputs()[0].name {
            "jet" => inputs.extend(self.jet(&params, drag_of_jet, low)),
            "chi" => {
                let (chi, xi, xi_dot) = self.state(if low { (0.005, 0.5) } else { (0.5, 15.0) });
                inputs.extend(chi);
                inputs.extend([xi, xi_dot]);
            }
            "z" => {
                let (z, v) = maps::split_jet(&self.jet(&params, drag_of_jet, low));
                inputs.extend(z);
                inputs.extend(v);
            }
            other => panic!("no sampler for a map whose first input is `{other}`"),
        }
        model(&mut inputs);
        assert_eq!(inputs.len(), map.input_len(), "{}", map.name());
        inputs
    }
}

/// The error of a component at a point: `|f32 − f64|` over the larger of `|f64|` and `scale`
/// (the component's RMS over its point set), i.e. the relative error, with the component's
/// typical size as the floor where it passes through zero.
pub fn scaled_error(single: f64, double: f64, scale: f64) -> f64 {
    (single - double).abs() / double.abs().max(scale)
}

/// The worst [`scaled_error`] of one output port over one point set, and where it is.
#[derive(Clone, Copy, Debug, Default)]
pub struct Worst {
    pub error: f64,
    pub component: &'static str,
    pub point: usize,
}

impl Worst {
    fn record(&mut self, error: f64, component: &'static str, point: usize) {
        if error > self.error || self.component.is_empty() {
            *self = Worst {
                error,
                component,
                point,
            };
        }
    }
}

/// What [`measure`] finds for one output port of one map over one point set.
#[derive(Clone, Debug)]
pub struct PortStats {
    pub map: Map,
    pub port: &'static str,
    pub set: PointSet,
    /// The f32 map at the rounded inputs against the f64 map at the original inputs.
    pub end_to_end: Worst,
    /// Against the f64 map at the same, rounded inputs: the arithmetic alone.
    pub arithmetic: Worst,
    /// The largest `|f32 − f64| / bound` over both comparisons (≤ 1 where the bound holds).
    pub bound_ratio: f64,
    /// Components (over all points) whose bound is not finite, so it claims nothing there.
    pub unbounded: usize,
}

/// Every map, output port and point set, in that order.
pub fn measure() -> Vec<PortStats> {
    let tapes = tapes();
    let mut stats = Vec::new();
    for (&map, tape) in Map::ALL.iter().zip(&tapes) {
        let names = output_names(map);
        for set in PointSet::ALL {
            let results: Vec<Vec<Component>> = points(map, set)
                .iter()
                .map(|inputs| compare(map, tape, inputs))
                .collect();
            let count = results.len() as f64;
            for port in map.outputs() {
                let mut entry = PortStats {
                    map,
                    port: port.name,
                    set,
                    end_to_end: Worst::default(),
                    arithmetic: Worst::default(),
                    bound_ratio: 0.0,
                    unbounded: 0,
                };
                for (k, &(port_name, component)) in names.iter().enumerate() {
                    if port_name != port.name {
                        continue;
                    }
                    let square = |c: &Vec<Component>| c[k].original * c[k].original;
                    let scale = (results.iter().map(square).sum::<f64>() / count).sqrt();
                    for (point, c) in results.iter().enumerate() {
                        let c = c[k];
                        let end_to_end = scaled_error(c.single, c.original, scale);
                        entry.end_to_end.record(end_to_end, component, point);
                        let arithmetic = scaled_error(c.single, c.same, scale);
                        entry.arithmetic.record(arithmetic, component, point);
                        let ratio = ((c.single - c.same).abs() / c.same_bound)
                            .max((c.single - c.original).abs() / c.original_bound);
                        if !(c.same_bound.is_finite() && c.original_bound.is_finite()) {
                            entry.unbounded += 1;
                        }
                        // 0/0: an exact component (a copied input) with a zero bound.
                        if !ratio.is_nan() {
                            entry.bound_ratio = entry.bound_ratio.max(ratio);
                        }
                    }
                }
                stats.push(entry);
            }
        }
    }
    stats
}

/// The BENCHMARKS.md table of [`measure`]'s statistics: one row per map and output port.
pub fn table(stats: &[PortStats]) -> String {
    let cell = |w: &Worst| format!("{:.1e} `{}` #{}", w.error, w.component, w.point);
    let mut lines = vec![
        "| map | output | reference vectors | random, in domain | random, low thrust | low thrust, arithmetic alone | max \\|Δ\\| / bound |".to_string(),
        "|---|---|---:|---:|---:|---:|---:|".to_string(),
    ];
    for map in Map::ALL {
        for port in map.outputs() {
            let of = |set: PointSet| {
                stats
                    .iter()
                    .find(|s| s.map == map && s.port == port.name && s.set == set)
                    .expect("every map, port and set is measured")
            };
            let ratio = PointSet::ALL
                .iter()
                .map(|&set| of(set).bound_ratio)
                .fold(0.0, f64::max);
            lines.push(format!(
                "| {} | {} | {} | {} | {} | {} | {:.2} |",
                map.name(),
                port.name,
                cell(&of(PointSet::Reference).end_to_end),
                cell(&of(PointSet::Random).end_to_end),
                cell(&of(PointSet::LowThrust).end_to_end),
                cell(&of(PointSet::LowThrust).arithmetic),
                ratio
            ));
        }
    }
    lines.join("\n") + "\n"
}

/// The markers between which BENCHMARKS.md holds [`table`].
pub const TABLE_BEGIN: &str = "<!-- BEGIN f32:maps (cargo run --release --example f32_accuracy -- --write BENCHMARKS.md) -->\n";
pub const TABLE_END: &str = "<!-- END f32:maps -->";

/// The text between the markers of `document`, if it has them.
pub fn table_in(document: &str) -> Option<&str> {
    crate::doc_table::table_between(document, TABLE_BEGIN, TABLE_END)
}
