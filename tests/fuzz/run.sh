#!/usr/bin/env bash
# Runs every fuzz target for a bounded time from its seeds and prints how many
# inputs each executed. A crash input is saved in tests/fuzz/crashes/ and the
# script fails; after fixing, move it to tests/fuzz/regressions/<target>/ so
# that ctest replays it for ever.
#   tests/fuzz/run.sh BUILD_DIR [SECONDS_PER_TARGET]
set -uo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:?usage: run.sh BUILD_DIR [SECONDS]}"
seconds="${2:-60}"
crashes="$root/tests/fuzz/crashes"
mkdir -p "$crashes"
status=0
for target in fuzz_grammar fuzz_derive fuzz_mesh fuzz_extract fuzz_manifest fuzz_image fuzz_cityjson fuzz_points; do
  bin="$build/tests/fuzz/$target"
  corpus="$(mktemp -d)"
  case "$target" in
    fuzz_grammar) seeds=("$root/tests/golden" "$root/examples" "$root/tests/bad/grammars") ;;
    fuzz_derive) seeds=("$root/tests/golden" "$root/examples") ;;
    fuzz_mesh) seeds=("$root/tests/fuzz/corpus/fuzz_mesh") ;;
    fuzz_extract) seeds=("$root/tests/fuzz/corpus/fuzz_extract") ;;
    fuzz_manifest) seeds=("$root/tests/fuzz/corpus/fuzz_manifest") ;;
    fuzz_image) seeds=("$root/tests/fuzz/corpus/fuzz_image") ;;
    fuzz_cityjson) seeds=("$root/tests/fuzz/corpus/fuzz_cityjson" "$root/tests/bad/cities") ;;
    fuzz_points) seeds=("$root/tests/fuzz/corpus/fuzz_points") ;;
  esac
  log="$(mktemp)"
  "$bin" "$corpus" "${seeds[@]}" "$root/tests/fuzz/regressions/$target" \
    -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$crashes/$target-" >"$log" 2>&1
  code=$?
  execs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 | grep -Eo '[0-9]+$' || echo "?")
  cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 || true)
  if [ "$code" -ne 0 ]; then
    echo "$target: FAILED after $execs executions ($cov); see below"
    tail -40 "$log"
    status=1
  else
    echo "$target: $execs executions in ${seconds} s ($cov), no crash"
  fi
  rm -rf "$corpus" "$log"
done
exit $status
