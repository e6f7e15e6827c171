#!/usr/bin/env bash
# Keeps cfid's LCM bus on this host: the multicast route of the LCM groups through the
# loopback interface, so that the udpm sockets join the group on `lo` and not on a LAN
# interface (where any host on the LAN could send FT_COMMAND, FT_WRENCH or CF_PATH to them).
#   scripts/lcm_loopback.sh            check: exit 0 when 239.255.76.67 routes through lo
#   scripts/lcm_loopback.sh --apply    add the route `224.0.0.0/4 dev lo` (needs root), then check
# docs/running.md, "A bus only this host can write to".
set -euo pipefail
group=${CFID_LCM_GROUP:-239.255.76.67}
if [ "${1:-}" = --apply ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO ip link set lo multicast on
  $SUDO ip route replace 224.0.0.0/4 dev lo
elif [ -n "${1:-}" ]; then
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 2
fi
route=$(ip route get "$group" 2>/dev/null | head -1 || true)
if printf '%s\n' "$route" | grep -qw "dev lo"; then
  echo "lcm_loopback: $group routes through lo: the udpm sockets join the group on loopback only"
  exit 0
fi
echo "lcm_loopback: $group routes as '${route:-no route}', not through lo: hosts on that network can send to cfid's bus." >&2
echo "lcm_loopback: run scripts/lcm_loopback.sh --apply (root) to route the LCM groups through lo." >&2
exit 1
