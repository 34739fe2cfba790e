//! The `quadsim` subcommands: `paper`, `run`, `campaign` and `merge`, writing their outputs to a
//! directory.

use crate::campaign::{self, Campaign, Progress, Shard};
use crate::figures::{comparison_figure, run_figure, Trace};
use crate::output::{tables_latex, tables_markdown, write_csv, PaperTables, ResultEntry};
use crate::run::{simulate, RunOutcome};
use crate::scenario::{self, Scenario};
use indicatif::{ProgressBar, ProgressStyle};
use quad_controller::Linearization;
use rayon::prelude::*;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An error of a subcommand, printed by `main` (no panic).
pub type CommandError = String;

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> CommandError + '_ {
    move |e| format!("cannot write {}: {e}", path.display())
}

fn write_file(path: &Path, contents: &[u8]) -> Result<(), CommandError> {
    fs::write(path, contents).map_err(io_err(path))
}

fn bar(len: u64, what: &str, progress: bool) -> ProgressBar {
    let b = if progress {
        ProgressBar::new(len)
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what} [{{elapsed_precise}}] {{msg}}"
    )) {
        b.set_style(style);
    }
    b
}

/// Simulates scenarios in parallel; results in input order.
fn simulate_all(
    scenarios: &[Scenario],
    progress: bool,
) -> Result<Vec<(RunOutcome, f64)>, CommandError> {
    let b = bar(scenarios.len() as u64, "scenarios", progress);
    let out = scenarios
        .par_iter()
        .map(|s| {
            let start = Instant::now();
            let outcome = simulate(s).map_err(|e| format!("{}: {e}", s.name));
            b.inc(1);
            outcome.map(|o| (o, start.elapsed().as_secs_f64()))
        })
        .collect::<Result<Vec<_>, _>>();
    b.finish_and_clear();
    out
}

/// CSV and figure of one run.
fn write_run_artifacts(dir: &Path, s: &Scenario, o: &RunOutcome) -> Result<(), CommandError> {
    let csv_path = dir.join(format!("{}.csv", s.name));
    let file = fs::File::create(&csv_path).map_err(io_err(&csv_path))?;
    let mut w = BufWriter::new(file);
    write_csv(&mut w, o).map_err(io_err(&csv_path))?;
    w.flush().map_err(io_err(&csv_path))?;
    let title = format!(
        "{} — {} linearization, {}{}{}",
        s.name,
        crate::output::linearization_name(s.controller.linearization),
        s.condition(),
        if s.saturation() { ", saturated" } else { "" },
        match &o.divergence {
            Some(d) => format!(" — diverged at {:.3} s", d.time),
            None => String::new(),
        }
    );
    run_figure(&dir.join(&s.name), &title, &o.samples)
        .map_err(|e| format!("figure for {}: {e}", s.name))
}

/// Prints a report line on stdout; a closed pipe (e.g. `quadsim paper | head`) is not an error.
fn say(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}");
}

fn print_entry(e: &ResultEntry, wall: f64) {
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
    ));
}

fn write_results(dir: &Path, entries: &[ResultEntry]) -> Result<(), CommandError> {
    let json = serde_json::to_string_pretty(entries).map_err(|e| e.to_string())?;
    write_file(&dir.join("results.json"), json.as_bytes())
}

fn prepare(dir: &Path) -> Result<(), CommandError> {
    fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

/// `quadsim paper`: every paper scenario, then results.json, Tables II–III, figures, CSVs.
pub fn paper(out: &Path, overrides: &[String], progress: bool) -> Result<(), CommandError> {
    let scenarios = scenario::paper_scenarios(overrides).map_err(|e| e.to_string())?;
    prepare(out)?;
    let started = Instant::now();
    let outcomes = simulate_all(&scenarios, progress)?;
    let simulated = started.elapsed().as_secs_f64();
    let entries: Vec<ResultEntry> = scenarios
        .iter()
        .zip(&outcomes)
        .map(|(s, (o, _))| ResultEntry::new(s, o))
        .collect();
    for (e, (_, wall)) in entries.iter().zip(&outcomes) {
        print_entry(e, *wall);
    }
    write_results(out, &entries)?;
    let tables = PaperTables::from_entries(&entries);
    let md = tables_markdown(&tables);
    write_file(&out.join("tables.md"), md.as_bytes())?;
    write_file(&out.join("tables.tex"), tables_latex(&tables).as_bytes())?;
    let b = bar(scenarios.len() as u64 + 1, "figures", progress);
    for (s, (o, _)) in scenarios.iter().zip(&outcomes) {
        b.set_message(s.name.clone());
        write_run_artifacts(out, s, o)?;
        b.inc(1);
    }
    let saturated = |lin: Linearization| {
        scenarios
            .iter()
            .zip(&outcomes)
            .find(|(s, _)| s.saturation() && s.controller.linearization == lin)
            .map(|(_, (o, _))| Trace {
                samples: &o.samples,
                diverged_at: o.divergence.as_ref().map(|d| d.time),
            })
    };
    if let (Some(ff), Some(fb)) = (
        saturated(Linearization::Feedforward),
        saturated(Linearization::Feedback),
    ) {
        comparison_figure(
            &out.join("fig6_saturation"),
            "Tracking errors with actuator saturation: feedforward (black) vs feedback (gray dashed)",
            ff,
            fb,
        )?;
    }
    b.finish_and_clear();
    say(&format!("\n{md}"));
    say(&format!(
        "simulated {} scenarios in {simulated:.2} s (wall, parallel); outputs in {}",
        scenarios.len(),
        out.display()
    ));
    Ok(())
}

/// `quadsim run FILE`: one scenario, same outputs.
pub fn run(file: &Path, out: &Path, overrides: &[String]) -> Result<(), CommandError> {
    let s = scenario::load_with_overrides(file, overrides).map_err(|e| e.to_string())?;
    prepare(out)?;
    let start = Instant::now();
    let o = simulate(&s).map_err(|e| e.to_string())?;
    let wall = start.elapsed().as_secs_f64();
    let entry = ResultEntry::new(&s, &o);
    print_entry(&entry, wall);
    write_results(out, std::slice::from_ref(&entry))?;
    let tables = PaperTables::from_entries(std::slice::from_ref(&entry));
    write_file(&out.join("tables.md"), tables_markdown(&tables).as_bytes())?;
    write_file(&out.join("tables.tex"), tables_latex(&tables).as_bytes())?;
    write_run_artifacts(out, &s, &o)?;
    say(&format!("outputs in {}", out.display()));
    Ok(())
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

/// Writes `path` through a temporary file in its directory renamed over it, so that `path` is
/// either absent, its earlier version, or complete.
fn write_replacing(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> Result<(), CommandError>,
) -> Result<(), CommandError> {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let result = (|| {
        let mut w = BufWriter::new(fs::File::create(&tmp).map_err(io_err(&tmp))?);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| io_err(&tmp)(e.into_error()))?;
        file.sync_all().map_err(io_err(&tmp))?;
        fs::rename(&tmp, path).map_err(io_err(path))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes a merged campaign's `campaign.json` and `campaign_summary.md` into `out` and prints
/// the summary.
fn write_campaign(out: &Path, merged: &campaign::CampaignOutput) -> Result<(), CommandError> {
    prepare(out)?;
    let md = merged.summary_markdown();
    write_replacing(&out.join("campaign_summary.md"), |w| {
        w.write_all(md.as_bytes()).map_err(|e| e.to_string())
    })?;
    // campaign.json last: its presence means the campaign is complete.
    write_replacing(&out.join("campaign.json"), |w| merged.write_json(w))?;
    say(&md);
    Ok(())
}

/// `quadsim campaign`: a seeded Monte Carlo campaign, or one shard of it, streamed run by run to
/// `OUT/runs.jsonl`; the whole campaign (shard 1/1) is then merged into campaign.json and its
/// summary.
pub fn campaign(opts: &CampaignOptions, progress: bool) -> Result<(), CommandError> {
    let c = Campaign::resolve(opts.file.as_deref(), opts.runs, opts.seed)
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let report = campaign::run_shard_to_file(
        &c,
        opts.shard,
        &opts.out,
        opts.resume,
        opts.threads,
        if progress {
            Progress::Bar
        } else {
            Progress::Lines
        },
    )?;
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
        report.stream.display()
    ));
    if opts.shard == Shard::WHOLE {
        let merged = campaign::merge(vec![
            campaign::read_stream(&report.stream).map_err(|e| e.to_string())?
        ])
        .map_err(|e| e.to_string())?;
        write_campaign(&opts.out, &merged)?;
        say(&format!("outputs in {}", opts.out.display()));
    } else {
        say("merge the shards' output directories with `quadsim merge DIR... --out DIR`");
    }
    Ok(())
}

/// `quadsim merge`: the shard streams in `inputs` (directories or stream files) merged into
/// `out`'s campaign.json and summary, as the unsharded campaign writes them.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), CommandError> {
    let streams = inputs
        .iter()
        .map(|p| campaign::read_stream(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let merged = campaign::merge(streams).map_err(|e| e.to_string())?;
    write_campaign(out, &merged)?;
    say(&format!(
        "{} runs from {} streams; outputs in {}",
        merged.runs.len(),
        inputs.len(),
        out.display()
    ));
    Ok(())
}
