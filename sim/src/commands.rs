//! The `quadsim` subcommands: `paper`, `run` and `campaign`, writing their outputs to a directory.

use crate::campaign::{run_campaign, summarize, summary_markdown, Campaign};
use crate::figures::{comparison_figure, run_figure, Trace};
use crate::output::{tables_latex, tables_markdown, write_csv, PaperTables, ResultEntry};
use crate::reading::{self, NamedReading};
use crate::reproduce::{self, ReadingTables, TableScore};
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

/// `quadsim paper`: every paper scenario under the as-printed reading and the closest one
/// ([`crate::reading::CLOSEST`]), or under the one reading `reading` names; then results.json
/// (every entry with its `reading` and, for the table runs, the distance of its cells), Tables
/// II–III side by side with the distances, figures and CSVs (the as-printed reading's in `out`,
/// another reading's in `out/NAME/`).
pub fn paper(
    out: &Path,
    overrides: &[String],
    reading: Option<&str>,
    progress: bool,
) -> Result<(), CommandError> {
    let readings: Vec<&NamedReading> = match reading {
        Some(name) => vec![reading::named(name).map_err(|e| e.to_string())?],
        None => [reading::AS_PRINTED, reading::CLOSEST]
            .iter()
            .map(|n| reading::named(n).map_err(|e| e.to_string()))
            .collect::<Result<_, _>>()?,
    };
    let mut scenarios = Vec::new();
    for r in &readings {
        let list = reproduce::reading_scenarios(&r.reading(), overrides, false)
            .map_err(|e| format!("reading {}: {e}", r.name))?;
        scenarios.extend(list.into_iter().map(|s| (*r, s)));
    }
    prepare(out)?;
    let started = Instant::now();
    let plain: Vec<Scenario> = scenarios.iter().map(|(_, s)| s.clone()).collect();
    let outcomes = simulate_all(&plain, progress)?;
    let simulated = started.elapsed().as_secs_f64();
    let entries: Vec<ResultEntry> = scenarios
        .iter()
        .zip(&outcomes)
        .map(|((r, s), (o, _))| {
            let mut e = ResultEntry::new(s, o);
            e.reading = Some(r.name.to_string());
            e.distance = reproduce::entry_distance(&e);
            e
        })
        .collect();
    for (e, (_, wall)) in entries.iter().zip(&outcomes) {
        say(&format!("[{}]", e.reading.as_deref().unwrap_or_default()));
        print_entry(e, *wall);
    }
    write_results(out, &entries)?;
    let per_reading: Vec<(&NamedReading, PaperTables)> = readings
        .iter()
        .map(|r| {
            let mine: Vec<ResultEntry> = entries
                .iter()
                .filter(|e| e.reading.as_deref() == Some(r.name))
                .cloned()
                .collect();
            (*r, PaperTables::from_entries(&mine))
        })
        .collect();
    let scores: Vec<TableScore> = per_reading.iter().map(|(_, t)| TableScore::of(t)).collect();
    let md = reproduce::reading_tables_markdown(
        &per_reading
            .iter()
            .zip(&scores)
            .map(|((r, t), score)| ReadingTables {
                reading: r,
                tables: t,
                score,
            })
            .collect::<Vec<_>>(),
    );
    write_file(&out.join("tables.md"), md.as_bytes())?;
    let b = bar(scenarios.len() as u64 + 1, "figures", progress);
    for (r, tables) in &per_reading {
        let dir = reading_dir(out, r);
        prepare(&dir)?;
        write_file(&dir.join("tables.tex"), tables_latex(tables).as_bytes())?;
        let mine: Vec<(&Scenario, &RunOutcome)> = scenarios
            .iter()
            .zip(&outcomes)
            .filter(|((rr, _), _)| rr.name == r.name)
            .map(|((_, s), (o, _))| (s, o))
            .collect();
        for (s, o) in &mine {
            b.set_message(s.name.clone());
            write_run_artifacts(&dir, s, o)?;
            b.inc(1);
        }
        saturation_figure(&dir, &mine)?;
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

/// Where a reading's CSVs, figures and LaTeX tables go: `out` for the as-printed reading,
/// `out/NAME` for another.
fn reading_dir(out: &Path, r: &NamedReading) -> PathBuf {
    if r.name == reading::AS_PRINTED {
        out.to_path_buf()
    } else {
        out.join(r.name)
    }
}

/// Fig. 6: the saturated FF and FB errors of one reading, if both were run.
fn saturation_figure(dir: &Path, runs: &[(&Scenario, &RunOutcome)]) -> Result<(), CommandError> {
    let saturated = |lin: Linearization| {
        runs.iter()
            .find(|(s, _)| s.saturation() && s.controller.linearization == lin)
            .map(|(_, o)| Trace {
                samples: &o.samples,
                diverged_at: o.divergence.as_ref().map(|d| d.time),
            })
    };
    if let (Some(ff), Some(fb)) = (
        saturated(Linearization::Feedforward),
        saturated(Linearization::Feedback),
    ) {
        comparison_figure(
            &dir.join("fig6_saturation"),
            "Tracking errors with actuator saturation: feedforward (black) vs feedback (gray dashed)",
            ff,
            fb,
        )?;
    }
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
    /// Output directory.
    pub out: PathBuf,
}

/// `quadsim campaign`: a seeded Monte Carlo campaign with summary statistics.
pub fn campaign(opts: &CampaignOptions, progress: bool) -> Result<(), CommandError> {
    let c = match &opts.file {
        Some(f) => Campaign::load(f, opts.runs, opts.seed),
        None => Campaign::default_with(opts.runs.unwrap_or(100), opts.seed.unwrap_or(0)),
    }
    .map_err(|e| e.to_string())?;
    if c.runs == 0 {
        return Err("--runs must be at least 1".to_string());
    }
    prepare(&opts.out)?;
    let start = Instant::now();
    let results = run_campaign(&c, opts.threads, progress)?;
    let wall = start.elapsed().as_secs_f64();
    let summary = summarize(&c, &results);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "summary": summary,
        "runs": results,
    }))
    .map_err(|e| e.to_string())?;
    write_file(&opts.out.join("campaign.json"), json.as_bytes())?;
    let md = summary_markdown(&summary);
    write_file(&opts.out.join("campaign_summary.md"), md.as_bytes())?;
    say(&md);
    say(&format!(
        "{} runs in {wall:.2} s (wall); outputs in {}",
        results.len(),
        opts.out.display()
    ));
    Ok(())
}
