#!/usr/bin/env bash
# Issue #6's three experiments in one run: targets change the grammar
# (Figure 7), robustness to noise, and the sweep of Γ' against Γ* with its
# plot (needs python3-matplotlib; the CSV is written either way).
#   bench/guide_experiments.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$build/guide_experiments}"
bin="$build/bench/guide_experiments"
mkdir -p "$out"
"$bin" figure7
echo
"$bin" noise
echo
model="$root/../shared/data/meshes/easy3d_house.obj"
if [ ! -f "$model" ]; then
  echo "sweep skipped: ../shared/data not found"
  exit 0
fi
"$bin" sweep "$model" "$out/sweep_easy3d_house.csv"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 "$root/bench/plot_sweep.py" "$out/sweep_easy3d_house.csv" "$out/sweep_easy3d_house.png" \
    "easy3d_house.obj: guided extraction towards one grammar value at a time"
else
  echo "plot skipped: python3-matplotlib is not installed (the CSV is $out/sweep_easy3d_house.csv)"
fi
