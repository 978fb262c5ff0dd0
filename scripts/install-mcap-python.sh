#!/usr/bin/env bash
# Installs Foxglove's Python MCAP reader (the `mcap` package with `mcap-protobuf-support`
# and `protobuf`, from PyPI) into target/venv-mcap, for the test that decodes our protobuf
# MCAP files with the schemas they carry (crates/telemetry/tests/files.rs,
# `foxglove_python_reader_decodes_every_message`; issue 16). Called by .ci/run; needs
# python3 with venv and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/venv-mcap
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c 'import mcap, mcap_protobuf, google.protobuf' 2>/dev/null; then
    echo "mcap python ready: $venv" >&2
    exit 0
fi
mkdir -p target
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check \
    'mcap==1.6.0' 'mcap-protobuf-support==0.6.0' 'protobuf==7.37.1'
"$venv/bin/python" -c 'import mcap; print("mcap python ready:", mcap.__version__)' >&2
