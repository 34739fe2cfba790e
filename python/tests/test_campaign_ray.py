"""quadflat.campaign: run_ray on a local 2-CPU Ray cluster equals the CLI's unsharded campaign
(`quadsim campaign`), and the merge refuses what `quadsim merge` refuses."""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest
import ray
from conftest import ROOT

from quadflat import campaign

RUNS, SEED = 6, 3


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def cli_campaign_json(tmp_path_factory: pytest.TempPathFactory) -> str:
    """campaign.json of `quadsim campaign --runs 6 --seed 3` (the default campaign), unsharded."""
    cargo = shutil.which("cargo")
    assert cargo, "cargo is needed: the test compares with the quadsim CLI"
    out = tmp_path_factory.mktemp("cli") / "campaign"
    args = [
        "campaign",
        "--runs",
        str(RUNS),
        "--seed",
        str(SEED),
        "--threads",
        "2",
        "--out",
        str(out),
    ]
    subprocess.run(
        [cargo, "run", "--release", "--locked", "--quiet", "-p", "quadsim-cli", "--", *args],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    return (out / "campaign.json").read_text()


def test_run_ray_equals_the_cli_campaign(local_ray, cli_campaign_json: str) -> None:
    expected = json.loads(cli_campaign_json)
    assert len(expected["runs"]) == RUNS
    for shards in (2, 4):
        got = campaign.run_ray(runs=RUNS, seed=SEED, shards=shards)
        assert got == expected, f"{shards} shards"
        assert [r["index"] for r in got["runs"]] == list(range(RUNS))


def test_the_merge_of_shards_is_the_cli_file_byte_for_byte(cli_campaign_json: str) -> None:
    streams = [campaign.campaign_shard(None, RUNS, SEED, k, 3) for k in (3, 1, 2)]
    assert campaign.campaign_merge(streams) == cli_campaign_json


def test_missing_and_foreign_shards_are_refused() -> None:
    streams = [campaign.campaign_shard(None, RUNS, SEED, k, 3) for k in (1, 3)]
    with pytest.raises(ValueError, match=r"2 runs missing \(indices 1, 4\)"):
        campaign.campaign_merge(streams)
    other = campaign.campaign_shard(None, RUNS, SEED + 1, 2, 3)
    with pytest.raises(ValueError, match="seed 3 vs 4"):
        campaign.campaign_merge(streams + [other])
    with pytest.raises(ValueError, match="K/N"):
        campaign.campaign_shard(None, RUNS, SEED, 4, 3)


def test_edited_records_and_unbounded_threads_are_refused() -> None:
    """The merge re-derives every record from (seed, index), as `quadsim merge` does (issue 19)."""
    stream = campaign.campaign_shard(None, RUNS, SEED, 1, 1)
    header, first, *rest = stream.splitlines()
    record = json.loads(first)
    record["draw"]["mass_factor"] = 1.0
    edited = "\n".join([header, json.dumps(record), *rest]) + "\n"
    with pytest.raises(ValueError, match=r"stream 0, line 2: run 0: `draw.mass_factor` = 1.0"):
        campaign.campaign_merge([edited])
    record = json.loads(first)
    record["isi"] = -1.0
    edited = "\n".join([header, json.dumps(record), *rest]) + "\n"
    with pytest.raises(ValueError, match=r"`isi` = -1.0"):
        campaign.campaign_merge([edited])
    with pytest.raises(RuntimeError, match="expected 1 to 1024"):
        campaign.campaign_shard(None, RUNS, SEED, 1, 1, 1_000_000)
