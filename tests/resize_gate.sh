#!/bin/sh
# ctest (label realdata): every shared real model, extracted, derived on its
# recorded start scope (or lot) and on one 1.5 times as wide (derive --scope): the wide
# mesh's box must be 1.5 times as wide (within 2 %) and no higher or deeper, so
# no triangle lies outside the widened box. (Issue #14's other resize checks,
# patterns growing with their span and contacts kept, are not measured here.)
#   sh tests/resize_gate.sh SPLITGRAM SOURCE_DIR OUT_DIR
bin="$1"
src="$2"
out="$3"
. "$src/tests/shared_data.sh"
rm -rf "$out"
mkdir -p "$out"
passed=0
failed=0
for model in $(find "$data" -type f \( -name '*.obj' -o -name '*.glb' -o -name '*.off' \) | sort); do
  name=$(basename "$model")
  stem=${name%.*}
  dir="$out/$stem"
  if ! "$bin" extract "$model" -o "$dir" > "$dir.log" 2>&1; then
    echo "FAIL $name: extract failed"; failed=$((failed + 1)); continue
  fi
  grammar="$dir/$(echo "$stem" | sed 's/[^A-Za-z0-9_-]/_/g').sg"
  scope=$(sed -n 's/^@StartScope(x=\([^,]*\), y=\([^,]*\), z=\([^)]*\)).*/\1 \2 \3/p' "$grammar")
  if [ -z "$scope" ]; then
    # A massing grammar records its lot (@StartLot("x,z ...")): --scope W x H x D
    # stretches it along its first edge (W) and across it (D), W and D being the
    # lot's extent in that frame (any polygon); H is the attrs'.
    scope=$(sed -n 's/^@StartLot("\([^"]*\)").*/\1/p' "$grammar" | tr ', ' '  ' | awk '{
      ex = $3 - $1; ez = $4 - $2; l = sqrt(ex * ex + ez * ez); ex /= l; ez /= l;
      for (i = 1; i < NF; i += 2) {
        u = ($i - $1) * ex + ($(i + 1) - $2) * ez; v = ($(i + 1) - $2) * ex - ($i - $1) * ez;
        if (i == 1 || u < ulo) ulo = u; if (i == 1 || u > uhi) uhi = u;
        if (i == 1 || v < vlo) vlo = v; if (i == 1 || v > vhi) vhi = v }
      printf "%.6f 1 %.6f", uhi - ulo, vhi - vlo }')
  fi
  set -- $scope
  wide=$(awk -v w="$1" 'BEGIN {printf "%.6f", 1.5 * w}')
  box0=$("$bin" derive "$grammar" -o "$dir/same.glb" --summary 2>&1 | sed -n 's/^bbox: //p')
  box1=$("$bin" derive "$grammar" -o "$dir/wide.glb" --scope "${wide}x$2x$3" --summary 2>&1 | sed -n 's/^bbox: //p')
  verdict=$(echo "$box0 $box1" | awk '{
    # x0 y0 z0 .. x1 y1 z1 for each box
    w0 = $5 - $1; h0 = $6 - $2; d0 = $7 - $3; w1 = $12 - $8; h1 = $13 - $9; d1 = $14 - $10;
    if (NF != 14 || w0 <= 0) { print "no box"; exit }
    r = w1 / w0; ok = (r >= 1.47 && r <= 1.53) && h1 <= h0 * 1.0001 + 1e-6 && d1 <= d0 * 1.0001 + 1e-6;
    printf "%s width x%.3f height x%.3f depth x%.3f", ok ? "PASS" : "FAIL", r, h1 / h0, (d0 > 0 ? d1 / d0 : 1) }')
  case "$verdict" in
    PASS*) passed=$((passed + 1)); echo "PASS $name: ${verdict#PASS }" ;;
    *) failed=$((failed + 1)); echo "FAIL $name: ${verdict#FAIL }" ;;
  esac
done
echo "resize: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
