#!/usr/bin/env bash
# Installs every Debian 12 package that slict's build, tests and tools need. Idempotent: packages
# already present are skipped. Runs as root or through sudo; says clearly when it can do neither.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache git
  libeigen3-dev libceres-dev libsuitesparse-dev libcgal-dev
  libopenvdb-dev libopenvdb-tools python3-openvdb libboost-iostreams-dev
  cyclonedds-dev cyclonedds-tools
  libyaml-cpp-dev libspdlog-dev libfmt-dev libtbb-dev libnanoflann-dev robin-map-dev libcli11-dev nlohmann-json3-dev
  liblz4-dev libbz2-dev libzstd-dev libsqlite3-dev sqlite3 libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  python3 python3-rosbag python3-sensor-msgs python3-numpy iproute2 poppler-utils librsvg2-bin
  openssl
  nodejs npm
  # tests/interop: Fast DDS as an independent DDS, and a packet capture showing it stays on loopback
  libfastrtps-dev libfastcdr-dev fastddsgen tcpdump
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# nodejs from another origin may provide npm itself
if command -v npm >/dev/null 2>&1; then
  missing=("${missing[@]/npm}")
fi
read -r -a missing <<<"${missing[*]}"

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} Debian packages are installed"
  exit 0
fi

echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  SUDO=(sudo -n)
else
  echo "setup: error: need root or password-less sudo to install: ${missing[*]}" >&2
  echo "setup: run as root:  apt-get install -y ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq || { echo "setup: error: apt-get update failed" >&2; exit 1; }
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" \
  || { echo "setup: error: apt-get install failed for: ${missing[*]}" >&2; exit 1; }
echo "setup: done"
