#!/usr/bin/env bash
# Smoke test for scripts/with-vcan: vcan0 is usable and frames go cansend -> candump.
# Run it directly (it re-runs itself through scripts/with-vcan) or as
# `scripts/with-vcan tests/vcan/test_with_vcan.sh`. Last line: "N passed, M failed".
set -uo pipefail # no -e: a failing check is counted, not fatal

# LANDD_VCAN_MODE is exported by scripts/with-vcan; without it we are not inside yet.
if [[ -z ${LANDD_VCAN_MODE:-} ]]; then
  exec "$(dirname "${BASH_SOURCE[0]}")/../../scripts/with-vcan" "${BASH_SOURCE[0]}" "$@"
fi

pass=0 fail=0
check() { # check NAME CMD...: run CMD, count and print the outcome
  local name=$1; shift
  if "$@"; then echo "PASS $name"; pass=$((pass + 1)); else echo "FAIL $name"; fail=$((fail + 1)); fi
}

vcan0_up() {
  local d
  d=$(ip -details link show vcan0) || return 1
  [[ $d =~ [[:space:]]vcan[[:space:]] ]] && # a vcan link, not some other device
    (($(</sys/class/net/vcan0/flags) & 1))  # IFF_UP
}

frame_roundtrip() {
  local out pid i
  out=$(mktemp) || return 1
  timeout 60 candump -L -n 1 vcan0 >"$out" &
  pid=$!
  # candump needs a moment to bind (seconds under QEMU TCG), so resend until it has
  # received one frame and exited, instead of guessing a sleep.
  for ((i = 0; i < 100; i++)); do
    cansend vcan0 123#DEADBEEF || break
    sleep 0.3
    kill -0 "$pid" 2>/dev/null || break
  done
  wait "$pid"
  grep -q ' vcan0 123#DEADBEEF$' "$out" || { echo "candump got: $(<"$out")" >&2; rm -f "$out"; return 1; }
  rm -f "$out"
}

check "vcan0 exists and is up (mode $LANDD_VCAN_MODE)" vcan0_up
check "cansend frame received by candump" frame_roundtrip
echo "$pass passed, $fail failed"
((fail == 0))
