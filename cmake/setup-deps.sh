#!/usr/bin/env bash
# Installs pntfuse's build and test dependencies from Debian's packages.
# Idempotent: returns at once when everything is already present.
set -euo pipefail
# libfreetype-dev, fonts-dejavu-core: the figures' text (the font is assembled into the report
# library); zlib1g-dev: the tests' independent PNG decoder.
# help2man: the man page (optional for a build, installed so CI builds and installs it).
# python3-*, pybind11-dev: the pntfuse Python package, the python plugin and their tests (docs/python.md).
packages=(cmake g++ make libeigen3-dev libyaml-cpp-dev libboost-dev libspdlog-dev libgtest-dev
          libbenchmark-dev libfreetype-dev fonts-dejavu-core zlib1g-dev help2man
          python3-dev pybind11-dev python3-numpy python3-pytest python3-pandas python3-yaml)
# The browser of the report test (ReportBrowser, ≈100 MB) only for the tests: PNTFUSE_BROWSER=1.
if [ "${PNTFUSE_BROWSER:-0}" = 1 ]; then packages+=(chromium); fi
# Fuzzing (docs/fuzzing.md) only when asked: PNTFUSE_FUZZ=1.
if [ "${PNTFUSE_FUZZ:-0}" = 1 ]; then packages+=(clang libclang-rt-dev); fi
# Open MPI: Monte Carlo and studies over MPI ranks (PNTFUSE_WITH_MPI, docs/cluster.md).
packages+=(libopenmpi-dev openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
