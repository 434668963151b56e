#!/usr/bin/env bash
# The library gate over every shared real model (../shared/data/meshes,
# flightgear/ included) at --jobs 1, at --jobs 1 --threads 1 (each model on
# one thread: the distances and derivation of a model are parallel
# otherwise, so --jobs 1 already uses more than one core) and at --jobs 2,
# RUNS times each (default 3), interleaved; prints each wall time and CPU
# time, the medians and the speedups, all measured in this run. Machines here
# are shared and noisy: read the medians.
#   bench/roundtrip_gate.sh [BUILD_DIR] [RUNS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
runs="${2:-3}"
data="$root/../shared/data/meshes"
if [ ! -d "$data" ]; then
  echo "skipped: ../shared/data not found"
  exit 0
fi
models=$(find "$data" -type f \( -name '*.obj' -o -name '*.glb' -o -name '*.off' \) | wc -l)
echo "library gate over $models models of $data, $(nproc) cores"
declare -a t1 t1s t2
for ((r = 1; r <= runs; r++)); do
  for config in "1 0" "1 1" "2 0"; do
    read -r jobs threads <<< "$config"
    start=$(date +%s.%N)
    cpu=$( { /usr/bin/time -f '%U %S' "$build/splitgram" roundtrip "$data" --max-chamfer 0.2% --max-hausdorff 1% \
      --jobs "$jobs" --threads "$threads" > /dev/null; } 2>&1 | tail -1 | awk '{print $1 + $2}')
    end=$(date +%s.%N)
    s=$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')
    printf 'run %d  --jobs %d --threads %d  %6.2f s wall  %6.2f s CPU\n' "$r" "$jobs" "$threads" "$s" "$cpu"
    if [ "$jobs" = 2 ]; then t2+=("$s"); elif [ "$threads" = 1 ]; then t1s+=("$s"); else t1+=("$s"); fi
  done
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
m1=$(median "${t1[@]}")
m1s=$(median "${t1s[@]}")
m2=$(median "${t2[@]}")
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
printf 'median --jobs 1: %.2f s, --jobs 1 --threads 1: %.2f s, --jobs 2: %.2f s\n' "$m1" "$m1s" "$m2"
printf 'speedup of --jobs 2: %sx over --jobs 1, %sx over one thread (target 1.7x)\n' "$(ratio "$m1" "$m2")" "$(ratio "$m1s" "$m2")"
