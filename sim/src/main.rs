//! `quadsim`: command-line front end (see `quadsim --help`).

use clap::{Parser, Subcommand};
use quadsim::campaign::{Shard, MAX_RUNS};
use quadsim::commands::{self, CampaignOptions};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulator and case study of the flatness-based HOSM quadrotor controller
/// (Bascetta & Incremona, ECC 2021).
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every paper scenario (FB/FF × nominal/perturbed, FB/FF saturated) and write
    /// results.json, Tables II–III (Markdown + LaTeX), figures (PNG + SVG) and CSVs.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Override a scenario key in every paper scenario, e.g.
        /// `--set controller.time_scales=[2,2,2,2]` or `--set simulation.substeps=4` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// Run one scenario file (schema: scenarios/README.md) with the same outputs.
    Run {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// Override a scenario key, e.g. `--set plant.mass_factor=0.9` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// Monte Carlo campaign: seeded per-run draws of mass/inertia errors and disturbance
    /// amplitudes/phases, run in parallel, with summary statistics.
    Campaign {
        /// Campaign file (TOML, schema in scenarios/README.md; default: fb_perturbed at time
        /// scale 2 with ±10 % errors, 50–150 % amplitudes, random phases).
        file: Option<PathBuf>,
        /// Number of runs (overrides the file; default 100).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_RUNS as u64))]
        runs: Option<u64>,
        /// Master seed (overrides the file; default 0).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
        threads: Option<u64>,
        /// Run only shard K of N (1-based): the runs i with i mod N = K − 1. Its runs are
        /// streamed to OUT/runs.jsonl; combine the shards with `quadsim merge`.
        #[arg(long, value_name = "K/N", default_value = "1/1")]
        shard: Shard,
        /// Continue the stream OUT/runs.jsonl of an interrupted run of the same campaign and
        /// shard: its complete runs are kept, the others run.
        #[arg(long)]
        resume: bool,
        /// Output directory (the stream runs.jsonl; for the whole campaign also campaign.json
        /// and campaign_summary.md).
        #[arg(long, default_value = "out/campaign")]
        out: PathBuf,
    },
    /// Merge the streams of a campaign's shards into campaign.json and campaign_summary.md,
    /// identical to the unsharded campaign's; refuses shards of different campaigns and reports
    /// missing or repeated runs.
    Merge {
        /// Shard output directories (or their runs.jsonl files).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let progress = std::io::stderr().is_terminal();
    let result = match cli.command {
        Command::Paper { out, overrides } => commands::paper(&out, &overrides, progress),
        Command::Run {
            file,
            out,
            overrides,
        } => commands::run(&file, &out, &overrides),
        Command::Campaign {
            file,
            runs,
            seed,
            threads,
            shard,
            resume,
            out,
        } => commands::campaign(
            &CampaignOptions {
                file,
                runs: runs.map(|r| r as usize),
                seed,
                threads: threads.map(|t| t as usize),
                shard,
                resume,
                out,
            },
            progress,
        ),
        Command::Merge { inputs, out } => commands::merge(&inputs, &out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
