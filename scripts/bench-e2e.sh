#!/usr/bin/env bash
# Whole-process benchmarks of the `suspension` CLI (issue 16): times the real binary on
#   - estimate on a generated 55 s lap and a 30-minute lap, batch and `mode = "stream"`
#     (virtual-experiment kind, 1600 Hz,
#     written into a temporary folder first; their generation is timed too),
#   - NSGA-II on ZDT1 at 25,000 evaluations,
#   - telemetry on one and on five Sufni SST files (../shared/data/sufni_sst; skipped when
#     absent), and on the one-hour 1 kHz log of issue 21's speed target
#     (scripts/make-hour-sst.py: the five files concatenated) with its default outputs
#     (the full-rate series as `timeseries.parquet`), with the series as `timeseries.csv`
#     instead (`timeseries_format = "csv"`), with tables and figures only, without the
#     series (`timeseries = false`: the 200 Hz MCAP, tables and figures), and with the
#     full-rate MCAP (`mcap_rate_hz = "full"`),
#     CPU time being the target's measure (docs/validation/telemetry.md, "Speed"),
#   - a 100 km road at 0.05 m spacing,
# RUNS times each (default 5), and prints per case the median wall time, CPU time (user +
# system, all threads) and peak resident memory (/usr/bin/time's maximum RSS), and the size
# of the estimate's MCAP output per 10 s of log.
#
#   scripts/bench-e2e.sh [BINARY]        (default: target/release/suspension, built first)
#   RUNS=3 LONG=0 scripts/bench-e2e.sh   (LONG=0 leaves out the 30-minute lap)
#   just bench-e2e
#
# `--max-memory 8GiB`: the 30-minute lap is beyond the default 4 GiB budget (issue 15).
# Timings depend on the machine and its load: compare before/after on the same machine,
# quiet. Results of this script are recorded in docs/validation.md, "End-to-end speed".
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
runs=${RUNS:-5}
long=${LONG:-1}
if [ $# -ge 1 ]; then
    bin=$(realpath "$1")
else
    cargo build --release --locked -q -p suspension-cli
    bin=$root/target/release/suspension
fi
[ -x /usr/bin/time ] || { echo "needs /usr/bin/time (Debian package time)" >&2; exit 1; }
shared=$(realpath -m "$root/../shared/data/sufni_sst")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/bench-e2e.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

lap() { # name duration_s: a custom virtual experiment at ~8 m/s on ISO class C
    local len
    len=$(awk -v d="$2" 'BEGIN { printf "%.0f", d * 8.5 + 50 }')
    cat <<TOML
[[experiment]]
name = "$1"
kind = "virtual-experiment"

[experiment.virtual-experiment]
scenario = "custom"
duration_s = $2
initial_speed_m_s = 8.0
control = "speed"
truth = "minimal"
digits = 6

[experiment.virtual-experiment.speed]
times_s = [0.0]
speeds_m_s = [8.0]

[[experiment.virtual-experiment.track]]
type = "iso"
class = "C"
length_m = $len
seed = 3
TOML
}
estimate() { # name log [mode]
    printf '[[experiment]]\nname = "%s"\nkind = "estimate"\n\n[experiment.estimate]\nfile = "%s"\nmode = "%s"\n' "$1" "$2" "${3:-batch}"
}
sst() { # name file [extra keys of [experiment.telemetry]]
    cat <<TOML
[[experiment]]
name = "$1"
kind = "telemetry"

[experiment.telemetry]
format = "sst"
file = "$2"
${3:-}

[experiment.telemetry.sufni]
head_angle_deg = 63.5
fork_stroke_mm = 180.0
shock_stroke_mm = 65.0
leverage_ratio_file = "$shared/linkage_dashboard.txt"
front = { method = "as5600-isosceles-triangle", arm_mm = 134.9375, max_mm = 234.15625 }
rear = { method = "as5600-triangle", arm1_mm = 98.9, arm2_mm = 202.8, max_mm = 230.0 }

TOML
}

lap lap-55s 55 > "$tmp/gen-55s.toml"
lap lap-30min 1800 > "$tmp/gen-30min.toml"
estimate estimate-55s "$tmp/gen/lap-55s/virtual.mcap" > "$tmp/estimate-55s.toml"
estimate estimate-30min "$tmp/gen/lap-30min/virtual.mcap" > "$tmp/estimate-30min.toml"
estimate estimate-55s-stream "$tmp/gen/lap-55s/virtual.mcap" stream > "$tmp/estimate-55s-stream.toml"
estimate estimate-30min-stream "$tmp/gen/lap-30min/virtual.mcap" stream > "$tmp/estimate-30min-stream.toml"
printf '[[experiment]]\nname = "zdt1"\nkind = "optimise"\n\n[experiment.optimise]\nproblem = "zdt1"\n\n[experiment.optimise.nsga2]\nseed = 0\nmax_evaluations = 25000\n' > "$tmp/zdt1.toml"
printf '[[experiment]]\nname = "road-100km"\nkind = "road"\n\n[experiment.road]\nclass = "D"\nlength_m = 100000.0\nspacing_m = 0.05\nseed = 1\n' > "$tmp/road.toml"
sst sst-1 "$shared/00642.SST" > "$tmp/sst-1.toml"
: > "$tmp/sst-5.toml"
for f in 00642 00643 00647 00648 00649; do sst "sst-$f" "$shared/$f.SST" >> "$tmp/sst-5.toml"; done
sst sst-hour "$tmp/hour.SST" > "$tmp/sst-hour.toml"
sst sst-hour-tables "$tmp/hour.SST" $'timeseries = false\nmcap = false' > "$tmp/sst-hour-tables.toml"
sst sst-hour-full "$tmp/hour.SST" 'mcap_rate_hz = "full"' > "$tmp/sst-hour-full.toml"
sst sst-hour-nocsv "$tmp/hour.SST" 'timeseries = false' > "$tmp/sst-hour-nocsv.toml"
sst sst-hour-csv "$tmp/hour.SST" 'timeseries_format = "csv"' > "$tmp/sst-hour-csv.toml"

# run NAME CONFIG OUT [RUNS]: median wall, CPU, peak RSS of RUNS fresh runs
run() {
    local name=$1 cfg=$2 out=$3 n=${4:-$runs} i
    : > "$tmp/times"
    for ((i = 0; i < n; i++)); do
        /usr/bin/time -f "%e %U %S %M" -o "$tmp/t" "$bin" run "$cfg" --out "$out" --fresh --max-memory 8GiB \
            > /dev/null 2> "$tmp/stderr" || { cat "$tmp/stderr" >&2; exit 1; }
        tail -n 1 "$tmp/t" >> "$tmp/times"
    done
    awk -v name="$name" -v n="$n" '
        { w[NR] = $1; c[NR] = $2 + $3; m[NR] = $4 }
        function median(a,   k, j, t, b) {
            for (k = 1; k <= n; k++) b[k] = a[k]
            for (k = 1; k <= n; k++) for (j = k + 1; j <= n; j++) if (b[j] < b[k]) { t = b[k]; b[k] = b[j]; b[j] = t }
            return n % 2 ? b[(n + 1) / 2] : (b[n / 2] + b[n / 2 + 1]) / 2
        }
        END { printf "| %-22s | %5d | %8.3f | %8.3f | %8.1f |\n", name, n, median(w), median(c), median(m) / 1024 }
    ' "$tmp/times"
}

echo "binary: $bin"
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| case                   |  runs |   wall s |    CPU s | peak MiB |"
echo "| ---------------------- | ----- | -------- | -------- | -------- |"
run "generate 55 s lap" "$tmp/gen-55s.toml" "$tmp/gen" 1
run "estimate 55 s lap" "$tmp/estimate-55s.toml" "$tmp/out"
run "estimate 55 s, stream" "$tmp/estimate-55s-stream.toml" "$tmp/out"
size55=$(stat -c %s "$tmp/out/estimate-55s/estimate.mcap")
if [ "$long" = 1 ]; then
    run "generate 30 min lap" "$tmp/gen-30min.toml" "$tmp/gen" 1
    run "estimate 30 min lap" "$tmp/estimate-30min.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    run "estimate 30 min, stream" "$tmp/estimate-30min-stream.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    size30=$(stat -c %s "$tmp/out/estimate-30min/estimate.mcap")
fi
run "ZDT1 25,000 evaluations" "$tmp/zdt1.toml" "$tmp/out"
if [ -d "$shared" ]; then
    run "telemetry, 1 SST file" "$tmp/sst-1.toml" "$tmp/out"
    run "telemetry, 5 SST files" "$tmp/sst-5.toml" "$tmp/out"
    python3 scripts/make-hour-sst.py "$tmp/hour.SST" "$shared" > /dev/null
    run "telemetry, 1 h log" "$tmp/sst-hour.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    run "  tables/figures only" "$tmp/sst-hour-tables.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    run "  series as CSV" "$tmp/sst-hour-csv.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    run "  no series file" "$tmp/sst-hour-nocsv.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    run "  MCAP at full rate" "$tmp/sst-hour-full.toml" "$tmp/out" "$(( runs < 3 ? runs : 3 ))"
    rm -f "$tmp/hour.SST"
else
    echo "(no $shared: SST cases skipped)"
fi
run "road 100 km at 0.05 m" "$tmp/road.toml" "$tmp/out"
echo
awk -v b="$size55" 'BEGIN { printf "estimate.mcap, 55 s lap: %.2f MB (%.3f MB per 10 s)\n", b / 1e6, b / 1e6 / 5.5 }'
if [ "$long" = 1 ]; then
    awk -v b="$size30" 'BEGIN { printf "estimate.mcap, 30 min lap: %.1f MB (%.3f MB per 10 s)\n", b / 1e6, b / 1e6 / 180 }'
fi
