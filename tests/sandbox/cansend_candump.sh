#!/usr/bin/env bash
# Inside the sandbox: candump must see the frame that cansend sent on vcan0 (can-utils end to end).
set -euo pipefail
log=$(mktemp)
candump -L -n 1 vcan0 > "$log" &
dump=$!
sleep 0.3
cansend vcan0 123#DEADBEEF
if ! timeout 5 tail --pid=$dump -f /dev/null; then
  echo "candump saw nothing within 5 s" >&2
  exit 1
fi
line=$(cat "$log")
echo "candump: $line"
case "$line" in
  *"vcan0 123#DEADBEEF"*) echo "cansend -> candump on vcan0: ok" ;;
  *) echo "unexpected candump line: '$line'" >&2; exit 1 ;;
esac
