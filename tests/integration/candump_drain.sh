# Sourced by the vcan scripts that read a candump log.
# candump runs at normal priority, below the stream and the drives (SCHED_FIFO), so a starved guest lets it log
# seconds behind the bus: with two busy loops on the host, can_faults read its log before candump had written the
# injected frames to it. Start candump through `stdbuf -oL` (each frame reaches the file as it is logged), then,
# before reading the log, drain_candump LOG: sends a marker frame (ID 7FF, which no CANopen service uses) and
# waits, at most 60 s, until candump has logged it, so every earlier frame is in LOG.
drain_candump() {
  cansend vcan0 7FF#A5 || return 1
  local _
  for _ in $(seq 600); do
    grep -q " 7FF#A5" "$1" && return 0
    sleep 0.1
  done
  echo "candump did not log the marker within 60 s"
  return 1
}
