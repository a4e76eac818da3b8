#!/usr/bin/env bash
# A 1000 x 1000 Rothermel fire against the automaton's run on the same grid (the fire
# alone: no actors, sensors that never sample; every cell burns): wall time and peak RSS
# of each as a whole process, interleaved, median of 5 (GNU time). `PROFILE=dist` for the
# fastest binary; the default is the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${PROFILE:-release}
cargo build --profile "$profile" -q -p wsan_cli
wsan="target/$profile/wsan"
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A t r
for model in automaton rothermel; do t[$model]=""; r[$model]=0; done
for _ in 1 2 3 4 5; do
  for model in automaton rothermel; do
    out=$( { /usr/bin/time -f "%e %M" "$wsan" run "configs/bench/fire-1000-$model.toml" > /dev/null; } 2>&1 | tail -1)
    t[$model]+="${out% *} "
    m=${out#* }; [ "$m" -gt "${r[$model]}" ] && r[$model]=$m
  done
done
printf "%10s %10s %15s\n" model "time (s)" "peak RSS (MiB)"
for model in automaton rothermel; do
  med=$(tr ' ' '\n' <<< "${t[$model]}" | grep . | median)
  printf "%10s %10s %15s\n" "$model" "$med" "$((r[$model] / 1024))"
done
