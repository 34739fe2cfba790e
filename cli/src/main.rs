//! `quadsim`: command-line front end (see `quadsim --help`).

use clap::{Parser, Subcommand};
use quadsim::campaign::{Shard, MAX_RUNS, MAX_THREADS};
use quadsim_cli::commands::{self, CampaignOptions, RunOptions};
use quadsim_cli::output_dir;
use quadsim_paper::reproduce::SearchOptions;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit status of a command whose runs diverged under `--fail-on-divergence`.
const EXIT_DIVERGED: u8 = 3;

/// Most random starts of `reproduce --search` (each a coordinate descent of a few dozen
/// readings, four runs each).
const MAX_STARTS: u64 = 1000;
/// Most coordinate-descent passes per start (a descent ends after a pass without a move).
const MAX_PASSES: u64 = 100;

/// Most fitted knobs a reading can have: one per dimension of the family.
fn max_fitted_bound() -> u64 {
    quadsim_paper::reading::FAMILY.len() as u64
}

/// The value parser of an integer option from `min` to `max`: any other text, a negative or a
/// larger number included, gets "expected an integer from MIN to MAX".
fn integer_in(min: u64, max: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync {
    move |text| match text.parse::<i128>() {
        Ok(v) if (i128::from(min)..=i128::from(max)).contains(&v) => Ok(v as u64),
        _ => Err(format!("expected an integer from {min} to {max}")),
    }
}

fn max_fitted_help() -> String {
    format!(
        "Largest number of fitted knobs a reading may have (0 to {}, the dimensions of the \
         family)",
        max_fitted_bound()
    )
}

const EXIT_CODES: &str = "\
Exit status:
  0         success; a diverged run is a result (reported, outputs written)
  1         error: invalid scenario, --set or campaign file, output directory refused or in
            use by another quadsim, a file not written (a full disk, a file size limit),
            stdout closed, full or a closed pipe; no results.json (campaign.json) is left
  2         usage error (unknown option, missing or malformed argument)
  3         --fail-on-divergence was given and a run diverged (outputs written)
  130, 143  interrupted by SIGINT, SIGTERM: temporary files removed, no results.json

Output directories: a new or empty directory, or one quadsim wrote before (its earlier outputs
are removed as a whole first; a campaign's runs.jsonl is kept only with --resume, and without
it the directory is refused, by every command); any other directory is refused, and so is one
another quadsim is writing (a lock). results.json (campaign.json) is written last: its
presence means the command finished. Limits: scenarios/README.md.";

/// Simulator and case study of the flatness-based HOSM quadrotor controller
/// (Bascetta & Incremona, ECC 2021).
#[derive(Parser)]
#[command(version, about, long_about = None, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every paper scenario (FB/FF × nominal/perturbed, FB/FF saturated) and write
    /// results.json, Tables II–III (Markdown + LaTeX), figures (PNG + SVG) and CSVs.
    #[command(after_help = EXIT_CODES)]
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Override a scenario key in every paper scenario, e.g.
        /// `--set controller.time_scales=[2,2,2,2]` or `--set simulation.substeps=4` (repeatable;
        /// VALUE is one TOML value, strings quoted).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Run only this reading of the paper's unstated choices ("as_printed", "closest";
        /// default: both).
        #[arg(long)]
        reading: Option<String>,
        /// Exit with status 3 if any run diverged.
        #[arg(long)]
        fail_on_divergence: bool,
    },
    /// Run one scenario file (schema: scenarios/README.md) with the same outputs.
    #[command(after_help = EXIT_CODES)]
    Run {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// Override a scenario key, e.g. `--set plant.mass_factor=0.9` (repeatable; VALUE is
        /// one TOML value, strings quoted).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Exit with status 3 if the run diverged.
        #[arg(long)]
        fail_on_divergence: bool,
    },
    /// Distance of the readings of the paper's unstated choices to Tables II–III: without
    /// `--search`, the committed readings' scores; with it, the seeded coordinate-descent search
    /// over the family of readings, ranked (ranking.json, ranking.md).
    Reproduce {
        /// Run the search (deterministic for given options, whatever the thread count).
        #[arg(long)]
        search: bool,
        /// Random starts besides the as-printed reading (0 to 1000).
        #[arg(long, default_value_t = 12, allow_negative_numbers = true,
              value_parser = integer_in(0, MAX_STARTS))]
        starts: u64,
        /// Seed of the random starts.
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = integer_in(0, u64::MAX))]
        seed: u64,
        #[arg(long, default_value_t = 2, allow_negative_numbers = true,
              value_parser = integer_in(0, max_fitted_bound()),
              help = max_fitted_help())]
        max_fitted: u64,
        /// Coordinate-descent passes per start (0 to 100; a pass without a move ends a descent).
        #[arg(long, default_value_t = 4, allow_negative_numbers = true,
              value_parser = integer_in(0, MAX_PASSES))]
        passes: u64,
        /// Worker threads (1 to 1024; default: one per core).
        #[arg(long, allow_negative_numbers = true,
              value_parser = integer_in(1, MAX_THREADS as u64))]
        threads: Option<u64>,
        /// Output directory.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
    },
    /// Monte Carlo campaign: seeded per-run draws of mass/inertia errors and disturbance
    /// amplitudes/phases, run in parallel, with summary statistics.
    #[command(after_help = EXIT_CODES)]
    Campaign {
        /// Campaign file (TOML, schema in scenarios/README.md; default: fb_perturbed at time
        /// scale 2 with ±10 % errors, 50–150 % amplitudes, random phases).
        file: Option<PathBuf>,
        /// Number of runs (1 to 10^8; overrides the file; default 100).
        #[arg(long, allow_negative_numbers = true,
              value_parser = integer_in(1, MAX_RUNS as u64))]
        runs: Option<u64>,
        /// Master seed (0 to 2^64 - 1; overrides the file; default 0).
        #[arg(long, allow_negative_numbers = true, value_parser = integer_in(0, u64::MAX))]
        seed: Option<u64>,
        /// Worker threads (1 to 1024; default: one per core).
        #[arg(long, allow_negative_numbers = true,
              value_parser = integer_in(1, MAX_THREADS as u64))]
        threads: Option<u64>,
        /// Run only shard K of N (1-based, 1 <= K <= N <= 10^8): the runs i with i mod N = K − 1.
        /// Its runs are streamed to OUT/runs.jsonl; combine the shards with `quadsim merge`.
        #[arg(
            long,
            value_name = "K/N",
            default_value = "1/1",
            allow_hyphen_values = true
        )]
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
    #[command(after_help = EXIT_CODES)]
    Merge {
        /// Shard output directories (or their runs.jsonl files).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

/// SIGINT and SIGTERM end the process with 128 + the signal number after removing the
/// temporaries in flight (see [`output_dir::remove_temporaries_and_exit`]). SIGXFSZ (a write
/// past the file size limit, `ulimit -f`) is caught and does nothing, so the write fails with
/// EFBIG and is reported as any write error (status 1, its temporary removed) instead of
/// killing the process with its temporaries left.
fn exit_on_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM, SIGXFSZ};
    signal_hook::flag::register(
        SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    )?;
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("signals".to_string())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                output_dir::remove_temporaries_and_exit(128 + signal);
            }
        })?;
    Ok(())
}

/// An error message on stderr; a closed or full stderr is ignored (the exit status tells).
fn report_error(message: &str) {
    let _ = writeln!(std::io::stderr().lock(), "error: {message}");
}

/// Whether standard output was closed when quadsim started. The Rust runtime reopens a closed
/// descriptor 0–2 on /dev/null, for reading and writing, before `main`: writes to it would then
/// vanish and the command exit 0 with its report lost. A shell's `> /dev/null` opens it
/// write-only, so descriptor 1 on /dev/null open for reading and writing is taken as closed
/// (`1<> /dev/null` alike).
#[cfg(unix)]
fn stdout_was_closed() -> bool {
    use rustix::fs::{fcntl_getfl, fstat, stat, FileType, OFlags};
    use std::os::fd::AsFd;
    let stdout = std::io::stdout();
    let fd = stdout.as_fd();
    let Ok(flags) = fcntl_getfl(fd) else {
        return true;
    };
    if flags & OFlags::RWMODE != OFlags::RDWR {
        return false;
    }
    match (fstat(fd), stat("/dev/null")) {
        (Ok(out), Ok(null)) => {
            FileType::from_raw_mode(out.st_mode) == FileType::CharacterDevice
                && out.st_rdev == null.st_rdev
        }
        (Err(_), _) => true,
        (Ok(_), Err(_)) => false,
    }
}

#[cfg(not(unix))]
fn stdout_was_closed() -> bool {
    false
}

/// The error when standard output was closed at start.
const STDOUT_CLOSED: &str = "standard output is closed: quadsim's report would be lost (redirect \
                             it to a file, a pipe or /dev/null)";

/// Parses the command line; help and version go to stdout (status 0, or 1 if stdout is full, a
/// closed pipe or closed), usage errors to stderr (status 2).
fn parse_cli() -> Result<Cli, ExitCode> {
    Cli::try_parse().map_err(|e| {
        if e.use_stderr() {
            let _ = e.print();
            return ExitCode::from(2);
        }
        if stdout_was_closed() {
            report_error(STDOUT_CLOSED);
            return ExitCode::FAILURE;
        }
        // clap colours for a terminal; its write error is ours to report.
        match e.print().and_then(|()| std::io::stdout().flush()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(_) => ExitCode::FAILURE,
        }
    })
}

fn main() -> ExitCode {
    if let Err(e) = exit_on_signals() {
        report_error(&format!(
            "cannot install the SIGINT/SIGTERM/SIGXFSZ handlers: {e}"
        ));
        return ExitCode::FAILURE;
    }
    let cli = match parse_cli() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    // Before anything is read or written: the report is part of every command's output.
    if stdout_was_closed() {
        report_error(STDOUT_CLOSED);
        return ExitCode::FAILURE;
    }
    let progress_bar = std::io::stderr().is_terminal();
    let (result, fail_on_divergence) = match cli.command {
        Command::Paper {
            out,
            overrides,
            reading,
            fail_on_divergence,
        } => (
            commands::paper(
                &RunOptions {
                    out,
                    overrides,
                    progress_bar,
                },
                reading.as_deref(),
            ),
            fail_on_divergence,
        ),
        Command::Run {
            file,
            out,
            overrides,
            fail_on_divergence,
        } => (
            commands::run(
                &file,
                &RunOptions {
                    out,
                    overrides,
                    progress_bar,
                },
            ),
            fail_on_divergence,
        ),
        Command::Campaign {
            file,
            runs,
            seed,
            threads,
            shard,
            resume,
            out,
        } => (
            commands::campaign(
                &CampaignOptions {
                    file,
                    runs: runs.map(|r| r as usize),
                    seed,
                    threads: threads.map(|t| t as usize),
                    shard,
                    resume,
                    out,
                },
                progress_bar,
            ),
            false,
        ),
        Command::Merge { inputs, out } => (commands::merge(&inputs, &out), false),
        Command::Reproduce {
            search,
            starts,
            seed,
            max_fitted,
            passes,
            threads,
            out,
        } => (
            // The bounds above keep every count far below usize::MAX.
            commands::reproduce(
                &out,
                search.then_some(SearchOptions {
                    starts: starts as usize,
                    seed,
                    max_fitted: max_fitted as usize,
                    passes: passes as usize,
                }),
                threads.map(|t| t as usize),
            ),
            false,
        ),
    };
    match result {
        Ok(done) if fail_on_divergence && done.diverged > 0 => {
            report_error(&format!(
                "{} run(s) diverged (--fail-on-divergence)",
                done.diverged
            ));
            ExitCode::from(EXIT_DIVERGED)
        }
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            report_error(&e.to_string());
            ExitCode::FAILURE
        }
    }
}
