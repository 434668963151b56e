#!/usr/bin/env bash
# Installs every Debian bookworm package splitgram needs to build and test.
# This is the one place the apt package list lives; README, .ci/run and docs call it.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache
  default-jre-headless antlr4 libantlr4-runtime-dev uuid-dev
  llvm-14-dev
  libeigen3-dev libcgal-dev libpcl-dev libnlopt-cxx-dev
  libtinygltf-dev nlohmann-json3-dev libtomlplusplus-dev libstb-dev libembree-dev
  libgtest-dev libbenchmark-dev libcli11-dev libfmt-dev libtbb-dev libassimp-dev
  python3
  clang-14 libclang-rt-14-dev lld
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
