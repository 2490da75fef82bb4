#!/usr/bin/env bash
# `arkin bench latency` (registered in tests/firmware_like/bench_latency.cmake): a few frames, the output's
# fields, and clear messages when stress-ng / cyclictest are missing.
#   bench_latency_cli_test.sh CASE ARKIN WORK_DIR
set -euo pipefail
case_name=$1 arkin=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
check_json() {  # check_json FILE CONDITION...
  /usr/bin/python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert set(d["conditions"]) == set(sys.argv[2:]), d["conditions"].keys()
for name, c in d["conditions"].items():
    assert c["frames"] == 30, (name, c["frames"])
    assert c["loop_exit"] == 0 and c["allocations_after_freeze"] == 0, c
    for stage in ("detect", "ik", "render", "frame", "can_cycle", "can_wakeup"):
        s = c["stages"][stage]
        assert s["count"] > 0 and 0 < s["p50_us"] <= s["p99_us"] <= s["max_us"], (name, stage, s)
    assert c["stages"]["frame"]["count"] == 30, c["stages"]["frame"]
    ct = c["cyclictest"]
    assert ct["loops"] == 100 and ct["interval_us"] == 4000, ct
    assert 0 < ct["p50_us"] <= ct["p99_us"] <= ct["max_us"], ct
    r = c["can_wakeup_ratio"]
    w = c["stages"]["can_wakeup"]
    assert abs(r["p99"] - w["p99_us"] / ct["p99_us"]) < 1e-2 * max(1.0, r["p99"]), (r, w, ct)
    assert abs(r["max"] - w["max_us"] / ct["max_us"]) < 1e-2 * max(1.0, r["max"]), (r, w, ct)
    # The hypervisor's share of the CPUs during the loop run, from /proc/stat (0 on bare metal; null: unknown).
    assert c["steal_percent"] is None or 0.0 <= c["steal_percent"] <= 100.0, c["steal_percent"]
print("bench JSON ok:", sorted(d["conditions"]))
PY
}

case $case_name in
  no-load)
    "$arkin" bench latency --frames 30 --no-load --cyclictest-loops 100 --json b.json --work-dir w > out.txt 2>&1 \
      || fail "exit $?: $(cat out.txt)"
    check_json b.json idle
    grep -q "^idle *frame " out.txt || fail "no frame row in the table: $(cat out.txt)"
    grep -q "^idle *cyclictest " out.txt || fail "no cyclictest row: $(cat out.txt)"
    grep -q "wakeup/ct p99" out.txt || fail "no ratio column: $(cat out.txt)"
    grep -q "steal %" out.txt || fail "no steal column: $(cat out.txt)"
    test -s w/idle_summary.json || fail "no summary"
    ;;
  load)
    # A short loaded run (~2 s of stress-ng): both conditions, and stress-ng is stopped afterwards.
    "$arkin" bench latency --frames 30 --cyclictest-loops 100 --json b.json --work-dir w > out.txt 2>&1 \
      || fail "exit $?: $(cat out.txt)"
    check_json b.json idle load
    grep -q "with stress-ng --cpu" out.txt || fail "$(cat out.txt)"
    ;;
  missing-tools)
    # No cyclictest: a clear message naming the package, exit 2, nothing run.
    if env PATH=/nonexistent "$arkin" bench latency --frames 5 --no-load > out.txt 2>&1; then
      fail "ran without cyclictest"
    fi
    grep -q "cyclictest not found in PATH (Debian package rt-tests)" out.txt || fail "$(cat out.txt)"
    # cyclictest there, stress-ng not: the message names stress-ng and --no-load.
    mkdir bin && ln -s "$(command -v cyclictest)" bin/cyclictest
    if env PATH="$PWD/bin" "$arkin" bench latency --frames 5 > out.txt 2>&1; then fail "ran without stress-ng"; fi
    grep -q "stress-ng not found in PATH (Debian package stress-ng); --no-load" out.txt || fail "$(cat out.txt)"
    test ! -e out/bench_latency || fail "the loop ran although a tool was missing"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "ok: $case_name"
