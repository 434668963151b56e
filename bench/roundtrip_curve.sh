#!/usr/bin/env bash
# Compression against fidelity for the real models: `splitgram roundtrip`
# over a few settings of the labelling tolerance geo (and box, which bounds
# how different the members of one label may be), printing stored triangles
# and bytes against Chamfer and Hausdorff distances (% of the diagonal).
#   bench/roundtrip_curve.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build}/splitgram"
data="$root/../shared/data/meshes"
if [ ! -d "$data" ]; then
  echo "skipped: ../shared/data not found"
  exit 0
fi
printf '%-20s %6s %6s %10s %10s %10s %12s %12s %8s\n' model geo box triangles "stored" "bytes" "chamfer %" "hausdorff %" fscore
for model in fzk_haus.glb easy3d_house.obj easy3d_building.off; do
  for setting in "0.02 0.02" "0.05 0.05" "0.08 0.05" "0.15 0.1" "0.3 0.2" "0.5 0.5"; do
    set -- $setting
    json=$("$bin" roundtrip "$data/$model" --param geo="$1" --param box="$2" --samples 100000 --json 2>/dev/null)
    /usr/bin/env python3 - "$model" "$1" "$2" "$json" <<'PY'
import json, sys
model, geo, box, text = sys.argv[1:5]
j = json.loads(text)
c, m = j["compression"], j["metrics"]
print(f'{model:<20} {geo:>6} {box:>6} {c["input_triangles"]:>10} {c["triangles_ratio"]:>10.3f} {c["bytes_ratio"]:>10.3f} '
      f'{100*m["relative"]["chamfer"]:>12.4f} {100*m["relative"]["hausdorff"]:>12.4f} {m["fscore"]:>8.4f}')
PY
  done
done
