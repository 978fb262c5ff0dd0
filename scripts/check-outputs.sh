#!/usr/bin/env bash
# Runs every config in configs/ with the release `suspension` binary and records a SHA-256
# of every output file (summary.json, config.resolved.toml, CSV, SVG, MCAP), so a refactor
# can show that behaviour and outputs are unchanged.
#
#   scripts/check-outputs.sh mint  FILE   # write the manifest of the current tree to FILE
#   scripts/check-outputs.sh check FILE   # run again and compare with FILE; exit 1 on change
#
# The committed manifest is fixtures/outputs.sha256 (see fixtures/README.md); re-mint it
# with `scripts/check-outputs.sh mint fixtures/outputs.sha256` when an output changes on
# purpose, and say why in the commit. `sufni-sst.toml` needs ../shared/data/sufni_sst.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?usage: $0 mint|check FILE}
file=${2:?usage: $0 mint|check FILE}
# The commit is part of every output's provenance (summary.json, MCAP metadata): fixed
# here, so that the manifest compares behaviour, not the commit (crates/suspension-cli/build.rs).
SUSPENSION_BUILD_COMMIT=check-outputs cargo build --release --locked -p suspension-cli
bin=target/release/suspension
out=target/check-outputs
rm -rf "$out" target/figures
mkdir -p "$out"
for cfg in configs/*.toml; do
    name=$(basename "$cfg" .toml)
    if [ "$name" = thesis-figures ]; then
        # Its estimate runs read ../target/figures/ (relative to configs/).
        dest=target/figures
    else
        dest="$out/$name"
    fi
    echo "== $cfg -> $dest" >&2
    "$bin" run "$cfg" --out "$dest" --fresh --jobs 2 2>"$out/$name.log" ||
        { cat "$out/$name.log" >&2; echo "run of $cfg failed" >&2; exit 1; }
    [ "$name" = thesis-figures ] && { rm -rf "$out/$name"; cp -r target/figures "$out/$name"; }
done
# report.html / index.html / report-data.json are views of the files hashed here (the same
# figures and summary) plus the run's provenance (commit, command line, paths), rebuilt by
# every template change of issue 17: left out.
manifest=$(cd "$out" && find . -type f ! -name '*.log' ! -name 'checkpoint*' \
    ! -name report.html ! -name index.html ! -name report-data.json -print0 |
    sort -z | xargs -0 sha256sum)
case "$mode" in
    mint) printf '%s\n' "$manifest" >"$file"; echo "wrote $(wc -l <"$file") hashes to $file" ;;
    check)
        if diff <(printf '%s\n' "$manifest") "$file" >"$out/diff.txt"; then
            echo "outputs unchanged: $(wc -l <"$file") files"
        else
            echo "outputs differ from $file:"; cat "$out/diff.txt"; exit 1
        fi ;;
    *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
