#!/usr/bin/env bash
# Every process that opens LCM refuses a udpm URL with ttl > 0 (exit 2, the URL and
# --allow-network named) before it opens the bus. Nothing is sent: the refusal comes first.
set -euo pipefail
bin=${CFID_BIN:?}
src=${CFID_SOURCE_DIR:?}
url="udpm://239.255.76.67:7719?ttl=1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/cfid" model build "$src/config/tasks/rect_corner_2d.yaml" -o "$tmp/m.cfm" --quiet
"$bin/cfid" identify --model "$tmp/m.cfm" --demo "$src/config/demos/rect_corner_2d.csv" \
  --plan "$tmp/p.yaml" --config "$src/config/estimator.yaml" > /dev/null
fail=0
check() {
  local name=$1; shift
  set +e
  "$@" > "$tmp/out" 2>&1
  local rc=$?
  set -e
  if [ $rc -ne 2 ] || ! grep -q -- "--allow-network" "$tmp/out" || ! grep -qF "$url" "$tmp/out"; then
    echo "FAIL $name: exit $rc"; cat "$tmp/out"; fail=1
  else
    echo "ok   $name: $(head -c 160 "$tmp/out" | head -1)"
  fi
}
check cfid-estimator "$bin/cfid-estimator" --model "$tmp/m.cfm" --config "$src/config/estimator.yaml" --lcm-url "$url"
check cfid-exporter "$bin/cfid-exporter" --model "$tmp/m.cfm" --out-dir "$tmp" --lcm-url "$url"
check cfid-ft-driver "$bin/cfid-ft-driver" --config "$src/config/ft_driver.yaml" --lcm-url "$url"
check cfid-monitor "$bin/cfid-monitor" --plan "$tmp/p.yaml" --model "$tmp/m.cfm" --lcm-url "$url"
printf 't,px,py,pz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n' > "$tmp/m.motion.csv"
check "cfid robot-state" "$bin/cfid" robot-state --motion "$tmp/m.motion.csv" --driver-config "$src/config/ft_driver.yaml" --lcm-url "$url"
LCM_DEFAULT_URL=$url check "cfid-exporter (LCM_DEFAULT_URL)" "$bin/cfid-exporter" --model "$tmp/m.cfm" --out-dir "$tmp"
exit $fail
