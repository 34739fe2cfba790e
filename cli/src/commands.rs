//! The `quadsim` subcommands: `paper`, `run`, `campaign`, `merge` and `reproduce`, writing their outputs to
//! a claimed [`OutputDir`] (every file atomic, the completion file — `results.json`,
//! `campaign.json` — last; a campaign's stream `runs.jsonl` is the one file written in place,
//! line by line) and their report to stdout. Nothing is simulated before every scenario parsed
//! and the directory was claimed.

use crate::figures::{comparison_figure, run_figure, Trace};
use crate::output_dir::{self, OutputDir, OutputError};
use crate::progress::Progress;
use quad_controller::Linearization;
use quadsim::campaign::{self, Campaign, Shard};
use quadsim::name::ScenarioName;
use quadsim::results::{write_csv, ResultEntry};
use quadsim::run::{simulate_observed, RunError, RunOutcome};
use quadsim::scenario::{self, Scenario, ScenarioError};
use quadsim_paper::reading::{self, NamedReading};
use quadsim_paper::reproduce::{self, ReadingTables, SearchOptions, TableScore};
use quadsim_paper::tables::{tables_latex, tables_markdown, PaperEntry, PaperTables};
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An error of a subcommand, printed by `main` (exit status 1).
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    /// A scenario (file, `--set`, names) is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The output directory was refused or a file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A run could not start.
    #[error("{name}: {source}")]
    Run {
        /// The scenario.
        name: ScenarioName,
        /// Why.
        source: RunError,
    },
    /// The report could not be written to standard output (closed or full).
    #[error("cannot write the report to standard output: {0}")]
    Stdout(std::io::Error),
    /// Results could not be serialized.
    #[error("cannot serialize the results: {0}")]
    Json(#[from] serde_json::Error),
    /// A campaign error (its own messages).
    #[error("{0}")]
    Campaign(String),
    /// A reading of the paper's unstated choices is unknown, or its search failed.
    #[error("{0}")]
    Reading(String),
}

/// What a finished command reports to `main`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Completed {
    /// Runs that diverged (a result, not an error; `--fail-on-divergence` makes it one).
    pub diverged: usize,
}

/// Options shared by `paper` and `run`.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// `--set KEY=VALUE` overrides.
    pub overrides: Vec<String>,
    /// Draw a progress bar (stderr is a terminal); otherwise long runs print progress lines.
    pub progress_bar: bool,
}

/// Simulates scenarios in parallel; results in input order.
fn simulate_all(
    scenarios: &[Scenario],
    progress_bar: bool,
) -> Result<Vec<(RunOutcome, f64)>, CommandError> {
    let mut total = 0u64;
    for s in scenarios {
        let size = s.timing().size().map_err(|e| CommandError::Run {
            name: s.name().clone(),
            source: e.into(),
        })?;
        total += size.steps;
    }
    let progress = Progress::samples(total, progress_bar);
    let out = scenarios
        .par_iter()
        .map(|s| {
            let start = Instant::now();
            let outcome =
                simulate_observed(s, &|n| progress.advance(n)).map_err(|e| CommandError::Run {
                    name: s.name().clone(),
                    source: e,
                });
            outcome.map(|o| (o, start.elapsed().as_secs_f64()))
        })
        .collect::<Result<Vec<_>, _>>();
    progress.finish();
    out
}

/// CSV and figure of one run: `NAME.csv`, `NAME.png`, `NAME.svg`.
fn write_run_artifacts(
    dir: &mut OutputDir,
    s: &Scenario,
    o: &RunOutcome,
) -> Result<(), OutputError> {
    dir.write(&s.name().file("csv"), |w| write_csv(w, o))?;
    let title = format!(
        "{} — {} linearization, {}{}{}",
        s.name(),
        s.controller().linearization.name(),
        s.condition().name(),
        if s.saturation() { ", saturated" } else { "" },
        match &o.divergence {
            Some(d) => format!(" — diverged at {:.3} s", d.time),
            None => String::new(),
        }
    );
    dir.write_with_paths(&[&s.name().file("png"), &s.name().file("svg")], |p| {
        run_figure(&p[0], &p[1], &title, &o.samples)
    })
}

/// Prints a report line on stdout.
fn say(text: &str) -> Result<(), CommandError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")
        .and_then(|()| out.flush())
        .map_err(CommandError::Stdout)
}

fn print_entry(e: &ResultEntry, wall: f64) -> Result<(), CommandError> {
    let indexes = match (&e.ise, e.isi) {
        (Some(ise), Some(isi)) => format!(
            "ISE x {:.3e} y {:.3e} z {:.3e} psi {:.3e}  ISI {isi:.2}",
            ise.x, ise.y, ise.z, ise.psi
        ),
        _ => "no indexes".to_string(),
    };
    let status = match &e.divergence {
        Some(d) => format!("DIVERGED at t = {:.4} s: {}", d.time, d.cause),
        None => "ok".to_string(),
    };
    say(&format!(
        "{:<16} {indexes}  ({wall:.2} s wall)  {status}",
        e.scenario
    ))
}

/// Writes the tables, then `results.json` last.
fn write_tables_and_results(
    mut dir: OutputDir,
    entries: &[ResultEntry],
) -> Result<(), CommandError> {
    let tables = PaperTables::from_entries(entries);
    dir.write_bytes("tables.md", tables_markdown(&tables).as_bytes())?;
    dir.write_bytes("tables.tex", tables_latex(&tables).as_bytes())?;
    let json = serde_json::to_string_pretty(entries)?;
    dir.finish("results.json", json.as_bytes())?;
    Ok(())
}

/// `quadsim paper`: every paper scenario under the as-printed reading and the closest one
/// ([`reading::CLOSEST`]), or under the one reading `reading` names; then CSVs, figures (another
/// reading's prefixed `NAME-`), Tables II–III side by side with the distance of every cell
/// (`tables.md`; LaTeX per reading) and results.json (every entry with its `reading` and, for the
/// table runs, the distance of its cells).
pub fn paper(opts: &RunOptions, reading: Option<&str>) -> Result<Completed, CommandError> {
    let named = |n: &str| reading::named(n).map_err(|e| CommandError::Reading(e.to_string()));
    let readings: Vec<&NamedReading> = match reading {
        Some(name) => vec![named(name)?],
        None => vec![named(reading::AS_PRINTED)?, named(reading::CLOSEST)?],
    };
    let mut runs: Vec<(&NamedReading, Scenario)> = Vec::new();
    for r in &readings {
        for s in reproduce::reading_scenarios(&r.reading(), &opts.overrides, false)? {
            let s = if r.name == reading::AS_PRINTED {
                s
            } else {
                let name = ScenarioName::new(&format!("{}-{}", r.name, s.name()))
                    .map_err(|e| CommandError::Reading(e.to_string()))?;
                s.with_name(name)
            };
            runs.push((*r, s));
        }
    }
    let scenarios: Vec<Scenario> = runs.iter().map(|(_, s)| s.clone()).collect();
    scenario::check_unique_names(&scenarios)?;
    let mut dir = OutputDir::claim(&opts.out)?;
    let started = Instant::now();
    let outcomes = simulate_all(&scenarios, opts.progress_bar)?;
    let simulated = started.elapsed().as_secs_f64();
    let entries: Vec<PaperEntry> = runs
        .iter()
        .zip(&outcomes)
        .map(|((r, s), (o, _))| {
            let entry = ResultEntry::new(s, o);
            PaperEntry {
                distance: reproduce::entry_distance(&entry),
                reading: Some(r.name.to_string()),
                entry,
            }
        })
        .collect();
    for (e, (_, wall)) in entries.iter().zip(&outcomes) {
        print_entry(&e.entry, *wall)?;
    }
    for (s, (o, _)) in scenarios.iter().zip(&outcomes) {
        write_run_artifacts(&mut dir, s, o)?;
    }
    let mut per_reading = Vec::new();
    for r in &readings {
        let mine: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].0.name == r.name)
            .collect();
        let prefix = if r.name == reading::AS_PRINTED {
            String::new()
        } else {
            format!("{}-", r.name)
        };
        saturation_figure(&mut dir, &prefix, &mine, &scenarios, &outcomes)?;
        let table_entries: Vec<ResultEntry> =
            mine.iter().map(|&i| entries[i].entry.clone()).collect();
        let tables = PaperTables::from_entries(&table_entries);
        dir.write_bytes(
            &format!("{prefix}tables.tex"),
            tables_latex(&tables).as_bytes(),
        )?;
        let score = TableScore::of(&tables);
        per_reading.push((*r, tables, score));
    }
    let md = reproduce::reading_tables_markdown(
        &per_reading
            .iter()
            .map(|(reading, tables, score)| ReadingTables {
                reading,
                tables,
                score,
            })
            .collect::<Vec<_>>(),
    );
    say(&format!("\n{md}"))?;
    say(&format!(
        "simulated {} scenarios in {simulated:.2} s (wall, parallel); outputs in {}",
        scenarios.len(),
        opts.out.display()
    ))?;
    dir.write_bytes("tables.md", md.as_bytes())?;
    let json = serde_json::to_string_pretty(&entries)?;
    dir.finish("results.json", json.as_bytes())?;
    Ok(Completed {
        diverged: entries.iter().filter(|e| e.entry.diverged).count(),
    })
}

/// Fig. 6 of one reading (the runs `mine`): its saturated FF and FB errors, if both were run.
fn saturation_figure(
    dir: &mut OutputDir,
    prefix: &str,
    mine: &[usize],
    scenarios: &[Scenario],
    outcomes: &[(RunOutcome, f64)],
) -> Result<(), CommandError> {
    let saturated = |lin: Linearization| {
        mine.iter()
            .find(|&&i| scenarios[i].saturation() && scenarios[i].controller().linearization == lin)
            .map(|&i| Trace {
                samples: &outcomes[i].0.samples,
                diverged_at: outcomes[i].0.divergence.as_ref().map(|d| d.time),
            })
    };
    if let (Some(ff), Some(fb)) = (
        saturated(Linearization::Feedforward),
        saturated(Linearization::Feedback),
    ) {
        let (png, svg) = (
            format!("{prefix}fig6_saturation.png"),
            format!("{prefix}fig6_saturation.svg"),
        );
        dir.write_with_paths(&[&png, &svg], |p| {
            comparison_figure(
                &p[0],
                &p[1],
                "Tracking errors with actuator saturation: feedforward (black) vs feedback (gray dashed)",
                ff,
                fb,
            )
        })?;
    }
    Ok(())
}

/// `quadsim run FILE`: one scenario, same outputs.
pub fn run(file: &Path, opts: &RunOptions) -> Result<Completed, CommandError> {
    let s = scenario::load_with_overrides(file, &opts.overrides)?;
    let mut dir = OutputDir::claim(&opts.out)?;
    let outcomes = simulate_all(std::slice::from_ref(&s), opts.progress_bar)?;
    let (o, wall) = &outcomes[0];
    let entry = ResultEntry::new(&s, o);
    print_entry(&entry, *wall)?;
    write_run_artifacts(&mut dir, &s, o)?;
    say(&format!("outputs in {}", opts.out.display()))?;
    let diverged = usize::from(entry.diverged);
    write_tables_and_results(dir, &[entry])?;
    Ok(Completed { diverged })
}

/// Options of `quadsim campaign`.
pub struct CampaignOptions {
    /// Campaign file (None: the default campaign).
    pub file: Option<PathBuf>,
    /// Runs (overrides the file).
    pub runs: Option<usize>,
    /// Seed (overrides the file).
    pub seed: Option<u64>,
    /// Worker threads.
    pub threads: Option<usize>,
    /// The shard to run ([`Shard::WHOLE`]: the whole campaign, merged at the end).
    pub shard: Shard,
    /// Continue the stream in `out` instead of refusing it.
    pub resume: bool,
    /// Output directory.
    pub out: PathBuf,
}

/// Writes a merged campaign's `campaign_summary.md`, prints the summary and `closing`, then
/// writes `campaign.json` (last: its presence means the campaign is complete, so a report that
/// cannot be printed leaves none).
fn write_campaign(
    mut dir: OutputDir,
    merged: &campaign::CampaignOutput,
    closing: &str,
) -> Result<Completed, CommandError> {
    let md = merged.summary_markdown();
    dir.write_bytes("campaign_summary.md", md.as_bytes())?;
    say(&md)?;
    say(closing)?;
    // Streamed (10⁶ runs are ~800 MB of JSON); the last file written, as `finish` would.
    dir.write("campaign.json", |w| {
        merged.write_json(w).map_err(std::io::Error::other)
    })?;
    Ok(Completed {
        diverged: merged.runs.iter().filter(|r| r.diverged).count(),
    })
}

/// `quadsim campaign`: a seeded Monte Carlo campaign, or one shard of it, streamed run by run to
/// `OUT/runs.jsonl`; the whole campaign (shard 1/1) is then merged into campaign.json and its
/// summary. Without `--resume` an existing stream is refused (it holds finished runs); with it,
/// the directory's other outputs are replaced and the stream continued.
pub fn campaign(opts: &CampaignOptions, progress_bar: bool) -> Result<Completed, CommandError> {
    let c = Campaign::resolve(opts.file.as_deref(), opts.runs, opts.seed)?;
    // Without --resume a directory holding a stream is refused by the claim (`PRESERVED`).
    let mut dir = if opts.resume {
        OutputDir::claim_keeping(&opts.out, &[campaign::STREAM_FILE])?
    } else {
        OutputDir::claim(&opts.out)?
    };
    let stream = dir.in_place(campaign::STREAM_FILE)?;
    let start = Instant::now();
    let progress = Progress::runs(format!("shard {}", opts.shard), progress_bar);
    let report = campaign::run_shard_to_file(
        &c,
        opts.shard,
        &stream,
        opts.resume,
        opts.threads,
        &mut |done, total| progress.runs_done(done, total),
    );
    progress.finish();
    let report = report.map_err(CommandError::Campaign)?;
    let wall = start.elapsed().as_secs_f64();
    let kept = match (report.kept, report.cut_bytes) {
        (0, 0) => String::new(),
        (k, 0) => format!(" ({k} kept from the earlier stream)"),
        (k, cut) => format!(
            " ({k} kept from the earlier stream, a partial last line of {cut} bytes cut off)"
        ),
    };
    say(&format!(
        "shard {}: {} runs in {wall:.2} s (wall){kept}; stream {}",
        opts.shard,
        report.ran,
        stream.display()
    ))?;
    if opts.shard != Shard::WHOLE {
        say("merge the shards' output directories with `quadsim merge DIR... --out DIR`")?;
        return Ok(Completed { diverged: 0 });
    }
    // The stream of the directory just written: not through a link swapped in meanwhile.
    let read = campaign::read_stream_with(&stream, quadsim::files::Links::Refuse)
        .map_err(|e| CommandError::Campaign(e.to_string()))?;
    let merged = campaign::merge(vec![read]).map_err(|e| CommandError::Campaign(e.to_string()))?;
    write_campaign(dir, &merged, &format!("outputs in {}", opts.out.display()))
}

/// The directory of a `merge` input (a directory, or a stream file in one).
fn input_dir(input: &Path) -> PathBuf {
    if input.is_dir() {
        input.to_path_buf()
    } else {
        input
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .to_path_buf()
    }
}

/// `quadsim merge`: the shard streams in `inputs` (directories or stream files) merged into
/// `out`'s campaign.json and summary, as the unsharded campaign writes them. `out` may not be
/// the directory of an input (claiming it would replace that shard's stream).
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Completed, CommandError> {
    // A shard still running holds its directory's lock: its stream is not complete yet.
    for input in inputs {
        let dir = input_dir(input);
        if dir.is_dir() {
            output_dir::check_idle(&dir)?;
        }
    }
    let streams = inputs
        .iter()
        .map(|p| campaign::read_stream(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CommandError::Campaign(e.to_string()))?;
    if let Ok(out_real) = out.canonicalize() {
        if let Some(input) = inputs
            .iter()
            .find(|p| input_dir(p).canonicalize().is_ok_and(|d| d == out_real))
        {
            return Err(CommandError::Campaign(format!(
                "--out {} is the directory of the input {}: merge into another directory",
                out.display(),
                input.display()
            )));
        }
    }
    let merged = campaign::merge(streams).map_err(|e| CommandError::Campaign(e.to_string()))?;
    let dir = OutputDir::claim(out)?;
    let closing = format!(
        "{} runs from {} streams; outputs in {}",
        merged.runs.len(),
        inputs.len(),
        out.display()
    );
    write_campaign(dir, &merged, &closing)
}

/// `quadsim reproduce`: with `search`, runs [`reproduce::search`] and writes `ranking.md` (the
/// first 30) and `ranking.json` (every evaluated reading, closest first); without, scores the
/// committed readings ([`reading::NAMED`]) and writes `readings.json` — into a claimed
/// [`OutputDir`], the report printed before the JSON (the completion file) is written last.
pub fn reproduce(
    out: &std::path::Path,
    search_options: Option<SearchOptions>,
    threads: Option<usize>,
) -> Result<Completed, CommandError> {
    let reading_error = |e: String| CommandError::Reading(e);
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| reading_error(e.to_string()))?;
    // Claimed before anything runs; every file atomic, the JSON (the completion file) last.
    let mut dir = OutputDir::claim(out)?;
    let closing = format!("outputs in {}", out.display());
    match search_options {
        Some(opts) => {
            // Progress lines on stderr; a closed or full stderr loses them, nothing else.
            let ranking = pool
                .install(|| {
                    reproduce::search(&opts, |line| {
                        let _ = writeln!(std::io::stderr().lock(), "{line}");
                    })
                })
                .map_err(reading_error)?;
            let md = format!(
                "Search: {} random starts (seed {}), at most {} fitted knobs, {} passes; {} readings \
                 evaluated.\n\n{}",
                opts.starts,
                opts.seed,
                opts.max_fitted,
                opts.passes,
                ranking.len(),
                reproduce::ranking_markdown(&ranking, 30)
            );
            dir.write_bytes("ranking.md", md.as_bytes())?;
            say(&md)?;
            say(&closing)?;
            dir.finish(
                "ranking.json",
                json(&ranking).map_err(reading_error)?.as_bytes(),
            )?;
        }
        None => {
            let mut rows = Vec::new();
            for named in reading::NAMED {
                let score = pool
                    .install(|| reproduce::score_reading(&named.reading()))
                    .map_err(reading_error)?;
                say(reproduce::score_lines(named.name, &score).trim_end())?;
                rows.push(serde_json::json!({
                    "reading": named.name,
                    "keys": named.reading().keys(),
                    "fitted_knobs": named.reading().fitted_knobs(),
                    "overrides": {
                        "nominal": named.reading().overrides(false),
                        "perturbed": named.reading().overrides(true),
                    },
                    "meets_goal": score.meets_goal(),
                    "score": score,
                }));
            }
            say(&closing)?;
            dir.finish(
                "readings.json",
                json(&rows).map_err(reading_error)?.as_bytes(),
            )?;
        }
    }
    Ok(Completed { diverged: 0 })
}

fn json<T: Serialize>(v: &T) -> Result<String, String> {
    serde_json::to_string_pretty(v).map_err(|e| e.to_string())
}
