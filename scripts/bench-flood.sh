#!/usr/bin/env bash
# The Performance numbers of the README: the flood benchmark at N = 100, 300, 1000, 2000.
#  1. `cargo bench -p wsan_kernel --bench flood`: the lean heap reference, the bucket floor
#     and wsan's kernel, in-process, median of 5 (3 at 2000), counts checked equal; and the
#     paper scenario's runs per second on one core.
#  2. `wsan run configs/bench/flood-N.toml` as a whole process, traces off: median wall time
#     and peak RSS of 5 runs (GNU time).
#  3. The 1000 x 1000 flood with `--trace` (detail = full): messages per second.
#  4. The 1000 x 1000 flood with the first-order energy model against without, median of 7.
#  5. `wsan batch` on the paper-claim sweep with 5 000 seeds (10 000 runs), traces off,
#     with --jobs 1 and 2: runs per second, median of 5.
# The binary is built with the `dist` profile (fat LTO, one codegen unit), the one for
# benchmarks and long batches; `PROFILE=release scripts/bench-flood.sh` measures the
# README's quick-to-build default instead. `cargo bench` uses the `bench` profile, also fat.
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=${SIZES:-"100 300 1000 2000"}
profile=${PROFILE:-dist}
cargo build --profile "$profile" -q -p wsan_cli
wsan="target/$profile/wsan"
cargo bench -q -p wsan_kernel --bench flood -- $sizes

median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
echo
printf "%6s %14s %14s\n" N "wsan run (s)" "peak RSS (MiB)"
for n in $sizes; do
  times=(); rss=0
  for _ in 1 2 3 4 5; do
    out=$( { /usr/bin/time -f "%e %M" "$wsan" run "configs/bench/flood-$n.toml" > /dev/null; } 2>&1 | tail -1)
    times+=("${out% *}")
    r=${out#* }; [ "$r" -gt "$rss" ] && rss=$r
  done
  printf "%6s %14s %14s\n" "$n" "$(printf '%s\n' "${times[@]}" | median)" "$((rss / 1024))"
done

echo
# Energy: the 1000 x 1000 flood with the first-order model on (every broadcast and
# reception paid for) against the same flood without, interleaved, median of 7 (targets:
# model "none" within 3% of the kernel before energy existed, "first-order" within 25%).
off=(); on=()
for _ in 1 2 3 4 5 6 7; do
  off+=("$( { /usr/bin/time -f "%e" "$wsan" run configs/bench/flood-1000.toml > /dev/null; } 2>&1 | tail -1)")
  on+=("$( { /usr/bin/time -f "%e" "$wsan" run configs/bench/flood-1000-energy.toml > /dev/null; } 2>&1 | tail -1)")
done
echo "1000 x 1000 flood: energy off $(printf '%s\n' "${off[@]}" | median) s, first-order on $(printf '%s\n' "${on[@]}" | median) s"

echo
# Traced: median of 3 runs; the last file is checked by the reference Python reader when the
# mcap package is at hand (pip install mcap zstandard lz4).
trace=$(mktemp --suffix=.mcap)
rates=(); traced=()
for _ in 1 2 3; do
  start=$(date +%s.%N)
  "$wsan" -v run configs/bench/flood-1000.toml --trace "$trace" 2> "$trace.log" > /dev/null
  end=$(date +%s.%N)
  msgs=$(grep -o 'messages=[0-9]*' "$trace.log" | grep -o '[0-9]*' | tail -1)
  rate=$(awk -v m="$msgs" -v s="$start" -v e="$end" 'BEGIN { printf "%.2f", m / (e - s) / 1e6 }')
  secs=$(awk -v s="$start" -v e="$end" 'BEGIN { printf "%.2f", e - s }')
  echo "traced 1000 x 1000 flood: $msgs messages in $secs s = $rate million messages per second"
  rates+=("$rate"); traced+=("$secs")
done
echo "median: $(printf '%s\n' "${rates[@]}" | median) million messages per second"
ls -l "$trace" | awk '{ printf "trace size: %.1f MiB\n", $5 / 1048576 }'
if python3 -c "import mcap, zstandard" 2> /dev/null; then
  python3 scripts/check-traces.py "$trace"
fi

echo
# Reading that trace back: median wall time and peak RSS of 3, beside the traced run's wall
# time and the plain run's memory (the targets: verify within 1.5x the traced run and the
# plain run's memory + 64 MiB; replay --summary-only and --json within 0.1 s and 32 MiB;
# render --at within 1 s and the plain run's memory).
plain_rss=$( { /usr/bin/time -f "%M" "$wsan" run configs/bench/flood-1000.toml > /dev/null; } 2>&1 | tail -1)
echo "the plain run's peak RSS: $((plain_rss / 1024)) MiB; the traced run: median $(printf '%s\n' "${traced[@]}" | median) s"
half=$("$wsan" replay --json "$trace" | python3 -c 'import json, sys; print(json.load(sys.stdin)["end_ns"] / 2e9)')
printf "%-40s %9s %15s\n" "on the traced 1000 x 1000 flood" "time (s)" "peak RSS (MiB)"
measure() {
  local label=$1 times=() rss=0 out r
  shift
  for _ in 1 2 3; do
    out=$( { /usr/bin/time -f "%e %M" "$@" > /dev/null; } 2>&1 | tail -1)
    times+=("${out% *}")
    r=${out#* }; [ "$r" -gt "$rss" ] && rss=$r
  done
  printf "%-40s %9s %15s\n" "$label" "$(printf '%s\n' "${times[@]}" | median)" "$((rss / 1024))"
}
measure "wsan verify" "$wsan" verify "$trace"
measure "wsan replay --summary-only" "$wsan" replay --summary-only "$trace"
measure "wsan replay --json" "$wsan" replay --json "$trace"
measure "wsan replay --from $half --to $half" "$wsan" replay --from "$half" --to "$half" "$trace"
measure "wsan render --at $half (PNG)" "$wsan" render "$trace" --at "$half" --out "$trace.png"
rm -f "$trace" "$trace.log" "$trace.png"

echo
# Batch: paper-claim with 5 000 seeds per planner, each run's result journalled as usual.
work=$(mktemp -d)
sed "s/^seeds = .*/seeds = 5000/; s#^scenario = .*#scenario = \"$PWD/configs/paper-20x20.toml\"#" \
  configs/sweeps/paper-claim.toml > "$work/sweep.toml"
for jobs in 1 2; do
  rates=()
  for i in 1 2 3 4 5; do
    out=$("$wsan" batch "$work/sweep.toml" --out "$work/out-$jobs-$i" --jobs "$jobs" 2> /dev/null)
    rates+=("$(echo "$out" | grep -o '([0-9]* runs/s)' | grep -o '[0-9]*')")
  done
  echo "wsan batch paper-claim, 10 000 runs, --jobs $jobs: median $(printf '%s\n' "${rates[@]}" | median) runs per second"
done
rm -rf "$work"
