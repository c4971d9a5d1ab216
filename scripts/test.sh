#!/usr/bin/env bash
# Runs every test of argos, Rust and Python, on a fresh machine: creates a virtualenv (.venv),
# installs maturin, numpy, pytest, pytest-xdist and the references (Pinocchio, CasADi, ...) into
# it, runs `cargo test --release`, builds the Python package with maturin and runs pytest on two
# processes.
#
# One build profile for everything (docs/benchmarks.md, "The test suite's budget"): the tests
# run in the release profile, so the dependencies are compiled once for the Rust tests, the
# Python package (maturin's --release) and the CLI that the tests and the tour run
# (`cargo run --release`), and the physics tests run optimised. `cargo test` without --release
# (the dev profile) still works for a quick edit-compile-test loop.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=${ARGOS_VENV:-$root/.venv}
python=${PYTHON:-python3}

echo "== Python environment ($venv)"
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check -r scripts/requirements-test.txt

echo "== Rust tests (release profile)"
cargo test --release --workspace --exclude argos-py

echo "== Python package (maturin develop --release)"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop --release -q \
  -m crates/argos-py/Cargo.toml

echo "== Python tests (2 processes)"
"$venv/bin/python" -m pytest crates/argos-py/tests -q -n 2 --durations=15
