#!/usr/bin/env bash
# The .deb as a lab installs it: `cpack -G DEB` in the build tree, the package unpacked into a
# fresh root with dpkg-deb -x (no root rights, no dpkg database touched), the installed
# `cfid --help` and the quick start run from the unpacked files only; the package's Depends
# (dpkg-deb -I) must name the package of every shared library its programs and libraries
# link directly (found here with readelf and dpkg -S, independently of dpkg-shlibdeps).
#   test_deb.sh VERSION      (project()'s version, which the package must carry)
set -euo pipefail
version=${1:?usage: test_deb.sh VERSION}
BUILD=${CFID_BUILD_DIR:-build}
BUILD=$(cd "$BUILD" && pwd)
for tool in cpack dpkg-deb dpkg-shlibdeps dpkg readelf; do
  command -v "$tool" >/dev/null ||
    { echo "SKIPPED: install_test_deb needs $tool (apt-get install dpkg-dev binutils cmake)"; exit 77; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
unset CFID_SOURCE_DIR

# 1. The package.
(cd "$BUILD" && cpack -G DEB -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$tmp"/pkg/cfid_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || { cat "$tmp/cpack.log"; fail "cpack made no cfid_*.deb"; }
echo "ok: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"
dpkg-deb -I "$deb" > "$tmp/info.txt"
field() { sed -n "s/^ $1: //p" "$tmp/info.txt"; }
[ "$(field Package)" = cfid ] || fail "Package is '$(field Package)'"
[ "$(field Version)" = "$version" ] || fail "Version is '$(field Version)', project() says '$version'"
[ -n "$(field Maintainer)" ] || fail "no Maintainer"
depends=$(field Depends)
[ -n "$depends" ] || fail "no Depends"
echo "ok: Package cfid, Version $version, Maintainer $(field Maintainer)"
echo "    Depends: $depends"

# No file of the package is a file of another Debian package installed here (liblcm-bin owns
# /usr/bin/lcm-spy, say): apt would refuse to install it beside that package.
files=$(dpkg-deb -c "$deb" | awk '$1 !~ /^d/ { sub(/^\./, "", $6); print $6 }')
owners=$(dpkg -S $files 2>/dev/null | grep -v '^cfid:' || true)
[ -z "$owners" ] || fail "the package has files of other packages: $owners"
echo "ok: none of its $(echo "$files" | wc -l) files belongs to another installed package"

# 2. Unpacked into a fresh root.
root=$tmp/root
dpkg-deb -x "$deb" "$root"
U=$root/usr
"$U/bin/cfid" --help > "$tmp/help.txt" 2>&1 || { cat "$tmp/help.txt"; fail "the unpacked cfid --help"; }
grep -q 'identify' "$tmp/help.txt" || fail "cfid --help names no identify: $(cat "$tmp/help.txt")"
for p in cfid-estimator cfid-ft-driver cfid-exporter cfid-monitor; do
  "$U/bin/$p" --help >/dev/null 2>&1 || fail "the unpacked $p --help"
done
ldd "$U/bin/cfid" | grep 'libcfid_' | grep -v "$root/" && fail "the unpacked cfid resolves a cfid library outside the unpacked root"

# Depends: every directly linked library outside the package comes from a package it names.
names=" $(echo "$depends" | sed 's/([^)]*)//g; s/|/,/g' | tr ',' '\n' | sed 's/^ *//; s/ *$//' | tr '\n' ' ')"
for elf in "$U"/bin/cfid* "$U"/lib/*/libcfid_*.so.*.* "$U"/lib/libcfid_*.so.*.*; do
  [ -f "$elf" ] || continue
  for lib in $(readelf -d "$elf" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | grep -v '^libcfid_'); do
    path=$(ldd "$elf" | awk -v l="$lib" '$1 == l { print $3 }')
    [ -n "$path" ] && [ "$path" != "not" ] || fail "$(basename "$elf"): $lib not found on this machine"
    real=$(readlink -f "$path")
    pkg=""
    for cand in "$path" "$real" "${path#/usr}" "${real#/usr}" "/usr$path" "/usr$real"; do
      pkg=$(dpkg -S "$cand" 2>/dev/null | head -1 | cut -d: -f1) && [ -n "$pkg" ] && break
    done
    [ -n "$pkg" ] || fail "$(basename "$elf"): no package owns $path"
    case "$names" in *" $pkg "*) ;; *) fail "$(basename "$elf") links $lib (package $pkg), which Depends does not name: $depends";; esac
  done
done
echo "ok: Depends names the package of every library the programs and libraries link"

# 3. The quick start from the unpacked files, in a folder of its own.
cd "$tmp"
D=$U/share/cfid/config
seq="B.v0/A.e2;B.e0/A.e2;B.v1/A.e2"
"$U/bin/cfid" model build "$D/tasks/rect_corner_2d.yaml" -o rect.cfm >model.log 2>&1 || { cat model.log; fail "cfid model build"; }
"$U/bin/cfid" simulate --model rect.cfm --sequence "$seq" --out demo.csv --seed 1 >sim.log 2>&1 || { cat sim.log; fail "cfid simulate"; }
"$U/bin/cfid" identify --model rect.cfm --demo demo.csv --config "$D/estimator.yaml" --plan plan.yaml \
  >identify.log 2>&1 || { cat identify.log; fail "cfid identify"; }
"$U/bin/cfid" plan check plan.yaml --model rect.cfm >check.log 2>&1 || { cat check.log; fail "cfid plan check"; }
identified=$(sed -n 's/^  - cf: "\(.*\)"$/\1/p' plan.yaml | paste -sd';')
[ "$identified" = "$seq" ] || fail "identified '$identified', simulated '$seq'"
echo "ok: quick start from the unpacked package: simulated $seq, identified $identified"

# The unpacked tree's pkg-config file points into the unpacked tree.
pcdir=$(dirname "$(find "$U" -name cfid-plan.pc | head -1)")
cflags=$(PKG_CONFIG_PATH=$pcdir pkg-config --cflags-only-I cfid-plan 2>/dev/null || true)
incdir=$(echo "$cflags" | sed -n 's/^-I\([^ ]*\).*/\1/p')
[ "$(readlink -f "$incdir")" = "$(readlink -f "$U/include/cfid")" ] || fail "cfid-plan.pc gives '$cflags', not $U/include/cfid"
echo "ok: the unpacked cfid-plan.pc gives $cflags"
