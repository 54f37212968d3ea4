#!/usr/bin/env bash
# Installs every Debian package Skywatch needs to build, test and run.
# Idempotent: when everything is present it only checks and returns (about 1 s).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format clang libfuzzer-14-dev
  libopencv-dev libopencv-contrib-dev libeigen3-dev libceres-dev libboost-dev
  nlohmann-json3-dev libsqlite3-dev libaravis-dev libusb-1.0-0-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libspdlog-dev
  libgeographiclib-dev protobuf-compiler libprotobuf-dev tshark
  mosquitto libmosquitto-dev openssl
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# tshark (the C2 tests' ASTERIX decoder) asks whether non-root users may capture: no.
echo "wireshark-common wireshark-common/install-setuid boolean false" | $SUDO debconf-set-selections
$SUDO apt-get update -o DPkg::Lock::Timeout=600 -qq
$SUDO apt-get install -y -qq --no-install-recommends -o DPkg::Lock::Timeout=600 "${missing[@]}"
echo "install-deps: done"
