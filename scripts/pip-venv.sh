#!/usr/bin/env bash
# A Python virtual environment with pinned PyPI packages for a test's second reader, made
# once: `scripts/pip-venv.sh NAME IMPORTS PACKAGE...` creates target/venv-NAME and installs
# the PACKAGEs (pinned `name==version`) unless its python already imports IMPORTS (a
# comma-separated `import` list). Used by scripts/install-pyarrow.sh and
# scripts/install-mcap-python.sh; needs python3 with venv and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
name=${1:?usage: $0 NAME IMPORTS PACKAGE...}
imports=${2:?usage: $0 NAME IMPORTS PACKAGE...}
shift 2
[ $# -ge 1 ] || { echo "usage: $0 NAME IMPORTS PACKAGE..." >&2; exit 2; }
venv=target/venv-$name
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import $imports" 2>/dev/null; then
    echo "$name ready: $venv" >&2
    exit 0
fi
mkdir -p target
python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check "$@"
"$venv/bin/python" -c "import $imports" || { echo "$name: cannot import $imports after the install" >&2; exit 1; }
echo "$name ready: $venv ($*)" >&2
