#!/usr/bin/env bash
# Installs Foxglove's Python MCAP reader (the `mcap` package with `mcap-protobuf-support`
# and `protobuf`, from PyPI) into target/venv-mcap, for the test that decodes our protobuf
# MCAP files with the schemas they carry (crates/telemetry/tests/files.rs,
# `foxglove_python_reader_decodes_every_message`; issue 16). Called by .ci/run; needs
# python3 with venv and PyPI.
set -euo pipefail
exec bash "$(dirname "$0")/pip-venv.sh" mcap 'mcap, mcap_protobuf, google.protobuf' \
    'mcap==1.6.0' 'mcap-protobuf-support==0.6.0' 'protobuf==7.37.1'
