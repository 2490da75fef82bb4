#!/usr/bin/env python3
"""Compares two lockstep runs of `arkin demo/run --lockstep` (e.g. x86-64 and aarch64, or host and firmware builds).

Each run is a folder holding hashes.txt (the hash: sink), summary.json and frames.jsonl. What must be equal: every
frame's hash, every frame line without its measured times (the IK residual within 1e-12 m), and the summary without its measured times (stages,
deadline misses, elapsed time, the realtime setup the OS granted, the scene path). Prints the first difference.
--any-interface: the runs may name different CAN interfaces (loopback's in-process arm against `arkin-arm --lockstep`
on vcan0); everything the bus carried must still be equal.
Exit 0 when equal, 1 when not, 2 on missing files.
"""
import json
import sys
from pathlib import Path

TIMING_SUMMARY = {"stages", "deadline_misses"}
TIMING_CONFIG = {"elapsed_s", "frame_thread", "scene", "pace"}
TIMING_FRAME = {"stages_us", "deadline_missed", "capture_ns"}
# The IK's residual is a norm at rounding level (1e-17 m): x86-64's SSE2 Eigen and the board's scalar Eigen sum it
# in another order. Compared to this tolerance, the rest of the line exactly.
RESIDUAL_TOLERANCE_M = 1e-12


def load(folder, any_interface):
    f = Path(folder)
    hashes = (f / "hashes.txt").read_text().splitlines()
    summary = json.loads((f / "summary.json").read_text())
    frames = [json.loads(line) for line in (f / "frames.jsonl").read_text().splitlines() if line.strip()]
    for k in TIMING_SUMMARY:
        summary.pop(k, None)
    for k in TIMING_CONFIG:
        summary.get("config", {}).pop(k, None)
    if any_interface:
        summary.get("can", {}).pop("interface", None)
    for fr in frames:
        for k in TIMING_FRAME:
            fr.pop(k, None)
        residual = fr.pop("ik_position_error_m", 0.0)
        fr["ik_residual_ok"] = abs(residual) <= RESIDUAL_TOLERANCE_M
    return hashes, summary, frames


def main():
    args = [a for a in sys.argv[1:] if a != "--any-interface"]
    any_interface = len(args) != len(sys.argv) - 1
    if len(args) != 2:
        print("usage: compare_runs.py [--any-interface] RUN_A RUN_B", file=sys.stderr)
        return 2
    try:
        a, b = load(args[0], any_interface), load(args[1], any_interface)
    except (OSError, ValueError) as e:
        print(f"compare_runs: {e}", file=sys.stderr)
        return 2
    for name, x, y in (("frame hashes", a[0], b[0]), ("frame lines", a[2], b[2])):
        if len(x) != len(y):
            print(f"{name}: {len(x)} vs {len(y)}")
            return 1
        for i, (p, q) in enumerate(zip(x, y)):
            if p != q:
                print(f"{name}: first difference at frame {i + 1}:\n  {p}\n  {q}")
                return 1
    if a[1] != b[1]:
        for k in sorted(set(a[1]) | set(b[1])):
            if a[1].get(k) != b[1].get(k):
                print(f"summary: '{k}' differs:\n  {a[1].get(k)}\n  {b[1].get(k)}")
        return 1
    if not a[0]:
        print("no frames")
        return 1
    print(f"equal: {len(a[0])} frame hashes, {len(a[2])} frame lines, the summary's deterministic fields")
    return 0


if __name__ == "__main__":
    sys.exit(main())
