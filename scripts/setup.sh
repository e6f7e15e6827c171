#!/usr/bin/env bash
# Installs what is missing (Debian packages, python tools), then configures and builds cfid
# into build/ (binaries in build/bin/). Safe to run again: it only adds what is missing.
#   scripts/setup.sh            everything: the programs, the tests, the benchmarks (scripts/test.sh)
#   scripts/setup.sh --main     only what the main job (scripts/run_chain.sh) needs: its
#                               packages and its four programs (scripts/demo.sh); the full set-up
#                               later reuses this build/
#   CFID_SKIP_INSTALL=1 ...     build only
#   CFID_FUZZ_TOOLS=1 ...       also clang and its runtimes, for the libFuzzer harnesses
#                               (tests/fuzz/; scripts/test.sh sets it)
# Each stage says what it does; apt-get and ninja show their progress.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scope=all
case "${1:-}" in
  --main) scope=main ;;
  "") ;;
  *) echo "setup: unknown option $1 (--main or nothing)" >&2; exit 2 ;;
esac

# What the main job needs: the compiler and the libraries, LCM's tools (lcm-gen, lcm-logger),
# graphviz for the graph picture and python for the belief plot.
MAIN_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libfcl-dev liboctomap-dev libceres-dev libqhull-dev
  libssl-dev catch2
  liblcm-dev liblcm-bin libglib2.0-dev
  graphviz python3 python3-pip python3-venv
)
# The rest of the tests: the types jar and lcm-spy (a JDK, LCM's and jchart2d's jars), an X
# server and screenshots for lcm-spy's test, the Python module (pybind11, numpy), PyYAML for the
# install test (it reads plans independently of cfid).
TEST_PACKAGES=(
  liblcm-java libjchart2d-java default-jdk-headless
  xvfb x11-apps imagemagick
  pybind11-dev python3-dev python3-numpy
  python3-yaml
)
# The fuzz harnesses need clang's libFuzzer and sanitizer runtimes (libclang-rt-dev); only the
# test set-up asks for them, so the quick start does not wait for a second compiler.
FUZZ_PACKAGES=(clang libclang-rt-dev)
MAIN_PYTHON=(matplotlib)
TEST_PYTHON=(python-can pyserial)

stages=4
say() { echo "setup [$1/$stages] $2"; }
tty=0; [ -t 1 ] && tty=1

# Reads apt-get's status lines (APT::Status-Fd: "dlstatus|pmstatus:ITEM:PERCENT:TEXT") and
# shows them: one line redrawn on a terminal, otherwise a line per 10 %.
apt_progress() {
  local kind item pct text shown last_dlstatus=-10 last_pmstatus=-10 last
  while IFS=: read -r kind item pct text; do
    case "$kind" in dlstatus) shown="downloading" ;; pmstatus) shown="installing" ;; *) continue ;; esac
    pct=${pct%%.*}
    if [ "$tty" = 1 ]; then
      printf '\r\033[K  apt-get: %s %3s%% %s' "$shown" "$pct" "${text:0:50}"
    else
      last=last_$kind
      if [ "$pct" -ge $((${!last} + 10)) ]; then
        echo "  apt-get: $shown $pct% ($text)"
        printf -v "$last" '%s' "$pct"
      fi
    fi
  done
  [ "$tty" = 0 ] || printf '\r\033[K'
}

if [ "${CFID_SKIP_INSTALL:-0}" != 1 ]; then
  wanted=("${MAIN_PACKAGES[@]}")
  [ "$scope" = main ] || wanted+=("${TEST_PACKAGES[@]}")
  [ "$scope" = main ] || [ "${CFID_FUZZ_TOOLS:-0}" != 1 ] || wanted+=("${FUZZ_PACKAGES[@]}")
  missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    say 1 "Debian packages: installing ${#missing[@]} missing (and what they depend on): ${missing[*]}"
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
    log=$(mktemp /tmp/cfid_setup_apt_XXXXXX.log)
    echo "  apt-get update"
    $SUDO apt-get update -qq
    # apt-get's status lines (on stdout, among its other lines, which apt_progress drops) show
    # its progress; its errors go to the log, shown if it fails. (Not a descriptor of its own:
    # sudo closes those.)
    if ! { DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends \
             -o APT::Status-Fd=1 "${missing[@]}" 2>"$log" | apt_progress; }; then
      tail -20 "$log" >&2
      echo "setup: apt-get install failed (its output: $log)" >&2
      exit 1
    fi
    rm -f "$log"
  else
    say 1 "Debian packages: all ${#wanted[@]} present"
  fi
  # Python tools (matplotlib for the belief plot; python-can's slcan peer and pyserial for the
  # tests) in a venv of the project's own.
  python=("${MAIN_PYTHON[@]}")
  [ "$scope" = main ] || python+=("${TEST_PYTHON[@]}")
  [ -x .venv/bin/python ] || python3 -m venv .venv
  check="import matplotlib"
  [ "$scope" = main ] || check="$check, can, serial"
  if ! .venv/bin/python -c "$check" 2>/dev/null; then
    say 2 "python tools into .venv/: ${python[*]} (pip)"
    .venv/bin/python -m pip install --disable-pip-version-check "${python[@]}"
  else
    say 2 "python tools in .venv/: present (${python[*]})"
  fi
else
  say 1 "Debian packages: not checked (CFID_SKIP_INSTALL=1)"
  say 2 "python tools: not checked (CFID_SKIP_INSTALL=1)"
fi

jobs=$(nproc 2>/dev/null || echo 2)
say 3 "configuring build/ (cmake, RelWithDebInfo)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
# ninja's status line: steps done / total, share, seconds so far.
export NINJA_STATUS="  [%f/%t %p %es] "
if [ "$scope" = main ]; then
  say 4 "building the main job's programs (cfid, cfid-ft-driver, cfid-estimator, cfid-exporter) with $jobs jobs"
  cmake --build build -j "$jobs" --target cfid_chain
else
  say 4 "building everything: programs, tests, benchmarks, with $jobs jobs"
  cmake --build build -j "$jobs"
fi
echo "setup: built into build/bin/"
