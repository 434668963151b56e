#!/usr/bin/env bash
# Runs every fuzz target (two at a time) for a bounded time from its seeds and prints how many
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
# One target: fuzz it, then print one line (and the log's tail on failure).
# Returns the fuzzer's exit code.
fuzz_one() {
  local target="$1" bin="$build/tests/fuzz/$1" corpus log code execs cov
  local -a seeds
  corpus="$(mktemp -d)"
  case "$target" in
    fuzz_grammar) seeds=("$root/tests/golden" "$root/examples" "$root/tests/bad/grammars") ;;
    fuzz_derive) seeds=("$root/tests/golden" "$root/examples") ;;
    fuzz_cityjson) seeds=("$root/tests/fuzz/corpus/fuzz_cityjson" "$root/tests/bad/cities") ;;
    *) seeds=("$root/tests/fuzz/corpus/$target") ;;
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
  else
    echo "$target: $execs executions in ${seconds} s ($cov), no crash"
  fi
  rm -rf "$corpus" "$log"
  return "$code"
}

# Two targets at a time (CI has two cores); each pair's output is printed
# whole, one target after the other, so that the lines do not interleave.
status=0
targets=(fuzz_grammar fuzz_derive fuzz_mesh fuzz_extract fuzz_manifest fuzz_image fuzz_cityjson fuzz_points fuzz_table)
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  out_a="$(mktemp)"
  out_b="$(mktemp)"
  fuzz_one "${targets[i]}" >"$out_a" 2>&1 &
  pid_a=$!
  pid_b=
  if [ $((i + 1)) -lt ${#targets[@]} ]; then
    fuzz_one "${targets[i + 1]}" >"$out_b" 2>&1 &
    pid_b=$!
  fi
  wait "$pid_a" || status=1
  if [ -n "$pid_b" ]; then wait "$pid_b" || status=1; fi
  cat "$out_a" "$out_b"
  rm -f "$out_a" "$out_b"
done
exit $status
