//! Monte Carlo campaigns: the paper mentions "an extensive simulation campaign" without details;
//! this draws, per run, the plant's mass and inertia errors and the disturbance amplitudes and
//! phases, runs the scenarios in parallel (rayon) and summarises the indexes.
//!
//! Determinism: run i draws from a ChaCha8 generator seeded with the campaign seed on stream i,
//! always in the same order and for every quantity (a disabled draw is discarded, so enabling
//! one does not change the others). A run's result therefore depends only on (campaign, i),
//! whatever the thread count, the shard or the machine.
//!
//! Past one machine (modules `shard` and `merge`): a campaign is split into shards `K/N` (run i
//! belongs to shard `i mod N + 1`); each shard streams its finished runs to a JSON Lines file as they
//! complete (so an interrupted shard keeps them and `--resume` continues it), and merging the
//! shards' streams gives the campaign's `campaign.json` and summary, identical to the unsharded
//! run's, which is itself the merge of its single shard.

mod merge;
mod shard;
mod verify;

pub use merge::{
    merge, read_stream, read_stream_with, CampaignOutput, MergeError, ShardStream, StreamReader,
    StreamTail,
};
pub use shard::{
    run_shard_to_file, shard_records, Shard, ShardReport, StreamHeader, STREAM_FILE, STREAM_FORMAT,
};

use crate::disturbance::SinusoidalDisturbance;
use crate::metrics::Axes;
use crate::run::RunOutcome;
use crate::scenario::{self, Scenario, ScenarioError, ScenarioFile};
use quad_controller::schema::invalid;
use quad_controller::Params;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Most runs a campaign may have (`--runs` or `runs`): 10⁸, a hundred times the largest
/// campaign the project plans (10⁶). Shards stream their runs, so a shard's memory does not grow
/// with the count; [`merge`] holds every record (≈ 350 bytes each: 349 MB for 10⁶ runs).
pub const MAX_RUNS: usize = 100_000_000;

/// Most worker threads a campaign shard runs on (`--threads`, the Python binding's `threads`).
pub const MAX_THREADS: usize = 1024;

/// Ranges of the per-run draws (each uniform); `None` keeps the base scenario's value.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Draws {
    /// Plant mass / nominal mass.
    pub mass_factor: Option<[f64; 2]>,
    /// Plant inertia / nominal inertia (one factor for the three axes).
    pub inertia_factor: Option<[f64; 2]>,
    /// Du1 \[N\].
    pub force_amplitude: Option<[f64; 2]>,
    /// Du2 [N m].
    pub moment_amplitude: Option<[f64; 2]>,
    /// Draw each of the six disturbance phases uniformly in [−π, π).
    pub random_phases: bool,
}

impl Draws {
    /// The campaign used without a file or `[draws]` table: ±10 % mass and inertia errors (both
    /// signs of the paper's 10 %), amplitudes from 50 % to 150 % of the paper's, random phases.
    pub fn standard() -> Self {
        let p = SinusoidalDisturbance::PAPER;
        Draws {
            mass_factor: Some([0.9, 1.1]),
            inertia_factor: Some([0.9, 1.1]),
            force_amplitude: Some([0.5 * p.force_amplitude, 1.5 * p.force_amplitude]),
            moment_amplitude: Some([0.5 * p.moment_amplitude, 1.5 * p.moment_amplitude]),
            random_phases: true,
        }
    }
}

impl Draws {
    /// What run `index` of a campaign seeded `seed` draws, component by component of
    /// [`RunDraw::values`]: the drawn value, or `None` where the base scenario's value is kept.
    /// One uniform variate per component is consumed whether or not it is drawn (module
    /// documentation), so a run's draws depend on (seed, index) only.
    pub fn drawn(&self, seed: u64, index: usize) -> [Option<f64>; RunDraw::LEN] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64);
        let phases = self
            .random_phases
            .then_some([-core::f64::consts::PI, core::f64::consts::PI]);
        let ranges = [
            self.mass_factor,
            self.inertia_factor,
            self.force_amplitude,
            self.moment_amplitude,
            phases,
            phases,
            phases,
            phases,
            phases,
            phases,
        ];
        // `map` visits the components in order: the variates are consumed in that order.
        ranges.map(|range| {
            let u: f64 = rng.random();
            range.map(|[lo, hi]| lo + (hi - lo) * u)
        })
    }
}

/// A campaign file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    /// A paper scenario name (e.g. "fb_perturbed") or a scenario file path relative to the
    /// campaign file.
    base: Option<String>,
    /// Overrides of the base scenario, `KEY=VALUE` as `quadsim run --set` takes them.
    set: Option<Vec<String>>,
    runs: Option<usize>,
    seed: Option<u64>,
    /// Absent: [`Draws::standard`]; present: only the listed draws are on.
    draws: Option<Draws>,
}

/// The top-level keys of a campaign file that a scenario file never has (how a campaign file
/// given as a `base` is recognised).
const CAMPAIGN_ONLY_KEYS: [&str; 5] = ["base", "set", "runs", "seed", "draws"];

/// A resolved campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// The scenario every run starts from (overrides applied).
    pub base: Scenario,
    /// The `KEY=VALUE` overrides applied to the base scenario.
    pub overrides: Vec<String>,
    /// Number of runs.
    pub runs: usize,
    /// Master seed.
    pub seed: u64,
    /// What is drawn per run.
    pub draws: Draws,
}

/// What identifies a campaign: two shard streams with equal fingerprints are parts of one
/// campaign, and [`merge`] refuses any others. `base_digest` covers the resolved base scenario
/// (every value, after the overrides), so a base file edited between shards is caught too.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fingerprint {
    /// Base scenario name.
    pub base: String,
    /// FNV-1a (64 bit, hex) of the resolved base scenario's `Debug` text (floats in it are
    /// printed shortest-round-trip, so equal text means equal values).
    pub base_digest: String,
    /// Overrides applied to the base.
    pub overrides: Vec<String>,
    /// What is drawn per run.
    pub draws: Draws,
    /// Master seed.
    pub seed: u64,
    /// Number of runs.
    pub runs: usize,
}

/// FNV-1a, 64 bit: a stable digest (no dependency, same value on every platform and build).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Default base scenario: the paper's feedback-linearized perturbed run ...
pub const DEFAULT_BASE: &str = "fb_perturbed";

/// ... with every HOSM time scale at λ = 2: as printed (λ = 1), `fb_perturbed` diverges at
/// t = 0.47 s and so does every run of a campaign on it (REPRODUCTION.md), which would measure
/// nothing; at λ = 2 the base runs to the end.
pub const DEFAULT_OVERRIDES: &[&str] = &["controller.time_scales=[2,2,2,2]"];

fn paper_scenario(name: &str, overrides: &[String]) -> Option<Result<Scenario, ScenarioError>> {
    scenario::PAPER_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| scenario::parse_with_overrides(text, n, overrides))
}

fn default_overrides() -> Vec<String> {
    DEFAULT_OVERRIDES.iter().map(|o| o.to_string()).collect()
}

/// A draw range `[low, high]`: finite, `low <= high`, and `low > 0` (`positive`) or `low >= 0`.
/// Numbers are printed shortest-round-trip (`{:?}`).
fn check_range(key: &str, r: Option<[f64; 2]>, positive: bool) -> Result<(), ScenarioError> {
    let low_ok = |lo: f64| if positive { lo > 0.0 } else { lo >= 0.0 };
    match r {
        Some([lo, hi]) if !(lo.is_finite() && hi.is_finite() && low_ok(lo) && lo <= hi) => {
            Err(invalid(
                key,
                format!("[{lo:?}, {hi:?}]"),
                &format!(
                    "[low, high], finite, with {} low <= high",
                    if positive { "0 <" } else { "0 <=" }
                ),
            )
            .into())
        }
        _ => Ok(()),
    }
}

/// Every draw range of `draws` ([`check_range`]); `prefix` goes before the keys `draws.…`.
fn check_draws(draws: &Draws, prefix: &str) -> Result<(), ScenarioError> {
    for (key, range, positive) in [
        ("draws.mass_factor", draws.mass_factor, true),
        ("draws.inertia_factor", draws.inertia_factor, true),
        ("draws.force_amplitude", draws.force_amplitude, false),
        ("draws.moment_amplitude", draws.moment_amplitude, false),
    ] {
        check_range(&format!("{prefix}{key}"), range, positive)?;
    }
    Ok(())
}

/// The run count, checked against [1, [`MAX_RUNS`]]; `source` names where it came from
/// (`--runs`, or the file's key `runs`).
fn check_runs(runs: usize, source: &str) -> Result<usize, ScenarioError> {
    if (1..=MAX_RUNS).contains(&runs) {
        Ok(runs)
    } else {
        Err(invalid(source, runs, &format!("1 <= runs <= {MAX_RUNS}")).into())
    }
}

/// 1-based line of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Checks that `path`, named as `base` by `campaign_file`, is a scenario file, without echoing
/// any of its text: a campaign file is said to be one, and a file that is not a scenario gets
/// the schema's message (which names keys, never quotes lines) and a line number.
fn check_base_file(campaign_file: &Path, base: &str, path: &Path) -> Result<(), ScenarioError> {
    let text = scenario::read_text_file(path)?;
    let Err(e) = scenario::from_document::<ScenarioFile>(&text) else {
        return Ok(());
    };
    let table = toml::from_str::<toml::Table>(&text).ok();
    let head = format!(
        "{}: `base` = {base:?} ({})",
        campaign_file.display(),
        path.display()
    );
    let at = e.error.span().map_or(String::new(), |s| {
        format!(" (line {})", line_of(&text, s.start))
    });
    Err(ScenarioError::Parse(match table {
        Some(t) if CAMPAIGN_ONLY_KEYS.iter().any(|k| t.contains_key(*k)) => format!(
            "{head} is a campaign file, not a scenario: a campaign's `base` is a paper scenario \
             name or a scenario file"
        ),
        Some(_) => format!(
            "{head} is not a scenario file: {}{}{at}",
            if e.path.is_empty() {
                String::new()
            } else {
                format!("key `{}`: ", e.path)
            },
            e.error.message()
        ),
        None => format!("{head} is not a TOML scenario file{at}"),
    }))
}

impl Campaign {
    /// The default campaign (no file): [`DEFAULT_BASE`] with [`DEFAULT_OVERRIDES`] and the
    /// default draws; `runs` is checked as `--runs`.
    pub fn default_with(runs: usize, seed: u64) -> Result<Self, ScenarioError> {
        let overrides = default_overrides();
        let base =
            paper_scenario(DEFAULT_BASE, &overrides).expect("DEFAULT_BASE is a paper scenario")?;
        Ok(Campaign {
            base,
            overrides,
            runs: check_runs(runs, "--runs")?,
            seed,
            draws: Draws::standard(),
        })
    }

    /// Reads a campaign file; `runs` / `seed` given on the command line override the file's.
    /// Errors name their source: the file and key, or the flag.
    pub fn load(
        path: &Path,
        runs: Option<usize>,
        seed: Option<u64>,
    ) -> Result<Self, ScenarioError> {
        let text = scenario::read_text_file(path)?;
        let file: CampaignFile = scenario::from_document(&text).map_err(|e| {
            ScenarioError::Parse(format!(
                "{}: {}",
                path.display(),
                scenario::cut_lines(&e.to_string())
            ))
        })?;
        // An error of one of the file's own keys names the file.
        let in_file = |r: Result<(), ScenarioError>| {
            r.map_err(|e| ScenarioError::Parse(format!("{}: {e}", path.display())))
        };
        // Without `base`, the default base and, unless `set` says otherwise, its overrides; a
        // named base is taken as it is unless `set` is given.
        let overrides = match (&file.base, file.set) {
            (_, Some(set)) => set,
            (None, None) => default_overrides(),
            (Some(_), None) => Vec::new(),
        };
        let base_name = file.base.unwrap_or_else(|| DEFAULT_BASE.to_string());
        // An error of a `set` entry names the file and the entry, `set[i]`.
        let in_set = |e: ScenarioError| match e {
            ScenarioError::Override { index, source, .. } => ScenarioError::Parse(format!(
                "{}: key `set[{index}]` = {:?}: {source}",
                path.display(),
                scenario::echo(&overrides[index])
            )),
            ScenarioError::OverrideSyntax { assignment, why } => {
                let index = overrides
                    .iter()
                    .position(|o| scenario::echo(o) == assignment)
                    .unwrap_or(0);
                ScenarioError::Parse(format!(
                    "{}: key `set[{index}]` = {assignment:?}: {why}",
                    path.display()
                ))
            }
            other => other,
        };
        let base = match paper_scenario(&base_name, &overrides) {
            Some(s) => s.map_err(in_set)?,
            None => {
                let dir = path.parent().unwrap_or_else(|| Path::new("."));
                let base_path = dir.join(&base_name);
                check_base_file(path, &base_name, &base_path)?;
                scenario::load_with_overrides(&base_path, &overrides).map_err(|e| match e {
                    e @ (ScenarioError::Override { .. } | ScenarioError::OverrideSyntax { .. }) => {
                        in_set(e)
                    }
                    // The base file's own error (a parse error names it already).
                    ScenarioError::Parse(message) => ScenarioError::Parse(message),
                    other => ScenarioError::Parse(format!(
                        "{}: `base` = {base_name:?} ({}): {other}",
                        path.display(),
                        base_path.display()
                    )),
                })?
            }
        };
        let draws = file.draws.unwrap_or_else(Draws::standard);
        in_file(check_draws(&draws, ""))?;
        let runs = match (runs, file.runs) {
            (Some(r), _) => check_runs(r, "--runs")?,
            (None, Some(r)) => {
                in_file(check_runs(r, "runs").map(drop))?;
                r
            }
            (None, None) => 100,
        };
        Ok(Campaign {
            base,
            overrides,
            runs,
            seed: seed.or(file.seed).unwrap_or(0),
            draws,
        })
    }

    /// The campaign of `quadsim campaign [FILE] [--runs N] [--seed S]`: the file's (flags
    /// overriding it), or without a file the default one (100 runs, seed 0 unless given).
    pub fn resolve(
        file: Option<&Path>,
        runs: Option<usize>,
        seed: Option<u64>,
    ) -> Result<Self, ScenarioError> {
        match file {
            Some(f) => Campaign::load(f, runs, seed),
            None => Campaign::default_with(runs.unwrap_or(100), seed.unwrap_or(0)),
        }
    }

    /// What identifies this campaign (see [`Fingerprint`]).
    pub fn fingerprint(&self) -> Fingerprint {
        Fingerprint {
            base: self.base.name().to_string(),
            base_digest: format!("{:016x}", fnv1a64(format!("{:?}", self.base).as_bytes())),
            overrides: self.overrides.clone(),
            draws: self.draws.clone(),
            seed: self.seed,
            runs: self.runs,
        }
    }

    /// The scenario of run `index` and what was drawn for it (an error only if a draw range
    /// admits values the scenario refuses).
    pub fn run_scenario(&self, index: usize) -> Result<(Scenario, RunDraw), ScenarioError> {
        let drawn = self.draws.drawn(self.seed, index);
        let nominal = self.base.controller().nominal;
        let base_mass_factor = self.base.plant().mass / nominal.mass;
        let base_inertia_factor = self.base.plant().inertia[0] / nominal.inertia[0];
        let mass_factor = drawn[0].unwrap_or(base_mass_factor);
        let inertia_factor = drawn[1].unwrap_or(base_inertia_factor);
        let base_dist = self
            .base
            .disturbance()
            .copied()
            .unwrap_or(SinusoidalDisturbance::PAPER);
        let force_amplitude = drawn[2].unwrap_or(base_dist.force_amplitude);
        let moment_amplitude = drawn[3].unwrap_or(base_dist.moment_amplitude);
        let mut phases = [0.0; 6];
        for (i, slot) in phases.iter_mut().enumerate() {
            let current = if i < 3 {
                base_dist.force_phases[i]
            } else {
                base_dist.moment_phases[i - 3]
            };
            *slot = drawn[4 + i].unwrap_or(current);
        }
        let plant = Params {
            mass: nominal.mass * mass_factor,
            inertia: nominal.inertia.map(|i| i * inertia_factor),
            ..*self.base.plant()
        };
        let disturbance_drawn = self.draws.force_amplitude.is_some()
            || self.draws.moment_amplitude.is_some()
            || self.draws.random_phases;
        let disturbance = if self.base.disturbance().is_some() || disturbance_drawn {
            Some(SinusoidalDisturbance {
                force_amplitude,
                moment_amplitude,
                frequency_hz: base_dist.frequency_hz,
                force_phases: [phases[0], phases[1], phases[2]],
                moment_phases: [phases[3], phases[4], phases[5]],
            })
        } else {
            self.base.disturbance().copied()
        };
        // Campaign runs keep only their indexes: record the time series at 1 Hz.
        let s = self
            .base
            .clone()
            .with_name(self.base.name().numbered(index))
            .with_plant(plant)?
            .with_disturbance(disturbance)?
            .with_output_rate(1.0)?;
        let draw = RunDraw {
            mass_factor,
            inertia_factor,
            force_amplitude: s.disturbance().map_or(0.0, |d| d.force_amplitude),
            moment_amplitude: s.disturbance().map_or(0.0, |d| d.moment_amplitude),
            phases,
        };
        Ok((s, draw))
    }
}

/// What run i drew.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunDraw {
    /// Plant mass / nominal.
    pub mass_factor: f64,
    /// Plant inertia / nominal.
    pub inertia_factor: f64,
    /// Du1 \[N\].
    pub force_amplitude: f64,
    /// Du2 [N m].
    pub moment_amplitude: f64,
    /// Force phases then moment phases \[rad\].
    pub phases: [f64; 6],
}

impl RunDraw {
    /// Number of [`RunDraw::values`].
    pub const LEN: usize = 10;

    /// The keys of [`RunDraw::values`] in a record, for messages.
    pub const KEYS: [&'static str; RunDraw::LEN] = [
        "draw.mass_factor",
        "draw.inertia_factor",
        "draw.force_amplitude",
        "draw.moment_amplitude",
        "draw.phases[0]",
        "draw.phases[1]",
        "draw.phases[2]",
        "draw.phases[3]",
        "draw.phases[4]",
        "draw.phases[5]",
    ];

    /// Mass and inertia factors, force and moment amplitudes, the six phases.
    pub fn values(&self) -> [f64; RunDraw::LEN] {
        let p = self.phases;
        [
            self.mass_factor,
            self.inertia_factor,
            self.force_amplitude,
            self.moment_amplitude,
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
        ]
    }
}

/// The result of one campaign run: one line of a shard's JSON Lines stream, one element of
/// `campaign.json`'s `runs`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    /// Run index.
    pub index: usize,
    /// Its draws.
    pub draw: RunDraw,
    /// Diverged?
    pub diverged: bool,
    /// Divergence time and cause.
    pub divergence: Option<(f64, String)>,
    /// ISE per axis; `None` when the run diverged.
    pub ise: Option<Axes>,
    /// ISI; `None` when the run diverged.
    pub isi: Option<f64>,
    /// Max |error| per axis over the window; `None` when the run diverged.
    pub max_abs_error: Option<Axes>,
}

impl RunResult {
    /// The record of run `index` from its draws and its outcome.
    pub fn new(index: usize, draw: RunDraw, o: RunOutcome) -> Self {
        RunResult {
            index,
            draw,
            diverged: o.divergence.is_some(),
            divergence: o.divergence.map(|d| (d.time, d.cause.to_string())),
            ise: o.metrics.map(|m| m.ise),
            isi: o.metrics.map(|m| m.isi),
            max_abs_error: o.metrics.map(|m| m.max_abs),
        }
    }
}

/// Summary statistics of one quantity over the runs that did not diverge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    /// Number of values.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1).
    pub std: f64,
    /// Minimum.
    pub min: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
    /// Maximum.
    pub max: f64,
}

/// Quantile by linear interpolation between order statistics (type 7, as NumPy's default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

impl Stats {
    /// Statistics of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Stats> {
        if values.is_empty() {
            return None;
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = if values.len() > 1 {
            values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Some(Stats {
            count: values.len(),
            mean,
            std: var.sqrt(),
            min: sorted[0],
            q05: quantile(&sorted, 0.05),
            q50: quantile(&sorted, 0.5),
            q95: quantile(&sorted, 0.95),
            max: sorted[sorted.len() - 1],
        })
    }
}

/// Campaign summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Base scenario name.
    pub base: String,
    /// Overrides applied to the base.
    pub overrides: Vec<String>,
    /// Runs.
    pub runs: usize,
    /// Seed.
    pub seed: u64,
    /// Fraction of diverged runs.
    pub divergence_rate: f64,
    /// Per quantity (ise_x, …, isi, max_abs_x, …) statistics over the non-diverged runs.
    pub stats: Vec<(String, Option<Stats>)>,
}

/// A named scalar of a run result (`None` for a diverged run).
type Quantity = (&'static str, fn(&RunResult) -> Option<f64>);

/// Summary statistics of a campaign's results (in run order: the sums are taken in that order).
pub fn summarize(campaign: &Fingerprint, results: &[RunResult]) -> Summary {
    let diverged = results.iter().filter(|r| r.diverged).count();
    let column = |f: fn(&RunResult) -> Option<f64>| {
        Stats::of(&results.iter().filter_map(f).collect::<Vec<_>>())
    };
    let quantities: [Quantity; 9] = [
        ("ise_x", |r| r.ise.map(|a| a.x)),
        ("ise_y", |r| r.ise.map(|a| a.y)),
        ("ise_z", |r| r.ise.map(|a| a.z)),
        ("ise_psi", |r| r.ise.map(|a| a.psi)),
        ("isi", |r| r.isi),
        ("max_abs_x", |r| r.max_abs_error.map(|a| a.x)),
        ("max_abs_y", |r| r.max_abs_error.map(|a| a.y)),
        ("max_abs_z", |r| r.max_abs_error.map(|a| a.z)),
        ("max_abs_psi", |r| r.max_abs_error.map(|a| a.psi)),
    ];
    Summary {
        base: campaign.base.clone(),
        overrides: campaign.overrides.clone(),
        runs: results.len(),
        seed: campaign.seed,
        divergence_rate: if results.is_empty() {
            0.0
        } else {
            diverged as f64 / results.len() as f64
        },
        stats: quantities
            .iter()
            .map(|(name, f)| (name.to_string(), column(*f)))
            .collect(),
    }
}

/// The summary as a Markdown table.
pub fn summary_markdown(s: &Summary) -> String {
    let with = if s.overrides.is_empty() {
        String::new()
    } else {
        format!(" with `{}`", s.overrides.join("`, `"))
    };
    let mut out = format!(
        "Campaign on `{}`{with}: {} runs, seed {}, divergence rate {:.1} %\n\n",
        s.base,
        s.runs,
        s.seed,
        100.0 * s.divergence_rate
    );
    out.push_str("| quantity | n | mean | std | min | q05 | median | q95 | max |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for (name, stats) in &s.stats {
        match stats {
            Some(st) => out.push_str(&format!(
                "| {name} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |\n",
                st.count, st.mean, st.std, st.min, st.q05, st.q50, st.q95, st.max
            )),
            None => out.push_str(&format!("| {name} | 0 | — | — | — | — | — | — | — |\n")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn stats_of_a_known_sample() {
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        assert_eq!((s.min, s.q50, s.max), (1.0, 3.0, 5.0));
        assert_relative_eq!(s.mean, 3.0);
        assert_relative_eq!(s.std, 2.5f64.sqrt());
        // Type-7 quantile: position 0.05·4 = 0.2 → 1 + 0.2·(2 − 1).
        assert_relative_eq!(s.q05, 1.2);
        assert!(Stats::of(&[]).is_none());
    }

    #[test]
    fn draws_are_per_run_and_independent_of_enabled_draws() {
        let c = Campaign::default_with(4, 42).unwrap();
        let (_, a0) = c.run_scenario(0).unwrap();
        let (_, a1) = c.run_scenario(1).unwrap();
        assert_ne!(a0, a1);
        assert_eq!(c.run_scenario(0).unwrap().1, a0);
        assert!((0.9..=1.1).contains(&a0.mass_factor));
        let mut fewer = c.clone();
        fewer.draws.mass_factor = None;
        let (s, b0) = fewer.run_scenario(0).unwrap();
        assert_eq!(b0.inertia_factor, a0.inertia_factor);
        assert_relative_eq!(b0.mass_factor, 1.1, max_relative = 1e-12); // fb_perturbed's plant
        assert_relative_eq!(s.plant().mass, 0.55, max_relative = 1e-12);
    }

    #[test]
    fn default_campaign_runs_fb_perturbed_at_time_scale_two() {
        let c = Campaign::default_with(1, 0).unwrap();
        assert_eq!(c.base.name(), DEFAULT_BASE);
        assert_eq!(c.base.controller().hosm.time_scales, [2.0; 4]);
        assert_eq!(c.overrides, default_overrides());
        assert_relative_eq!(c.base.plant().mass, 0.55, max_relative = 1e-12);
    }

    #[test]
    fn campaign_files_choose_base_and_overrides() {
        let dir = tempfile::tempdir().unwrap();
        let load = |text: &str| {
            let file = dir.path().join("campaign.toml");
            std::fs::write(&file, text).unwrap();
            Campaign::load(&file, None, None)
        };
        // No base: the default campaign's base, overrides included.
        let c = load("runs = 3\n").unwrap();
        assert_eq!(c.base.controller().hosm.time_scales, [2.0; 4]);
        // A named base as it is ...
        let c = load("base = \"fb_perturbed\"\n").unwrap();
        assert_eq!(c.base.controller().hosm.time_scales, [1.0; 4]);
        assert!(c.overrides.is_empty());
        // ... or with its own overrides, validated like `--set`.
        let c =
            load("base = \"ff_nominal\"\nset = [\"controller.time_scales=[1.5,1.5,1.5,1.5]\"]\n")
                .unwrap();
        assert_eq!(c.base.controller().hosm.time_scales, [1.5; 4]);
        let err = load("set = [\"controller.time_scales=[-1,1,1,1]\"]\n").unwrap_err();
        assert!(err.to_string().contains("time_scales"), "{err}");
        assert!(load("sett = []\n").is_err());
    }
}
