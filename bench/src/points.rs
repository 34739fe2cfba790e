//! Benchmark input points: the inputs of the reference vectors this build's derivation wrote
//! (`$QUADFLAT_GENERATED/reference_vectors.json`, set by `build.rs`; reviewed as
//! `generated/reference_vectors.json`), drawn by the derivation inside the maps' domain (positive
//! thrust, tilt below 90°), so the timings reflect the real domain rather than one lucky point.

use serde::Deserialize;

/// How many points each benchmark cycles through: enough to defeat branch/value prediction
/// specialising on one input, few enough to stay in L1 (64 × 23 doubles ≈ 12 KiB).
pub const COUNT: usize = 64;

/// The reference vectors, embedded so the benchmarks need no path at run time.
const REFERENCE_VECTORS: &str = include_str!(concat!(
    env!("QUADFLAT_GENERATED"),
    "/reference_vectors.json"
));

/// Input of `flat_to_state` and `flat_to_input`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JetInput {
    /// Flat-output jet (18).
    pub jet: [f64; 18],
    /// [m g Ixx Iyy Izz].
    pub params: [f64; 5],
}

/// Input of `state_to_flat`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateInput {
    /// State χ (12).
    pub chi: [f64; 12],
    /// Dynamic-extension state ξ.
    pub xi: f64,
    /// Its rate ξ̇.
    pub xi_dot: f64,
    /// [m g Ixx Iyy Izz].
    pub params: [f64; 5],
}

/// Input of `linearizing_law`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawInput {
    /// Brunovsky state z (14).
    pub z: [f64; 14],
    /// Virtual input v (4).
    pub v: [f64; 4],
    /// [m g Ixx Iyy Izz].
    pub params: [f64; 5],
}

/// The first [`COUNT`] reference inputs of each map.
#[derive(Clone, Debug)]
pub struct Points {
    /// Inputs of `flat_to_state`.
    pub flat_to_state: Vec<JetInput>,
    /// Inputs of `flat_to_input`.
    pub flat_to_input: Vec<JetInput>,
    /// Inputs of `state_to_flat`.
    pub state_to_flat: Vec<StateInput>,
    /// Inputs of `linearizing_law`.
    pub linearizing_law: Vec<LawInput>,
}

/// One reference case. Its `outputs` are skipped: the root package's tests check them against
/// the maps; here only the inputs matter.
#[derive(Deserialize)]
struct Case<I> {
    inputs: I,
}

#[derive(Deserialize)]
struct Functions {
    flat_to_state: Vec<Case<JetInput>>,
    flat_to_input: Vec<Case<JetInput>>,
    state_to_flat: Vec<Case<StateInput>>,
    linearizing_law: Vec<Case<LawInput>>,
}

#[derive(Deserialize)]
struct ReferenceVectors {
    functions: Functions,
}

impl Points {
    /// Parses the embedded reference vectors.
    ///
    /// # Errors
    /// A message if the file does not parse or holds fewer than [`COUNT`] cases for some map.
    pub fn load() -> Result<Self, String> {
        let file: ReferenceVectors = serde_json::from_str(REFERENCE_VECTORS)
            .map_err(|e| format!("reference_vectors.json: {e}"))?;
        let f = file.functions;
        Ok(Self {
            flat_to_state: first_inputs("flat_to_state", f.flat_to_state)?,
            flat_to_input: first_inputs("flat_to_input", f.flat_to_input)?,
            state_to_flat: first_inputs("state_to_flat", f.state_to_flat)?,
            linearizing_law: first_inputs("linearizing_law", f.linearizing_law)?,
        })
    }
}

fn first_inputs<I>(map: &str, cases: Vec<Case<I>>) -> Result<Vec<I>, String> {
    if cases.len() < COUNT {
        return Err(format!(
            "reference_vectors.json: {map} has {} cases, the benchmarks need {COUNT}",
            cases.len()
        ));
    }
    Ok(cases.into_iter().take(COUNT).map(|c| c.inputs).collect())
}
