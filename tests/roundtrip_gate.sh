#!/bin/sh
# ctest (label realdata): the library gate over every shared real model, as a
# studio's CI would run it: thresholds, two jobs, the JUnit report, the
# Markdown summary, heat maps of failing models, and the checked-in baseline
# (tests/roundtrip/baseline.json), so a change that makes a model worse by more
# than 10 % fails even under the thresholds. Rewrite the baseline with
#   build/splitgram roundtrip ../shared/data/meshes --baseline tests/roundtrip/baseline.json --update-baseline
#   sh tests/roundtrip_gate.sh SPLITGRAM SOURCE_DIR OUT_DIR
bin="$1"
src="$2"
out="$3"
. "$src/tests/shared_data.sh"
mkdir -p "$out"
"$bin" roundtrip "$data" --max-chamfer 0.2% --max-hausdorff 1% --min-fscore 0.95 --jobs 2 \
  --baseline "$src/tests/roundtrip/baseline.json" --junit "$out/gate.xml" --summary-md "$out/gate.md" \
  --artifacts "$out/heat"
code=$?
echo "summary: $out/gate.md"
exit $code
