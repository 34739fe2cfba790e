"""Monte Carlo campaigns of the ``quadsim`` simulator on Ray (``pip install ./python[ray]``).

A campaign is the ``quadsim campaign`` one (``scenarios/README.md``, "Campaign files"): per run,
seeded draws of mass and inertia errors and disturbance amplitudes and phases, each run's draws
depending only on (seed, run index). :func:`run_ray` runs it as one Ray task per shard (run i in
shard ``i mod shards``), each task the Rust campaign code, and merges the shards exactly as
``quadsim merge`` does: the result equals ``quadsim campaign``'s ``campaign.json``.
"""

from __future__ import annotations

import json
import os
from typing import Any

from ._native import campaign_merge, campaign_shard

__all__ = ["campaign_merge", "campaign_shard", "run_ray"]


def run_ray(
    campaign: str | os.PathLike[str] | None = None,
    runs: int | None = None,
    seed: int | None = None,
    shards: int | None = None,
    address: str | None = None,
    threads_per_shard: int = 1,
) -> dict[str, Any]:
    """Runs a campaign on Ray and returns its ``campaign.json`` as a dict (``campaign``,
    ``summary``, ``runs`` in index order).

    ``campaign``: a campaign file (it and its base scenario must be readable at the same path on
    every worker), None for the default campaign; ``runs`` and ``seed`` override it as
    ``--runs`` / ``--seed`` do. ``shards``: number of Ray tasks (default: the cluster's CPUs
    divided by ``threads_per_shard``); each task asks for ``threads_per_shard`` CPUs and runs
    its shard on as many threads. Ray is initialised by the caller; if it is not,
    ``ray.init(address=address)`` is called (``address=None``: a local cluster).
    """
    import ray  # the optional extra: pip install ./python[ray]

    if threads_per_shard < 1:
        raise ValueError(f"threads_per_shard = {threads_per_shard}: expected at least 1")
    if not ray.is_initialized():
        ray.init(address=address)
    if shards is None:
        shards = max(1, int(ray.cluster_resources().get("CPU", 1)) // threads_per_shard)
    if shards < 1:
        raise ValueError(f"shards = {shards}: expected at least 1")
    path = None if campaign is None else os.fspath(campaign)

    @ray.remote(num_cpus=threads_per_shard)
    def shard_task(k: int) -> str:
        return campaign_shard(path, runs, seed, k, shards, threads_per_shard)

    streams = ray.get([shard_task.remote(k) for k in range(1, shards + 1)])
    return json.loads(campaign_merge(streams))
