#!/usr/bin/env bash
# Installs the Debian 12 packages gputrajopt builds against, skipping those already present.
# The CUDA toolkit is expected at /usr/local/cuda (optional: without it the CPU parts build).
set -euo pipefail
packages=(cmake make g++ pkg-config libeigen3-dev libgtest-dev libompl-dev
          libboost-program-options-dev nlohmann-json3-dev coinor-libipopt-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
