#!/usr/bin/env bash
# Installs pyarrow (Apache Arrow's Parquet reader, from PyPI) into target/venv-pyarrow, for
# the test that reads our own Parquet writer's files back independently
# (crates/telemetry/tests/files.rs, `pyarrow_reads_our_parquet_bit_for_bit`, with
# scripts/parquet_check.py; issue 21 item 4). Called by .ci/run; needs python3 with venv
# and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/venv-pyarrow
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c 'import pyarrow.parquet' 2>/dev/null; then
    echo "pyarrow ready: $venv" >&2
    exit 0
fi
mkdir -p target
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check 'pyarrow==26.0.1'
"$venv/bin/python" -c 'import pyarrow; print("pyarrow ready:", pyarrow.__version__)' >&2
