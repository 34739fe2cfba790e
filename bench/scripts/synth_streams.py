#!/usr/bin/env python3
"""Synthesizes the shard streams of a large campaign from a real one, to time `quadsim merge`.

    synth_streams.py STREAM RUNS SHARDS OUT_DIR

STREAM is a real `runs.jsonl` (any campaign); OUT_DIR/shard-K/runs.jsonl gets, for every run i of a
campaign of RUNS runs with i mod SHARDS = K - 1, a copy of one of STREAM's records (record i mod n)
with its index set to i, in a shuffled order (fixed seed: shards write in completion order). The
headers are STREAM's with `runs` = RUNS and the shard K/SHARDS, so merge accepts them and does
all its work (parse, sort, check, summarize, write) on RUNS records.
"""

import json
import random
import re
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    stream, runs, shards, out = Path(argv[1]), int(argv[2]), int(argv[3]), Path(argv[4])
    lines = stream.read_text().splitlines()
    header = json.loads(lines[0])
    records = [line for line in lines[1:] if line]
    index = re.compile(r'^\{"index":\d+,')
    assert all(index.match(r) for r in records), "records start with their index"
    bodies = [index.sub("", r, count=1) for r in records]
    header["campaign"]["runs"] = runs
    rng = random.Random(1)
    for k in range(1, shards + 1):
        header["shard"] = f"{k}/{shards}"
        mine = list(range(k - 1, runs, shards))
        rng.shuffle(mine)
        d = out / f"shard-{k}"
        d.mkdir(parents=True, exist_ok=True)
        with open(d / "runs.jsonl", "w") as f:
            f.write(json.dumps(header, separators=(",", ":")) + "\n")
            for i in mine:
                f.write(f'{{"index":{i},{bodies[i % len(bodies)]}\n')
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
