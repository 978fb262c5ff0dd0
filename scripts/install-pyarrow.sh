#!/usr/bin/env bash
# Installs pyarrow (Apache Arrow's Parquet reader, from PyPI) into target/venv-pyarrow, for
# the test that reads our own Parquet writer's files back independently
# (crates/telemetry/tests/files.rs, `pyarrow_reads_our_parquet_bit_for_bit`, with
# scripts/parquet_check.py; issue 21 item 4). Called by .ci/run; needs python3 with venv
# and PyPI.
set -euo pipefail
exec bash "$(dirname "$0")/pip-venv.sh" pyarrow 'pyarrow.parquet' 'pyarrow==26.0.1'
