#!/usr/bin/env bash
# Checks and derives every CGA rule file (.cga, .sg) under a folder, as a
# CityEngine user would bring them: prints one line per file and a summary.
#
#   scripts/cga-corpus.sh [--splitgram BIN] [--min-pass PERCENT] DIR
#
# A file passes when `splitgram check` reports no error, or only errors for
# imports of CityEngine libraries the workspace does not have (one E0206 per
# such import, no cascade), and when `splitgram derive` on the default lot
# succeeds within 60 s, assets it cannot find a warning as in CityEngine
# (a library file, W0115, has nothing to derive).
# Exits 1 when fewer than PERCENT of the files pass (default 0: report only).
set -uo pipefail

bin="$(dirname "$0")/../build/splitgram"
min_pass=0
while [[ $# -gt 1 ]]; do
  case "$1" in
    --splitgram) bin="$2"; shift 2 ;;
    --min-pass) min_pass="$2"; shift 2 ;;
    *) echo "cga-corpus.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
dir="${1:?usage: cga-corpus.sh [--splitgram BIN] [--min-pass PERCENT] DIR}"
[[ -d "$dir" ]] || { echo "cga-corpus.sh: $dir is not a folder" >&2; exit 2; }
[[ -x "$bin" ]] || { echo "cga-corpus.sh: $bin is not executable (build first)" >&2; exit 2; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
total=0 passed=0 clean=0 libraries_missing=0 derived=0
printf '%-60s %-22s %-10s %s\n' "file" "check" "derive" "first error"
while IFS= read -r -d '' f; do
  total=$((total + 1))
  "$bin" check "$f" >"$tmp/check.out" 2>&1
  errors=$(grep -c ': error:' "$tmp/check.out")
  missing=$(grep ': error:' "$tmp/check.out" | grep -c 'names the workspace project')
  imports=$(grep -cE '^\s*import .*"/[^"]*"' "$f")
  library=$(grep -c 'W0115' "$tmp/check.out")
  first=$(grep -m1 ': error:' "$tmp/check.out" | sed -E 's/^[^:]*:[0-9]+:[0-9]+: error: //' | cut -c1-90)
  if [[ $errors -eq 0 ]]; then
    check="ok"
    clean=$((clean + 1))
  elif [[ $errors -eq $missing && $missing -le $imports ]]; then
    check="missing library ($missing)"
    libraries_missing=$((libraries_missing + 1))
  else
    check="$errors errors"
  fi
  derive="-"
  if [[ $errors -eq 0 && $library -eq 0 ]]; then
    if timeout 90 "$bin" derive "$f" -o "$tmp/out.glb" --max-seconds 60 --missing-assets warn >"$tmp/derive.out" 2>&1; then
      derive="ok"
      derived=$((derived + 1))
    else
      derive="failed"
      [[ -z "$first" ]] && first=$(grep -m1 'error' "$tmp/derive.out" | cut -c1-90)
    fi
  elif [[ $errors -eq 0 && $library -gt 0 ]]; then
    derive="library"
  fi
  if [[ ( "$check" == "ok" && ( "$derive" == "ok" || "$derive" == "library" ) ) || "$check" == missing* ]]; then
    passed=$((passed + 1))
  fi
  printf '%-60s %-22s %-10s %s\n' "${f#"$dir"/}" "$check" "$derive" "$first"
done < <(find "$dir" \( -name '*.cga' -o -name '*.sg' \) -type f -print0 | sort -z)

pct=0
[[ $total -gt 0 ]] && pct=$((100 * passed / total))
echo
echo "files: $total; check without errors: $clean; only missing libraries: $libraries_missing; derived: $derived; pass: $passed ($pct%)"
if [[ $pct -lt $min_pass ]]; then
  echo "cga-corpus.sh: $pct% passed, fewer than the $min_pass% asked" >&2
  exit 1
fi
