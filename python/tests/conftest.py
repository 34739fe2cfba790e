"""Shared helpers: the repository root and the Rust cross-check programs (`cargo run --release
--locked`, built once per session; CI has built them already in its `cargo test` step)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAPER_PARAMS = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3]


def cargo_example(package: str, example: str, args: list[str], stdin: str = "") -> list[dict]:
    """Runs a Rust example and returns its JSON Lines output. Fails (never skips) without cargo:
    these tests compare against Rust and have no meaning otherwise."""
    cargo = shutil.which("cargo")
    assert cargo, "cargo is needed: these tests compare the Python package with the Rust crates"
    result = subprocess.run(
        [cargo, "run", "--release", "--locked", "--quiet", "-p", package, "--example", example, "--", *args],
        cwd=ROOT,
        input=stdin,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, f"{example} failed: {result.stderr}"
    return [json.loads(line) for line in result.stdout.splitlines() if line.strip()]


@pytest.fixture(scope="session")
def reference_vectors() -> dict:
    with open(ROOT / "generated" / "reference_vectors.json") as f:
        return json.load(f)["functions"]
