#!/usr/bin/env python3
"""Checks an `arkin run` / `arkin demo` telemetry summary (and optionally its per-frame JSON lines).

usage: check_loop_summary.py SUMMARY.json [--frames N] [--min-frames N] [--jsonl FILE] [--script-cases]
Exits 1 with one line per failed expectation.
"""
import argparse
import json
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("summary")
    ap.add_argument("--frames", type=int, help="exact frame count")
    ap.add_argument("--min-frames", type=int, default=1)
    ap.add_argument("--jsonl")
    ap.add_argument("--script-cases", action="store_true",
                    help="the demo script's cases all happened: out of reach, near singular, sensor held, jumps")
    ap.add_argument("--can", action="store_true", help="CAN streamed and quick-stopped at the end")
    a = ap.parse_args()
    s = json.load(open(a.summary))
    failures = []

    def expect(cond, what):
        if not cond:
            failures.append(what)

    expect(s["allocations_after_freeze"] == 0, f"allocations after freeze: {s['allocations_after_freeze']}")
    if a.frames is not None:
        expect(s["frames"] == a.frames, f"frames: {s['frames']} != {a.frames}")
    expect(s["frames"] >= a.min_frames, f"frames: {s['frames']} < {a.min_frames}")
    for name in ("detect", "pose", "ik", "fk", "render", "overlay", "frame"):
        expect(name in s["stages"], f"stage {name} missing")
    frame = s["stages"]["frame"]
    expect(frame["count"] == s["frames"], f"frame stage count {frame['count']} != frames {s['frames']}")
    expect(0 < frame["p50_us"] <= frame["p99_us"] <= frame["p999_us"] <= frame["max_us"],
           f"frame percentiles out of order: {frame}")
    if a.script_cases:
        ik, det = s["ik"], s["detection"]
        expect(ik["ok"] > 0.6 * ik["solves"], f"IK ok {ik['ok']} of {ik['solves']}")
        expect(ik["out_of_reach"] > 0, "no out-of-reach target")
        expect(ik["near_singular"] > 0, "no near-singular target")
        expect(det["sensor_held_frames"] > 0, "the sensor was never held")
        expect(det["jumps_rejected"] > 0, "no jump rejected")
        expect(det["frames_with_base"] > 0.9 * s["frames"], f"base seen in {det['frames_with_base']} frames")
    if a.can:
        c = s["can"]
        expect(c["cycles"] > 0, "no CAN cycles")
        expect(c["tpdo_lost"] == 0, f"TPDOs lost: {c['tpdo_lost']}")
        expect(c["safe_stop"] == "stop requested", f"CAN ended in safe stop '{c['safe_stop']}'")
        expect(c["malformed"] == 0, f"malformed frames: {c['malformed']}")
        expect(c["safe_end_ok"] == 1, "the drives were not all confirmed disabled at the end")
    if a.jsonl:
        lines = [json.loads(l) for l in open(a.jsonl)]
        expect(len(lines) == s["frames"], f"{len(lines)} JSON lines for {s['frames']} frames")
        seq = [l["frame"] for l in lines]
        expect(seq == sorted(seq), "frame lines out of order")
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print(f"ok: {s['frames']} frames, frame p99.9 {frame['p999_us']} us, allocations 0")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
