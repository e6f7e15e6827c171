#!/usr/bin/env bash
# lcm-spy shows every channel decoded: the chain's recorded log (every channel the processes
# publish) goes through what lcm-spy does per message (tests/tools/SpyDecode.java: Debian's
# lcm.spy.LCMTypeDatabase over the CLASSPATH tools/lcm-spy builds, fingerprint -> class ->
# decode). Every channel of the spec must be present and decode. With Xvfb installed, the
# launcher itself is started on a virtual display while the log plays, must stay up, and a
# screenshot is kept (build dir) for the README.
set -euo pipefail
src=${CFID_SOURCE_DIR:?}
bin=${CFID_BIN:?}
build=${CFID_BUILD_DIR:?}
out=$(mktemp -d /tmp/cfid_spy_XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$out"; }
trap cleanup EXIT
url="udpm://239.255.76.67:7691?ttl=0"
CFID_LCM_URL="$url" "$src/scripts/run_chain.sh" config/tasks/rect_corner_2d.yaml --out "$out/chain" --quiet > "$out/chain.txt"
log="$out/chain/run.lcmlog"
[ -s "$log" ] || { echo "FAIL: no log recorded"; exit 1; }

types_jar="$build/share/java/cfid_lcmtypes.jar"
cp="$types_jar:/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar"
javac -d "$out/classes" -cp "$cp" "$src/tests/tools/SpyDecode.java"
CLASSPATH="$out/classes:$cp" java SpyDecode "$log" | tee "$out/decoded.txt"
for ch in FT_RAW FT_WRENCH FT_STATUS CF_BELIEF CF_PATH CF_MODEL CF_STATUS; do
  grep -q "^$ch cfid\.[a-z_]*_t [0-9]" "$out/decoded.txt" || { echo "FAIL: $ch missing or not decoded"; exit 1; }
done
echo "ok: every channel decodes with lcm-spy's type database"

if command -v Xvfb >/dev/null 2>&1; then
  disp=":$((90 + RANDOM % 9))"
  Xvfb "$disp" -screen 0 1280x800x24 -nolisten tcp > "$out/xvfb.log" 2>&1 & pids+=($!)
  sleep 1
  DISPLAY=$disp CFID_TYPES_JAR="$types_jar" "$bin/lcm-spy" --lcm-url="$url" > "$out/spy.log" 2>&1 & spy=$!; pids+=($spy)
  sleep 4
  lcm-logplayer --lcm-url="$url" "$log" > /dev/null 2>&1 & pids+=($!)
  sleep 4
  kill -0 "$spy" 2>/dev/null || { echo "FAIL: lcm-spy exited:"; cat "$out/spy.log"; exit 1; }
  if command -v xwd >/dev/null 2>&1; then
    DISPLAY=$disp xwd -root -silent > "$out/screen.xwd" && \
      { convert "$out/screen.xwd" "$build/lcm_spy.png" 2>/dev/null && echo "screenshot: $build/lcm_spy.png" || true; }
  fi
  echo "ok: lcm-spy ran on a virtual display while the log played"
else
  # scripts/setup.sh installs Xvfb: in CI (CI set) its absence is a failure; elsewhere the
  # window check is skipped by name (77), not passed.
  if [ -n "${CI:-}" ]; then echo "FAIL: Xvfb not installed in CI (scripts/setup.sh installs it)"; exit 1; fi
  echo "SKIPPED: Xvfb not installed (scripts/setup.sh installs it): the window itself not started"
  exit 77
fi
