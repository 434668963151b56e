# Sourced by the ctest scripts that read ../shared/data, with `src` set to
# the source folder (sh's `.` takes no arguments): sets `data` to the meshes
# folder, or, when it is missing, prints "skipped" and exits 0 (a user's
# clone) or fails when CI=true (CI must have it).
#   src=SOURCE_DIR; . "$src/tests/shared_data.sh"
data="$src/../shared/data/meshes"
if [ ! -d "$data" ]; then
  if [ "${CI:-}" = true ]; then
    echo "FAIL: $data not found, and CI=true: ../shared/data must exist in CI"
    exit 1
  fi
  echo "skipped: ../shared/data not found"
  exit 0
fi
