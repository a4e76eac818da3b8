#!/usr/bin/env bash
# What dispatch costs: configs/bench/fleet-1000.toml (1000 x 1000 sensors, 20 actors, 200
# fires over an hour, each flooding the network) run with each dispatch policy, interleaved,
# median wall time of RUNS runs (default 3) each, and the ratio to `nearest-start` (target:
# `hungarian` at most 1.10). The floods are the same in every variant; what differs is the
# dispatch and the actors' walks it leads to. Built with the `dist` profile as the flood
# benchmark is (PROFILE=release for the quick build; WSAN=path runs a binary at hand;
# POLICIES="nearest-start hungarian" a subset, nearest-start first).
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${PROFILE:-dist}
runs=${RUNS:-3}
[ -n "${WSAN:-}" ] || cargo build --profile "$profile" -q -p wsan_cli
wsan="${WSAN:-target/$profile/wsan}"
policies=(${POLICIES:-nearest-start nearest hungarian auction})
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for p in "${policies[@]}"; do
  sed "s/^policy = \"nearest-start\"/policy = \"$p\"/" configs/bench/fleet-1000.toml > "$tmp/$p.toml"
done
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A times
for _ in $(seq "$runs"); do
  for p in "${policies[@]}"; do
    t=$( { /usr/bin/time -f "%e" "$wsan" run "$tmp/$p.toml" --json > "$tmp/$p.json"; } 2>&1 | tail -1)
    times[$p]="${times[$p]:-} $t"
  done
done
base=$(printf '%s\n' ${times[nearest-start]} | median)
printf "%-14s %10s %8s %12s %14s %10s\n" policy "median (s)" ratio assignments reassignments "all out (s)"
for p in "${policies[@]}"; do
  m=$(printf '%s\n' ${times[$p]} | median)
  read -r a r o < <(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['fleet']; print(s['dispatch']['assignments'], s['dispatch']['reassignments'], (s['all_out_ns'] or 0)/1e9)" "$tmp/$p.json")
  printf "%-14s %10s %8s %12s %14s %10s\n" "$p" "$m" "$(awk -v a="$m" -v b="$base" 'BEGIN {printf "%.3f", a / b}')" "$a" "$r" "$o"
done
