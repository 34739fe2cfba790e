//! Reading shard streams and merging them into the campaign's result.
//!
//! The merge of the streams of every shard of a campaign is exactly the unsharded campaign's
//! result: the records are put in run order, and the summary is computed from them in that order
//! (so its sums are the same floating-point sums); the records themselves round-trip through
//! their JSON lines bit for bit (shortest round-trip printing, `float_roundtrip` parsing).

use super::shard::{json_line, StreamHeader, STREAM_FILE, STREAM_FORMAT};
use super::verify::{check_record, Expected};
use super::{
    check_draws, check_runs, summarize, summary_markdown, Fingerprint, RunResult, Summary,
};
use crate::files::{self, Links};
use serde::Serialize;
use std::fmt;
use std::io::{BufRead, Read, Write};
use std::path::Path;

/// Longest line a stream may have [bytes] (a record is about 500).
pub const MAX_LINE_BYTES: u64 = 1 << 16;

/// Why streams could not be read or merged.
#[derive(Clone, Debug, PartialEq)]
pub enum MergeError {
    /// A stream could not be read.
    Io {
        /// The stream.
        source: String,
        /// The system's message.
        error: String,
    },
    /// A complete line of a stream is not what a stream holds there.
    Corrupt {
        /// The stream.
        source: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// Nothing to merge.
    NoInput,
    /// Two streams belong to different campaigns.
    DifferentCampaigns {
        /// The first stream.
        first: String,
        /// The stream that differs from it.
        other: String,
        /// The first field that differs, with both values.
        difference: String,
    },
    /// Runs of the campaign are missing, or given more than once.
    Gaps {
        /// Runs in no stream, ascending.
        missing: Vec<usize>,
        /// Runs in more than one place, ascending.
        duplicated: Vec<usize>,
    },
}

/// At most this many ranges of indices are printed.
const SHOWN_RANGES: usize = 10;

/// Ascending indices as ranges, `0-4, 7, 9-12`, the first [`SHOWN_RANGES`] of them.
fn ranges(sorted: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let mut j = i;
        while j + 1 < sorted.len() && sorted[j + 1] == sorted[j] + 1 {
            j += 1;
        }
        if out.len() == SHOWN_RANGES {
            out.push("…".to_string());
            break;
        }
        out.push(if i == j {
            sorted[i].to_string()
        } else {
            format!("{}-{}", sorted[i], sorted[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

impl fmt::Display for MergeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MergeError::Io { source, error } => write!(f, "cannot read {source}: {error}"),
            MergeError::Corrupt { source, line, why } => write!(f, "{source}, line {line}: {why}"),
            MergeError::NoInput => write!(f, "no shard streams to merge"),
            MergeError::DifferentCampaigns {
                first,
                other,
                difference,
            } => write!(
                f,
                "{other} is not a shard of the campaign of {first}: {difference}"
            ),
            MergeError::Gaps {
                missing,
                duplicated,
            } => {
                let mut parts = Vec::new();
                if !missing.is_empty() {
                    parts.push(format!(
                        "{} runs missing (indices {})",
                        missing.len(),
                        ranges(missing)
                    ));
                }
                if !duplicated.is_empty() {
                    parts.push(format!(
                        "{} runs given more than once (indices {})",
                        duplicated.len(),
                        ranges(duplicated)
                    ));
                }
                write!(
                    f,
                    "incomplete merge: {}; nothing written (resume the shards that lack runs \
                     with --resume, give each shard once)",
                    parts.join("; ")
                )
            }
        }
    }
}

impl std::error::Error for MergeError {}

/// The first field in which two fingerprints differ, with both values.
pub(super) fn first_difference(a: &Fingerprint, b: &Fingerprint) -> String {
    let fields: [(&str, String, String); 6] = [
        ("base", format!("{:?}", a.base), format!("{:?}", b.base)),
        (
            "base scenario (digest)",
            a.base_digest.clone(),
            b.base_digest.clone(),
        ),
        (
            "overrides",
            format!("{:?}", a.overrides),
            format!("{:?}", b.overrides),
        ),
        ("draws", format!("{:?}", a.draws), format!("{:?}", b.draws)),
        ("seed", a.seed.to_string(), b.seed.to_string()),
        ("runs", a.runs.to_string(), b.runs.to_string()),
    ];
    fields
        .into_iter()
        .find(|(_, x, y)| x != y)
        .map_or("the same campaign".to_string(), |(name, x, y)| {
            format!("{name} {x} vs {y}")
        })
}

/// Where a stream's complete lines end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StreamTail {
    /// Bytes of complete lines (header included).
    pub complete_bytes: u64,
    /// Bytes after them: a partial last line (a run being written when the shard was killed).
    pub cut_bytes: u64,
}

/// A stream being read: its header is read on opening, its records by
/// [`StreamReader::records`].
pub struct StreamReader<R> {
    source: String,
    reader: R,
    header: StreamHeader,
    header_bytes: u64,
}

/// One line of at most [`MAX_LINE_BYTES`] into `buf` (cleared first); its length (0 at the end).
fn read_line(
    reader: &mut impl BufRead,
    buf: &mut Vec<u8>,
    source: &str,
) -> Result<usize, MergeError> {
    buf.clear();
    reader
        .take(MAX_LINE_BYTES)
        .read_until(b'\n', buf)
        .map_err(|e| MergeError::Io {
            source: source.to_string(),
            error: e.to_string(),
        })
}

impl<R: BufRead> StreamReader<R> {
    /// Reads the header line of the stream `reader` (`source` names it in errors).
    pub fn open(source: &str, mut reader: R) -> Result<Self, MergeError> {
        let corrupt = |why: String| MergeError::Corrupt {
            source: source.to_string(),
            line: 1,
            why,
        };
        let mut buf = Vec::new();
        let n = read_line(&mut reader, &mut buf, source)?;
        if buf.last() != Some(&b'\n') {
            return Err(corrupt(if n == 0 {
                "empty stream (no header line)".to_string()
            } else {
                "no complete header line".to_string()
            }));
        }
        let header: StreamHeader = serde_json::from_slice(&buf).map_err(|e| {
            corrupt(format!(
                "not a campaign stream header ({STREAM_FORMAT}): {e}"
            ))
        })?;
        if header.format != STREAM_FORMAT {
            return Err(corrupt(format!(
                "stream format {:?}, expected {STREAM_FORMAT:?}",
                header.format
            )));
        }
        // The campaign's size and draws as a campaign file would have them (a header is read
        // before anything is allocated from it).
        let campaign = &header.campaign;
        check_runs(campaign.runs, "campaign.runs")
            .and_then(|_| check_draws(&campaign.draws, "campaign."))
            .map_err(|e| corrupt(format!("not a campaign stream header: {e}")))?;
        Ok(StreamReader {
            source: source.to_string(),
            reader,
            header,
            header_bytes: n as u64,
        })
    }

    /// The stream's header.
    pub fn header(&self) -> &StreamHeader {
        &self.header
    }

    /// Reads every complete record, handed to `on_record` with its 1-based line number. A
    /// partial last line (no newline: a run being written when the shard was killed) is not a
    /// record: it is reported in the [`StreamTail`]; any other malformed line is an error.
    pub fn records(
        mut self,
        mut on_record: impl FnMut(usize, RunResult) -> Result<(), MergeError>,
    ) -> Result<StreamTail, MergeError> {
        let mut buf = Vec::new();
        let mut complete_bytes = self.header_bytes;
        for line in 2.. {
            let n = read_line(&mut self.reader, &mut buf, &self.source)?;
            if n == 0 {
                break;
            }
            if buf.last() != Some(&b'\n') {
                if n as u64 == MAX_LINE_BYTES {
                    return Err(MergeError::Corrupt {
                        source: self.source,
                        line,
                        why: format!("line longer than {MAX_LINE_BYTES} bytes"),
                    });
                }
                return Ok(StreamTail {
                    complete_bytes,
                    cut_bytes: n as u64,
                });
            }
            complete_bytes += n as u64;
            let record: RunResult =
                serde_json::from_slice(&buf).map_err(|e| MergeError::Corrupt {
                    source: self.source.clone(),
                    line,
                    why: format!("not a run record: {e}"),
                })?;
            on_record(line, record)?;
        }
        Ok(StreamTail {
            complete_bytes,
            cut_bytes: 0,
        })
    }
}

/// One shard's stream in memory: where it came from, its header, its records.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardStream {
    /// Where it came from (a path, or `shard K/N`), for messages.
    pub source: String,
    /// Its header.
    pub header: StreamHeader,
    /// Its complete records, in stream order.
    pub records: Vec<RunResult>,
}

impl ShardStream {
    /// Parses a stream (see [`StreamReader`]); a partial last line is dropped.
    pub fn parse<R: BufRead>(source: &str, reader: R) -> Result<Self, MergeError> {
        let stream = StreamReader::open(source, reader)?;
        let header = stream.header().clone();
        let mut records = Vec::new();
        stream.records(|_, r| {
            records.push(r);
            Ok(())
        })?;
        Ok(ShardStream {
            source: source.to_string(),
            header,
            records,
        })
    }

    /// The stream as JSON Lines text: the header line, then one line per record.
    pub fn to_jsonl(&self) -> Result<String, String> {
        let mut text = json_line(&self.header)?;
        for r in &self.records {
            text.push_str(&json_line(r)?);
        }
        Ok(text)
    }
}

/// Reads the stream `path`: a stream file, or a directory holding [`STREAM_FILE`] — a regular
/// file either way (a FIFO or a device is refused before it is opened, [`crate::files`]); a
/// merge input, whose links are followed (see [`read_stream_with`]).
pub fn read_stream(path: &Path) -> Result<ShardStream, MergeError> {
    read_stream_with(path, Links::Follow)
}

/// [`read_stream`], with `links` deciding whether the stream file may be a symbolic link
/// ([`Links::Refuse`] for the stream of an output directory quadsim writes).
pub fn read_stream_with(path: &Path, links: Links) -> Result<ShardStream, MergeError> {
    let file_path = if path.is_dir() {
        path.join(STREAM_FILE)
    } else {
        path.to_path_buf()
    };
    let source = file_path.display().to_string();
    let file = files::open_to_read(&file_path, links).map_err(|e| MergeError::Io {
        source: source.clone(),
        error: e.to_string(),
    })?;
    ShardStream::parse(&source, std::io::BufReader::new(file))
}

/// A campaign's result: `campaign.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignOutput {
    /// What campaign it is.
    pub campaign: Fingerprint,
    /// Statistics over the runs.
    pub summary: Summary,
    /// Every run, in run order.
    pub runs: Vec<RunResult>,
}

impl CampaignOutput {
    /// Writes `campaign.json` (pretty-printed JSON).
    pub fn write_json(&self, w: impl Write) -> Result<(), String> {
        serde_json::to_writer_pretty(w, self).map_err(|e| e.to_string())
    }

    /// The summary as Markdown (`campaign_summary.md`).
    pub fn summary_markdown(&self) -> String {
        summary_markdown(&self.summary)
    }
}

/// Merges the streams of a campaign's shards (any partition, in any order) into its result.
/// Refuses streams of different campaigns, records that are not runs of their stream's shard or
/// not what the campaign draws and writes for their index (`verify`: the stream and line are
/// named), and a set of runs that is not exactly the campaign's (missing or repeated indices).
pub fn merge(streams: Vec<ShardStream>) -> Result<CampaignOutput, MergeError> {
    let first = streams.first().ok_or(MergeError::NoInput)?;
    let campaign = first.header.campaign.clone();
    let first_source = first.source.clone();
    let mut runs = Vec::new();
    // The base's values of what the campaign does not draw: the first record's.
    let mut kept = None;
    for stream in streams {
        if stream.header.campaign != campaign {
            return Err(MergeError::DifferentCampaigns {
                first: first_source,
                other: stream.source.clone(),
                difference: first_difference(&campaign, &stream.header.campaign),
            });
        }
        let shard = stream.header.shard;
        if let Some(bad) = stream
            .records
            .iter()
            .position(|r| r.index >= campaign.runs || !shard.contains(r.index))
        {
            return Err(MergeError::Corrupt {
                source: stream.source.clone(),
                line: bad + 2,
                why: format!(
                    "run {} is not a run of shard {shard} of {} runs",
                    stream.records[bad].index, campaign.runs
                ),
            });
        }
        for (i, r) in stream.records.iter().enumerate() {
            let expected = Expected {
                draws: &campaign.draws,
                seed: campaign.seed,
                kept: kept.as_ref(),
                end_time: None,
            };
            check_record(r, &expected).map_err(|why| MergeError::Corrupt {
                source: stream.source.clone(),
                line: i + 2,
                why: format!("run {}: {why}", r.index),
            })?;
            kept.get_or_insert(r.draw);
        }
        runs.extend(stream.records);
    }
    runs.sort_by_key(|r| r.index);
    let mut duplicated: Vec<usize> = runs
        .windows(2)
        .filter(|w| w[0].index == w[1].index)
        .map(|w| w[0].index)
        .collect();
    duplicated.dedup();
    let mut missing = Vec::new();
    let mut next = 0;
    for r in &runs {
        missing.extend(next..r.index);
        next = r.index + 1;
    }
    missing.extend(next..campaign.runs);
    if !missing.is_empty() || !duplicated.is_empty() {
        return Err(MergeError::Gaps {
            missing,
            duplicated,
        });
    }
    let summary = summarize(&campaign, &runs);
    Ok(CampaignOutput {
        campaign,
        summary,
        runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_compress_and_truncate() {
        assert_eq!(ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
        let many: Vec<usize> = (0..100).step_by(2).collect();
        assert_eq!(ranges(&many).split(", ").count(), SHOWN_RANGES + 1);
        assert!(ranges(&many).ends_with('…'));
    }
}
