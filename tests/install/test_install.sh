#!/usr/bin/env bash
# `cmake --install` as a lab uses it: the build tree installed into a temporary prefix; the
# installed `cfid` makes a plan from the installed bundled task and demonstration; a downstream
# project (downstream/: a plan reader linking cfid::plan only) is built against the prefix
# with find_package and, a second time, with pkg-config; its output is compared with the plan
# file as PyYAML reads it. Nothing here reads the source tree's config/.
set -euo pipefail
BUILD=${CFID_BUILD_DIR:-build}
SRC=$(cd "${CFID_SOURCE_DIR:-.}" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# PyYAML: Debian's python3-yaml (the project's .venv, first on PATH in scripts/test.sh, has none).
yaml_python=""
for py in python3 /usr/bin/python3; do
  if "$py" -c 'import yaml' 2>/dev/null; then yaml_python=$py; break; fi
done
[ -n "$yaml_python" ] ||
  { echo "SKIPPED: install_test_tree needs python3 with PyYAML (apt-get install python3-yaml)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
P=$tmp/prefix
# The installed programs must find their data through their own location, not the repository.
unset CFID_SOURCE_DIR

# 1. Install.
cmake --install "$BUILD" --prefix "$P" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
config=$(cd "$P" && find . -path '*/cmake/cfid/cfid-config.cmake' | head -1)
[ -n "$config" ] || fail "no cmake/cfid/cfid-config.cmake installed"
libdir=${config#./}; libdir=${libdir%/cmake/cfid/cfid-config.cmake}   # lib, or lib/<multiarch>
for f in bin/cfid bin/cfid-estimator bin/cfid-ft-driver bin/cfid-exporter bin/cfid-monitor bin/cfid-lcm-spy \
         "$libdir/libcfid_plan.so" "$libdir/cmake/cfid/cfid-config.cmake" \
         "$libdir/cmake/cfid/cfid-config-version.cmake" "$libdir/pkgconfig/cfid-plan.pc" \
         include/cfid/plan/plan_file.h include/cfid/estimator/model/model.h \
         include/cfid/estimator/filter/filter.h include/cfid/cfid/wrench_t.hpp \
         share/java/cfid_lcmtypes.jar share/cfid/lcmtypes/cfid_wrench_t.lcm \
         share/cfid/config/estimator.yaml share/cfid/config/tasks/rect_corner_2d.yaml \
         share/cfid/config/demos/rect_corner_2d.csv share/cfid/tools/plot_identify.py \
         share/doc/cfid/README.md; do
  [ -e "$P/$f" ] || fail "not installed: $f"
done
echo "ok: installed $(cd "$P" && find . -type f | wc -l) files into the prefix"

# The installed programs link the installed libraries, not the build tree's.
runpath=$(readelf -d "$P/bin/cfid" | sed -n 's/.*(R[UN]*PATH).*\[\(.*\)\]/\1/p')
[ "$runpath" = "\$ORIGIN/../$libdir" ] || fail "bin/cfid's RUNPATH is '$runpath', not \$ORIGIN/../$libdir"
ldd "$P/bin/cfid" | grep 'libcfid_' | grep -v "$P/" && fail "bin/cfid resolves a cfid library outside the prefix"
soname=$(readelf -d "$P/$libdir/libcfid_plan.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[[ "$soname" =~ ^libcfid_plan\.so\.[0-9]+\.[0-9]+$ ]] || fail "libcfid_plan.so's SONAME is '$soname'"

# Every header the installed ones include by a repository path is installed too.
(cd "$P/include/cfid" && grep -rhoE '#include "[^"]+"' . | sed 's/#include "\(.*\)"/\1/' | sort -u) |
  while read -r inc; do [ -f "$P/include/cfid/$inc" ] || fail "an installed header includes \"$inc\", not installed"; done

# cfid-lcm-spy (the lcm-spy launcher) finds the types jar of its own prefix.
mkdir "$tmp/fakebin"
printf '#!/bin/sh\necho "CLASSPATH=$CLASSPATH"\n' > "$tmp/fakebin/java"; chmod +x "$tmp/fakebin/java"
if [ -f /usr/share/java/lcm.jar ] && [ -f /usr/share/java/jchart2d.jar ]; then
  PATH="$tmp/fakebin:$PATH" "$P/bin/cfid-lcm-spy" > "$tmp/spy.txt" || fail "installed cfid-lcm-spy: $(cat "$tmp/spy.txt")"
  jar=$(sed -n 's/^CLASSPATH=\([^:]*\):.*/\1/p' "$tmp/spy.txt")
  [ "$(readlink -f "$jar")" = "$(readlink -f "$P/share/java/cfid_lcmtypes.jar")" ] ||
    fail "installed cfid-lcm-spy does not use the prefix's types jar: $(cat "$tmp/spy.txt")"
  echo "ok: installed cfid-lcm-spy runs java with $P/share/java/cfid_lcmtypes.jar"
fi

# 2. The quick start from the installed files, in a folder outside the repository.
cd "$tmp"
D=$P/share/cfid/config
"$P/bin/cfid" model build "$D/tasks/rect_corner_2d.yaml" -o rect.cfm >model.log 2>&1 || { cat model.log; fail "installed cfid model build"; }
"$P/bin/cfid" identify --model rect.cfm --demo "$D/demos/rect_corner_2d.csv" --config "$D/estimator.yaml" \
  --plan plan.yaml >identify.log 2>&1 || { cat identify.log; fail "installed cfid identify"; }
echo "ok: the installed cfid made a plan from the installed task and demonstration"
if python3 -c 'import matplotlib' 2>/dev/null; then
  "$P/bin/cfid" identify --model rect.cfm --demo "$D/demos/rect_corner_2d.csv" --plan p2.yaml \
    --plot belief.png >plot.log 2>&1 || { cat plot.log; fail "installed cfid identify --plot"; }
  [ -s belief.png ] || fail "installed cfid identify --plot drew nothing"
  echo "ok: the installed cfid found its plot script in $P/share/cfid/tools"
fi

# What the plan file says, read by PyYAML: the reader's output must be exactly this.
"$yaml_python" - plan.yaml > expected.txt <<'PY'
import sys, yaml
p = yaml.safe_load(open(sys.argv[1]))
assert p["format"] == "cfid-plan/1", p["format"]
print(f"task {p['task']}\nmodel {p['model']}\nmethod {p['method']}\nsteps {len(p['steps'])}")
for i, s in enumerate(p["steps"]):
    print(f"step {i} {s['cf']} {float(s['t_start']):.6f} {float(s['t_end']):.6f} {float(s['confidence']):.6f}")
PY
[ "$(grep -c '^step ' expected.txt)" -ge 2 ] || fail "the plan has fewer than 2 steps: $(cat expected.txt)"
echo "check ok" >> expected.txt

# 3. The downstream project, with find_package(cfid).
cmake -S "$here/downstream" -B down -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$P" \
  >down-configure.log 2>&1 || { cat down-configure.log; fail "downstream configure"; }
cmake --build down >down-build.log 2>&1 || { cat down-build.log; fail "downstream build"; }
down/plan_steps plan.yaml rect.cfm > got-cmake.txt || fail "plan_steps (find_package) exited $?"
diff expected.txt got-cmake.txt || fail "plan_steps (find_package) prints another plan than the file"
echo "ok: downstream plan_steps (find_package(cfid), cfid::plan) prints the plan's $(grep -c '^step ' expected.txt) steps as PyYAML reads them"
# cfid::plan brings in no library the plan reader does not need.
needed=$(readelf -d down/plan_steps | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
for heavy in libfcl libceres liboctomap libqhull libcrypto liblcm; do
  case " $needed" in *" $heavy"*) fail "plan_steps links $heavy directly (NEEDED: $needed)";; esac
done
echo "ok: plan_steps needs $needed"
down/wire_roundtrip || fail "downstream wire_roundtrip (cfid::lcmtypes, cfid::wire_check)"

# A plan that names a CF the model does not have is refused by the same reader.
sed '0,/^  - cf: /s/^  - cf: .*/  - cf: "B.v9\/A.e9"/' plan.yaml > bad.yaml
if down/plan_steps bad.yaml rect.cfm > bad.txt; then fail "plan_steps accepted a plan with an unknown CF"; fi
grep -q '^problem .*B.v9/A.e9' bad.txt || fail "plan_steps did not name the unknown CF: $(cat bad.txt)"

# The plan-following example (examples/follow_plan), on its own against the prefix: it
# reaches every step of the plan through the installed demonstration's wrenches.
cmake -S "$SRC/examples/follow_plan" -B follow -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$P" \
  >follow-configure.log 2>&1 || { cat follow-configure.log; fail "examples/follow_plan configure"; }
cmake --build follow >follow-build.log 2>&1 || { cat follow-build.log; fail "examples/follow_plan build"; }
follow/follow_plan plan.yaml rect.cfm "$D/demos/rect_corner_2d.csv" > follow.txt || fail "follow_plan exited $?"
[ "$(grep -c '^t=' follow.txt)" = "$(grep -c '^step ' expected.txt)" ] ||
  fail "follow_plan (installed cfid::plan) reached $(grep -c '^t=' follow.txt) steps of $(grep -c '^step ' expected.txt): $(cat follow.txt)"
echo "ok: examples/follow_plan built against the prefix reaches every step"

# 4. The same reader compiled with pkg-config.
export PKG_CONFIG_PATH="$P/$libdir/pkgconfig"
# shellcheck disable=SC2046
c++ -std=c++17 -O1 -o plan_steps_pc "$here/downstream/plan_steps.cc" $(pkg-config --cflags --libs cfid-plan) \
  2>pc-build.log || { cat pc-build.log; fail "pkg-config compile (cfid-plan)"; }
LD_LIBRARY_PATH="$P/$libdir" ./plan_steps_pc plan.yaml rect.cfm > got-pc.txt || fail "plan_steps (pkg-config) exited $?"
diff expected.txt got-pc.txt || fail "plan_steps (pkg-config) prints another plan than the file"
echo "ok: plan_steps built with pkg-config cfid-plan ($(pkg-config --libs cfid-plan)) prints the same"
echo "--- plan_steps output:"
cat got-cmake.txt
