//! `quadsim`: command-line front end (see `quadsim --help`).

use clap::{Parser, Subcommand};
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
        /// Run only this reading of the paper's unstated choices ("as_printed", "closest", …;
        /// default: both of these).
        #[arg(long)]
        reading: Option<String>,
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
    /// Distance of the readings of the paper's unstated choices to Tables II–III: without
    /// `--search`, the committed readings' scores; with it, the seeded coordinate-descent search
    /// over the family of readings, ranked (ranking.json, ranking.md).
    Reproduce {
        /// Run the search (deterministic for given options, whatever the thread count).
        #[arg(long)]
        search: bool,
        /// Random starts besides the as-printed reading.
        #[arg(long, default_value_t = 6)]
        starts: usize,
        /// Seed of the random starts.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Largest number of fitted knobs a reading may have.
        #[arg(long, default_value_t = 2)]
        max_fitted: usize,
        /// Coordinate-descent passes per start.
        #[arg(long, default_value_t = 3)]
        passes: usize,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
        threads: Option<u64>,
        /// Output directory.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
    },
    /// Monte Carlo campaign: seeded per-run draws of mass/inertia errors and disturbance
    /// amplitudes/phases, run in parallel, with summary statistics.
    Campaign {
        /// Campaign file (TOML, schema in scenarios/README.md; default: fb_perturbed at time
        /// scale 2 with ±10 % errors, 50–150 % amplitudes, random phases).
        file: Option<PathBuf>,
        /// Number of runs (overrides the file; default 100).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        runs: Option<u64>,
        /// Master seed (overrides the file; default 0).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
        threads: Option<u64>,
        /// Output directory.
        #[arg(long, default_value = "out/campaign")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let progress = std::io::stderr().is_terminal();
    let result = match cli.command {
        Command::Paper {
            out,
            overrides,
            reading,
        } => commands::paper(&out, &overrides, reading.as_deref(), progress),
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
            out,
        } => commands::campaign(
            &CampaignOptions {
                file,
                runs: runs.map(|r| r as usize),
                seed,
                threads: threads.map(|t| t as usize),
                out,
            },
            progress,
        ),
        Command::Reproduce {
            search,
            starts,
            seed,
            max_fitted,
            passes,
            threads,
            out,
        } => quadsim::reproduce::command(
            &out,
            search.then_some(quadsim::reproduce::SearchOptions {
                starts,
                seed,
                max_fitted,
                passes,
            }),
            threads.map(|t| t as usize),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
