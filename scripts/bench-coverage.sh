#!/usr/bin/env bash
# The coverage numbers of the README: `wsan coverage --json` of 10^6 sensors on 1000 x 1000
# cells of 10 m (r = 5 m, radio range 15 m), whole process, median wall time and peak RSS
# of 5 runs (GNU time), the deployments taken in turn:
#   grid     configs/deployment/paper-grid.toml, rows and cols raised
#   uniform  configs/deployment/uniform.toml, rows, cols and count raised
#   poisson  configs/deployment/poisson.toml, rows and cols raised (about 10^6 sensors)
#   strip    a `file` deployment: 10^6 sensors crowded in a strip 100 m high across the
#            10 km domain, 3 km from its top (a hundred to a bucket 2r wide, where the
#            domain's mean is one): drawn as `uniform` on 10 x 1000 cells, written with
#            `--positions` and moved down
# `PROFILE=release scripts/bench-coverage.sh` measures the README's quick-to-build default
# instead of the `dist` binary, `WSAN=path/to/wsan` a binary built before (to compare
# builds); `RUNS=N` takes N runs of each.
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${PROFILE:-dist}
runs=${RUNS:-5}
if [ -z "${WSAN:-}" ]; then
  cargo build --profile "$profile" -q -p wsan_cli
fi
wsan=$(realpath "${WSAN:-target/$profile/wsan}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

raise() { sed -e 's/^rows = .*/rows = 1000/; s/^cols = .*/cols = 1000/' "$@"; }
raise configs/deployment/paper-grid.toml > "$work/grid.toml"
raise configs/deployment/poisson.toml > "$work/poisson.toml"
raise configs/deployment/uniform.toml | sed -e 's/^count = .*/count = 1000000/' > "$work/uniform.toml"
sed -e 's/^rows = .*/rows = 10/; s/^cols = .*/cols = 1000/; s/^count = .*/count = 1000000/' \
  configs/deployment/uniform.toml > "$work/band.toml"
"$wsan" coverage "$work/band.toml" --positions "$work/band.csv" > /dev/null
awk -F, 'NR == 1 { print; next } { printf "%s,%.6f\n", $1, $2 + 3000 }' "$work/band.csv" > "$work/strip.csv"
raise configs/deployment/uniform.toml \
  | sed -e 's/^deployment = .*/deployment = "file"/; s/^count = .*/positions = "strip.csv"/' \
  > "$work/strip.toml"
for s in grid uniform poisson strip; do
  grep -q 'rows = 1000' "$work/$s.toml" || { echo "bench-coverage: $s.toml not raised" >&2; exit 1; }
done

median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A times rss
for _ in $(seq "$runs"); do
  for s in grid uniform poisson strip; do
    out=$( { /usr/bin/time -f "%e %M" "$wsan" coverage "$work/$s.toml" --json > "$work/$s.json"; } 2>&1 | tail -1)
    times[$s]+="${out% *} "
    r=${out#* }; [ "$r" -gt "${rss[$s]:-0}" ] && rss[$s]=$r
  done
done
printf "%-10s %9s %9s %15s %s\n" deployment sensors "time (s)" "peak RSS (MiB)" covered
for s in grid uniform poisson strip; do
  sensors=$(grep -o '"sensors":[0-9]*' "$work/$s.json" | grep -o '[0-9]*')
  covered=$(grep -o '"covered":[0-9.e-]*' "$work/$s.json" | cut -d: -f2)
  printf "%-10s %9s %9s %15s %s\n" "$s" "$sensors" "$(printf '%s\n' ${times[$s]} | median)" \
    "$((rss[$s] / 1024))" "$covered"
done
