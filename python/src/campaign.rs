//! `quadflat.campaign`'s native half: one shard of a `quadsim` campaign, run in Rust without the
//! GIL and returned as its JSON Lines stream, and the merge of such streams into the
//! `campaign.json` text — the same functions as `quadsim campaign --shard` and `quadsim merge`
//! (`quadsim::campaign`), so a Ray campaign equals the CLI's bit for bit.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use quadsim::campaign::{merge, shard_records, Campaign, Shard, ShardStream};
use std::path::PathBuf;

/// Runs shard `shard` of `shards` of the campaign (`campaign`: a campaign file, None: the
/// default campaign; `runs`, `seed` override it as the CLI's flags do) on `threads` threads
/// (None: one per core) and returns its stream: a header line, then one record per run, in run
/// order.
#[pyfunction]
#[pyo3(signature = (campaign=None, runs=None, seed=None, shard=1, shards=1, threads=None))]
fn campaign_shard(
    py: Python<'_>,
    campaign: Option<PathBuf>,
    runs: Option<usize>,
    seed: Option<u64>,
    shard: usize,
    shards: usize,
    threads: Option<usize>,
) -> PyResult<String> {
    let c = Campaign::resolve(campaign.as_deref(), runs, seed)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let shard = Shard::new(shard, shards).map_err(PyValueError::new_err)?;
    py.detach(|| shard_records(&c, shard, threads).and_then(|s| s.to_jsonl()))
        .map_err(PyRuntimeError::new_err)
}

/// Merges shard streams (as `campaign_shard` returns them) into the `campaign.json` text of the
/// campaign, exactly as `quadsim merge` writes it. ValueError if they are not the shards of one
/// campaign, all of them, once.
#[pyfunction]
fn campaign_merge(py: Python<'_>, streams: Vec<String>) -> PyResult<String> {
    py.detach(|| {
        let parsed = streams
            .iter()
            .enumerate()
            .map(|(i, text)| ShardStream::parse(&format!("stream {i}"), text.as_bytes()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let merged = merge(parsed).map_err(|e| e.to_string())?;
        let mut json = Vec::new();
        merged.write_json(&mut json)?;
        String::from_utf8(json).map_err(|e| e.to_string())
    })
    .map_err(PyValueError::new_err)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(campaign_shard, m)?)?;
    m.add_function(wrap_pyfunction!(campaign_merge, m)?)?;
    Ok(())
}
