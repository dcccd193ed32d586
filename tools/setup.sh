#!/usr/bin/env bash
# Installs the Debian 12 packages beckon needs, only those that are missing. Run as root.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  cyclonedds-dev cyclonedds-tools libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev jq
  libespeak-ng-dev espeak-ng
  pocketsphinx pocketsphinx-en-us libpocketsphinx-dev libsphinxbase-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libsndfile1-dev libsoxr-dev libasound2-dev libopenni2-dev libnanoflann-dev
  libpcl-dev libboost-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "setup: all packages present"
