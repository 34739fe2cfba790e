#!/usr/bin/env bash
# Every test of the project, Rust and Python, after installing what they need: the derivation's
# Python dependencies (CasADi, codegen/requirements.txt), the Python package from this checkout
# with its RotorPy, Ray and pytest extras, then `cargo test --workspace --release` and pytest.
# `.ci/run` calls it; on a fresh machine it needs the Rust toolchain and CPython >= 3.9 with pip
# (it installs into the active Python environment: use a virtualenv to keep it apart).
#
# QUADFLAT_REQUIRE_DERIVATION=1 (as CI sets it) makes a missing or failing CasADi derivation an
# error of the Rust build instead of a fallback to the committed IR.
set -euo pipefail
cd "$(dirname "$0")/.."
pip=(python3 -m pip install --quiet --disable-pip-version-check)

echo "== installing the derivation's Python dependencies (codegen/requirements.txt)"
"${pip[@]}" -r codegen/requirements.txt

echo "== the Rust tests"
cargo test --workspace --release --locked

echo "== installing the Python package (./python[rotorpy,ray,test])"
# pip builds the extension in an isolated environment where CasADi is not importable: there the
# maps come from the committed IR, which the Rust tests above have just checked against the
# derivation (tests/generated_is_fresh.rs).
QUADFLAT_REQUIRE_DERIVATION=0 "${pip[@]}" './python[rotorpy,ray,test]'

echo "== the Python tests"
python3 -m pytest -q python/tests
