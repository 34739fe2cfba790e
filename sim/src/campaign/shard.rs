//! Shards of a campaign and their JSON Lines streams.
//!
//! Assignment: with `N` shards, run `i` (0-based) belongs to shard `K = i mod N + 1` (1-based,
//! as cargo-nextest's `--partition count:K/N`): round robin, so every shard gets the same number
//! of runs ±1 and an equal share of the expensive (non-diverging) ones whatever their order.
//!
//! Stream (`runs.jsonl`): the first line is a [`StreamHeader`] (the campaign's [`Fingerprint`]
//! and the shard), then one [`RunResult`] per line, compact JSON, in completion order, each
//! written with one `write` of the whole line as soon as the run finishes. A killed shard thus
//! loses only the runs in flight, plus at most one partial last line, which `--resume` cuts off
//! before it appends.

use super::merge::{first_difference, MergeError, ShardStream, StreamReader};
use super::verify::{check_record, Expected};
use super::{Campaign, Fingerprint, RunResult, MAX_RUNS, MAX_THREADS};
use crate::files::{self, Links};
use crate::run::simulate;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Mutex;

/// File name of a shard's stream inside its output directory.
pub const STREAM_FILE: &str = "runs.jsonl";

/// The `format` of a stream's header line; a stream of another format is refused.
pub const STREAM_FORMAT: &str = "quadsim-campaign-runs/1";

/// Shard `K` of `N` (1 ≤ K ≤ N ≤ [`MAX_RUNS`]); written `K/N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole campaign as one shard (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count`.
    pub fn new(index: usize, count: usize) -> Result<Self, String> {
        if count == 0 || count > MAX_RUNS || index == 0 || index > count {
            return Err(format!(
                "shard {index}/{count}: expected K/N with 1 <= K <= N <= {MAX_RUNS}"
            ));
        }
        Ok(Shard { index, count })
    }

    /// K (1-based).
    pub fn index(&self) -> usize {
        self.index
    }

    /// N.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether run `run` (0-based) belongs to this shard.
    pub fn contains(&self, run: usize) -> bool {
        run % self.count == self.index - 1
    }

    /// The runs of a campaign of `total` runs that belong to this shard, ascending.
    pub fn runs(&self, total: usize) -> impl ExactSizeIterator<Item = usize> + Send {
        (self.index - 1..total).step_by(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("shard `{s}`: expected K/N, e.g. 3/8 (1 <= K <= N)");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n)
    }
}

impl TryFrom<String> for Shard {
    type Error = String;

    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl From<Shard> for String {
    fn from(s: Shard) -> String {
        s.to_string()
    }
}

/// First line of a stream: what campaign and which shard its runs belong to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StreamHeader {
    /// [`STREAM_FORMAT`].
    pub format: String,
    /// The campaign.
    pub campaign: Fingerprint,
    /// The shard.
    pub shard: Shard,
}

impl StreamHeader {
    /// The header of `shard` of `campaign`.
    pub fn new(campaign: &Campaign, shard: Shard) -> Self {
        StreamHeader {
            format: STREAM_FORMAT.to_string(),
            campaign: campaign.fingerprint(),
            shard,
        }
    }
}

/// One JSON line (with its newline) of a serializable value.
pub(super) fn json_line(value: &impl Serialize) -> Result<String, String> {
    let mut line = serde_json::to_string(value).map_err(|e| e.to_string())?;
    line.push('\n');
    Ok(line)
}

/// Runs `pending` (a subset of `shard`'s runs) on `threads` workers (None: one per core) and
/// hands each result to `sink` as soon as it is finished (in completion order, one at a time).
/// Memory does not grow with the number of runs.
fn run_pending<I, F>(
    campaign: &Campaign,
    pending: I,
    threads: Option<usize>,
    sink: F,
) -> Result<(), String>
where
    I: Iterator<Item = usize> + Send,
    F: FnMut(RunResult) -> Result<(), String> + Send,
{
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(format!("{t} worker threads: expected 1 to {MAX_THREADS}"));
        }
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| e.to_string())?;
    let sink = Mutex::new(sink);
    pool.install(|| {
        pending.par_bridge().try_for_each(|index| {
            let (scenario, draw) = campaign
                .run_scenario(index)
                .map_err(|e| format!("run {index}: {e}"))?;
            let outcome = simulate(&scenario).map_err(|e| format!("run {index}: {e}"))?;
            let result = RunResult::new(index, draw, outcome);
            let mut sink = sink.lock().map_err(|_| "a campaign worker panicked")?;
            sink(result)
        })
    })
}

/// Runs one shard in memory and returns its stream: the header and the records in run order
/// (what a Ray task returns; [`ShardStream::to_jsonl`] gives the same lines as a file stream,
/// in run order).
pub fn shard_records(
    campaign: &Campaign,
    shard: Shard,
    threads: Option<usize>,
) -> Result<ShardStream, String> {
    let mut records = Vec::with_capacity(shard.runs(campaign.runs).len());
    run_pending(campaign, shard.runs(campaign.runs), threads, |r| {
        records.push(r);
        Ok(())
    })?;
    records.sort_by_key(|r| r.index);
    Ok(ShardStream {
        source: format!("shard {shard}"),
        header: StreamHeader::new(campaign, shard),
        records,
    })
}

/// What [`run_shard_to_file`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardReport {
    /// The stream file.
    pub stream: PathBuf,
    /// Runs of the shard already in the stream (resumed).
    pub kept: usize,
    /// Runs simulated now.
    pub ran: usize,
    /// Bytes of a partial last line cut off before resuming.
    pub cut_bytes: u64,
}

/// Set of run indices below `len`.
struct IndexSet(Vec<u64>);

impl IndexSet {
    fn new(len: usize) -> Self {
        IndexSet(vec![0; len.div_ceil(64)])
    }
    fn insert(&mut self, i: usize) -> bool {
        let (word, bit) = (i / 64, 1u64 << (i % 64));
        let fresh = self.0[word] & bit == 0;
        self.0[word] |= bit;
        fresh
    }
    fn contains(&self, i: usize) -> bool {
        self.0[i / 64] & (1u64 << (i % 64)) != 0
    }
}

/// Opens `path` to continue it — a regular file, not through a symbolic link ([`Links::Refuse`]:
/// a link must not make quadsim append outside its output directory), opened once for reading
/// and appending — checks that it is this shard's stream and every record a true run of it
/// (`verify`), cuts a partial last line off, and returns the file (appending at its end) with the
/// runs it holds.
fn reopen_stream(
    path: &Path,
    campaign: &Campaign,
    expected: &StreamHeader,
) -> Result<(File, IndexSet, usize, u64), String> {
    let runs = expected.campaign.runs;
    let mut kept = IndexSet::new(runs);
    let mut count = 0;
    let file = files::open_regular(
        path,
        OpenOptions::new().read(true).append(true),
        Links::Refuse,
    )
    .map_err(|e| format!("cannot resume {}: {e}", path.display()))?;
    let source = path.display().to_string();
    let cannot = |e: MergeError| format!("cannot resume: {e}");
    let stream = StreamReader::open(&source, BufReader::new(&file)).map_err(cannot)?;
    let header = stream.header();
    if header != expected {
        return Err(format!(
            "cannot resume {source}: it holds {} of another campaign than the one asked for ({})",
            if header.shard == expected.shard {
                format!("shard {}", header.shard)
            } else {
                format!("shard {} (asked: {})", header.shard, expected.shard)
            },
            first_difference(&header.campaign, &expected.campaign)
        ));
    }
    let tail = stream
        .records(|line, r| {
            let why = if r.index >= runs || !expected.shard.contains(r.index) {
                format!("run {} is not a run of shard {}", r.index, expected.shard)
            } else if !kept.insert(r.index) {
                format!("run {} appears twice", r.index)
            } else {
                let checked = campaign
                    .run_scenario(r.index)
                    .map_err(|e| e.to_string())
                    .and_then(|(scenario, draw)| {
                        let expected = Expected {
                            draws: &campaign.draws,
                            seed: campaign.seed,
                            kept: Some(&draw),
                            end_time: Some(scenario.end_time()),
                        };
                        check_record(&r, &expected)
                    });
                match checked {
                    Ok(()) => {
                        count += 1;
                        return Ok(());
                    }
                    Err(why) => format!("run {}: {why}", r.index),
                }
            };
            Err(MergeError::Corrupt {
                source: source.clone(),
                line,
                why,
            })
        })
        .map_err(cannot)?;
    if tail.cut_bytes > 0 {
        file.set_len(tail.complete_bytes).map_err(|e| {
            format!(
                "cannot cut the partial last line of {}: {e}",
                path.display()
            )
        })?;
    }
    Ok((file, kept, count, tail.cut_bytes))
}

/// Runs `shard` of `campaign`, appending every finished run to the stream `path` as it
/// completes. Without `resume` the stream must not exist yet; with it, an existing stream of the
/// same campaign and shard is continued (its complete runs kept, a partial last line cut off)
/// and a missing one is started. (`quadsim campaign` gives `OUT/`[`STREAM_FILE`].)
/// `progress(done, total)` is called after each run written, with the runs of this call.
pub fn run_shard_to_file(
    campaign: &Campaign,
    shard: Shard,
    path: &Path,
    resume: bool,
    threads: Option<usize>,
    progress: &mut (dyn FnMut(usize, usize) + Send),
) -> Result<ShardReport, String> {
    let header = StreamHeader::new(campaign, shard);
    let write_err = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    // `symlink_metadata`: a link (even a dangling one) is the stream's name taken, and refused.
    let (mut file, kept, kept_count, cut_bytes) = if resume && path.symlink_metadata().is_ok() {
        reopen_stream(path, campaign, &header)?
    } else {
        let mut file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => format!(
                    "{} exists: pass --resume to continue that campaign, or choose another --out",
                    path.display()
                ),
                _ => write_err(e),
            })?;
        if let Err(e) = file.write_all(json_line(&header)?.as_bytes()) {
            // A stream without its whole header holds nothing: removed, not left unresumable.
            drop(file);
            let _ = std::fs::remove_file(path);
            return Err(write_err(e));
        }
        (file, IndexSet::new(campaign.runs), 0, 0)
    };
    let pending_count = shard.runs(campaign.runs).len() - kept_count;
    let pending = shard.runs(campaign.runs).filter(|&i| !kept.contains(i));
    let mut ran = 0;
    run_pending(campaign, pending, threads, |r| {
        // One write of the whole line: a kill leaves at most one partial line.
        file.write_all(json_line(&r)?.as_bytes())
            .map_err(write_err)?;
        ran += 1;
        progress(ran, pending_count);
        Ok(())
    })?;
    file.sync_data().map_err(write_err)?;
    Ok(ShardReport {
        stream: path.to_path_buf(),
        kept: kept_count,
        ran,
        cut_bytes,
    })
}
