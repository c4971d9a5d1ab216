#!/usr/bin/env bash
# Runs every test of argos, Rust and Python, on a fresh machine: creates a virtualenv (.venv),
# installs maturin, numpy, pytest and Pinocchio (pin) into it, runs `cargo test`, builds the
# Python package with maturin and runs pytest.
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

echo "== Rust tests"
cargo test --workspace --exclude argos-py

echo "== Python package (maturin develop --release)"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop --release -q \
  -m crates/argos-py/Cargo.toml

echo "== Python tests"
"$venv/bin/python" -m pytest crates/argos-py/tests -q
