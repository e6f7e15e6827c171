#!/usr/bin/env bash
# Installs what is missing (Debian packages, python test tools), then configures and builds
# cfid into build/ (binaries in build/bin/). Safe to run again: it only adds what is missing.
#   scripts/setup.sh            install + build
#   CFID_SKIP_INSTALL=1 ...     build only
#   CFID_FUZZ_TOOLS=1 ...       also clang and its runtimes, for the libFuzzer harnesses
#                               (tests/fuzz/; scripts/test.sh sets it)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libfcl-dev liboctomap-dev libceres-dev libqhull-dev
  libssl-dev catch2
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java libglib2.0-dev default-jdk-headless
  graphviz python3 python3-pip python3-venv
  xvfb x11-apps imagemagick
)
# The fuzz harnesses need clang's libFuzzer and sanitizer runtimes (libclang-rt-dev); only the
# test set-up asks for them, so the quick start does not wait for a second compiler.
FUZZ_PACKAGES=(clang libclang-rt-dev)
PYTHON_PACKAGES=(python-can pyserial matplotlib)

if [ "${CFID_SKIP_INSTALL:-0}" != 1 ]; then
  wanted=("${DEBIAN_PACKAGES[@]}")
  [ "${CFID_FUZZ_TOOLS:-0}" != 1 ] || wanted+=("${FUZZ_PACKAGES[@]}")
  missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing Debian packages: ${missing[*]}"
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  # Python test tools (python-can's slcan peer, matplotlib) in a venv of the project's own.
  if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
  fi
  if ! .venv/bin/python -c "import can, serial, matplotlib" 2>/dev/null; then
    echo "setup: installing python test tools: ${PYTHON_PACKAGES[*]}"
    .venv/bin/python -m pip install -q "${PYTHON_PACKAGES[@]}"
  fi
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$jobs"
echo "setup: built into build/bin/"
