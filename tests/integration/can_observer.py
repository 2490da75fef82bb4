#!/usr/bin/python3
"""Independent observer of the CAN traffic between `arkin can-stream` and `arkin-arm` (python-can).

  can_observer.py capture IFACE OUT.log        live capture with python-can until SIGTERM, candump -L lines
  can_observer.py check-e2e CANDUMP.log LIVE.log ARM.log TRAJ.csv REPORT.json
  can_observer.py check-soak CANDUMP.log REPORT.json CYCLES NODES
  can_observer.py check-limit CANDUMP.log MAX_COUNTS
  can_observer.py report REPORT.json KEY OP VALUE ...  (OP: == <= >= <)
  can_observer.py inject IFACE READY DONE ID#DATA ... [error-frame]
                                               once READY is written (the bus is open), waits for the first
                                               SYNC, then sends the frames at once and writes DONE

Everything here decodes the frames itself (CiA 301/402 layouts), so it does not share code with arkin.
"""
import json
import math
import signal
import sys
import time

import can

NODES = range(1, 7)
COUNTS_PER_RAD = 100000.0
SIGN = {1: 1, 2: -1, 3: 1, 4: 1, 5: 1, 6: 1}
OFFSET = {3: 5000}
# Where arkin-arm's default joints stand at power-on (j * 1000 counts), in rad.
START = {1: 0.0, 2: -0.01, 3: -0.03, 4: 0.03, 5: 0.04, 6: 0.05}


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def rad_of(node, counts):
    return SIGN[node] * (counts - OFFSET.get(node, 0)) / COUNTS_PER_RAD


def read_log(path):
    """Frames from a candump -L log, read with python-can's own reader."""
    return [m for m in can.CanutilsLogReader(path) if not m.is_error_frame]


def i32(b):
    return int.from_bytes(bytes(b), "little", signed=True)


def capture(iface, out):
    bus = can.interface.Bus(channel=iface, interface="socketcan")
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    frames = []
    while not stop:
        m = bus.recv(timeout=0.1)
        if m is not None:
            frames.append(m)
    with can.CanutilsLogWriter(out, channel=iface) as w:
        for m in frames:
            w.on_message_received(m)
    bus.shutdown()


def check_sync(frames, expect=None):
    syncs = [m for m in frames if m.arbitration_id == 0x080]
    if not syncs:
        fail("no SYNC seen")
    prev = None
    for m in syncs:
        if len(m.data) != 1:
            fail("SYNC without counter byte")
        c = m.data[0]
        if prev is not None:
            want = 1 if prev >= 240 else prev + 1
            if c != want:
                fail("SYNC counter jumped from %d to %d" % (prev, c))
        prev = c
    if expect is not None and len(syncs) != expect:
        fail("expected %d SYNC, saw %d" % (expect, len(syncs)))
    return len(syncs)


def check_tpdo_per_sync(frames, nodes):
    """Every SYNC is answered by one 6-byte TPDO per node, in order: a node never has more TPDOs than SYNCs
    seen so far (out of order / duplicated) and, at the end, at most one fewer (the last may be cut off).
    Returns (missing, late): late = answers that came after the following SYNC (a stalled guest)."""
    syncs = 0
    count = {n: 0 for n in nodes}
    late = 0
    for m in frames:
        if m.arbitration_id == 0x080:
            syncs += 1
        elif m.arbitration_id - 0x180 in count:
            n = m.arbitration_id - 0x180
            if len(m.data) != 6:
                fail("TPDO of node %d with %d bytes" % (n, len(m.data)))
            count[n] += 1
            if count[n] > syncs:
                fail("node %d: TPDO %d before SYNC %d (out of order or duplicated)" % (n, count[n], count[n]))
            if count[n] < syncs:
                late += 1
    missing = sum(max(0, syncs - c - 1) for c in count.values())
    return missing, late


def check_e2e(candump, live, armlog, traj, report):
    frames = read_log(candump)
    live_frames = read_log(live)
    arm_frames = read_log(armlog)
    r = json.load(open(report))
    # NMT, addressed to the arm's nodes only (other devices may share the bus): reset communication of each node
    # first, start each later, and at the end each enters pre-operational (the safe end).
    nmt = [bytes(m.data) for m in frames if m.arbitration_id == 0x000]
    first = nmt[:len(NODES)]
    if sorted(first) != sorted(bytes([0x82, n]) for n in NODES):
        fail("the first NMT commands are not reset communication of each node: %r" % first)
    for command, name in ((0x01, "start"), (0x80, "enter pre-operational")):
        missing = [n for n in NODES if bytes([command, n]) not in nmt]
        if missing:
            fail("no NMT %s for node(s) %r" % (name, missing))
    last_start = max(i for i, d in enumerate(nmt) if d[0] == 0x01)
    if any(d[0] == 0x80 for d in nmt[:last_start]):
        fail("NMT pre-operational before the last start: %r" % nmt)
    # SDO configuration per node: the PDO mapping and CSP mode, each confirmed by the drive.
    for n in NODES:
        writes = {}
        for m in frames:
            if m.arbitration_id == 0x600 + n and (m.data[0] & 0xE0) == 0x20:
                writes[(m.data[1] | m.data[2] << 8, m.data[3])] = int.from_bytes(bytes(m.data[4:8]), "little")
        need = {(0x1600, 1): 0x60400010, (0x1600, 2): 0x607A0020, (0x1A00, 1): 0x60410010,
                (0x1A00, 2): 0x60640020, (0x1600, 0): 2, (0x1A00, 0): 2, (0x6060, 0): 8,
                (0x1400, 1): 0x200 + n, (0x1800, 1): 0x180 + n, (0x1400, 2): 1, (0x1800, 2): 1}
        for k, v in need.items():
            if writes.get(k) != v:
                fail("node %d: SDO write 0x%04X:%02X expected 0x%X, saw %r" % (n, k[0], k[1], v, writes.get(k)))
        aborts = [m for m in frames if m.arbitration_id == 0x580 + n and m.data[0] == 0x80]
        if aborts:
            fail("node %d answered an SDO with abort 0x%08X" % (n, int.from_bytes(bytes(aborts[0].data[4:8]), "little")))
        cws = [m.data[4] | m.data[5] << 8 for m in frames
               if m.arbitration_id == 0x600 + n and m.data[0] == 0x2B and m.data[1] == 0x40 and m.data[2] == 0x60]
        # Enabled (6, 7, 15), then disabled again at the safe end (6: shutdown).
        if cws[-4:] != [0x06, 0x07, 0x0F, 0x06]:
            fail("node %d: CiA 402 controlwords %r, expected ... 6, 7, 15, then 6 at the end" % (n, cws))
    syncs = check_sync(frames)
    check_sync(live_frames)
    missing, late = check_tpdo_per_sync(frames, NODES)
    if missing:
        fail("TPDOs: %d missing across %d SYNC" % (missing, syncs))
    # RPDO contents: controlword 0x0F and a target inside the trajectory's range; the last target is its end.
    rows = [l.strip().split(",") for l in open(traj) if l.strip()]
    header, data = rows[0], [[float(x) for x in row] for row in rows[1:]]
    for n in NODES:
        col = header.index("q%d" % n)
        # The gate's lead-in moves monotonically from the start position to the first row.
        lo = min(min(row[col] for row in data), START[n]) - 1e-5
        hi = max(max(row[col] for row in data), START[n]) + 1e-5
        rpdos = [m for m in frames if m.arbitration_id == 0x200 + n]
        if len(rpdos) != syncs:
            fail("node %d: %d RPDOs for %d SYNC" % (n, len(rpdos), syncs))
        for m in rpdos:
            if len(m.data) != 6 or (m.data[0] | m.data[1] << 8) != 0x0F:
                fail("node %d: RPDO %s is not controlword 0x0F + target" % (n, bytes(m.data).hex()))
            q = rad_of(n, i32(m.data[2:6]))
            if not lo <= q <= hi:
                fail("node %d: RPDO target %.5f rad outside the trajectory's range [%.5f, %.5f]" % (n, q, lo, hi))
        # The last target as the drive received it (the arm's log is closed cleanly; candump may lose its tail).
        last = rad_of(n, i32([m for m in arm_frames if m.arbitration_id == 0x200 + n][-1].data[2:6]))
        if abs(last - data[-1][col]) > 2e-5:
            fail("node %d: last RPDO target %.6f, trajectory ends at %.6f" % (n, last, data[-1][col]))
        # The arm's own log agrees on the TPDOs it sent; the last position is near the target.
        tpdos = [m for m in arm_frames if m.arbitration_id == 0x180 + n]
        if len(tpdos) < syncs - 2:
            fail("node %d: arm log has %d TPDOs for %d SYNC" % (n, len(tpdos), syncs))
        final = rad_of(n, i32(tpdos[-1].data[2:6]))
        if abs(final - data[-1][col]) > 1e-3:
            fail("node %d: final position %.5f, trajectory ends at %.5f" % (n, final, data[-1][col]))
        if abs(r["final_positions"][n - 1] - final) > 1e-3:
            fail("node %d: can-stream reports %.5f, the arm sent %.5f" % (n, r["final_positions"][n - 1], final))
    if r["tpdo_lost"] != 0 or r["enobufs"] != 0 or r["safe_stop"] != "none":
        fail("report: %r" % r)
    if not r["final_tracking_error_rad"] < 1e-3:
        fail("final tracking error %g" % r["final_tracking_error_rad"])
    print("e2e ok: %d SYNC, %d frames in candump, %d live, %d in the arm log, %d TPDOs late" %
          (syncs, len(frames), len(live_frames), len(arm_frames), late))


def check_soak(candump, report, cycles, nodes):
    frames = read_log(candump)
    r = json.load(open(report))
    syncs = check_sync(frames, expect=cycles)
    missing, late = check_tpdo_per_sync(frames, range(1, nodes + 1))
    if missing:
        fail("soak: %d TPDOs missing" % missing)
    for k in ("tpdo_lost", "enobufs", "eagain", "send_failures", "malformed", "unexpected"):
        if r[k] != 0:
            fail("soak: report %s = %r" % (k, r[k]))
    if r["cycles"] != cycles or r["safe_stop"] != "none":
        fail("soak: report %r" % r)
    print("soak ok: %d SYNC x %d nodes, 0 lost, %d TPDOs late (after the next SYNC), period min/mean/max "
          "%.3f/%.3f/%.3f ms" % (syncs, nodes, late, r["period_min_ns"] / 1e6, r["period_mean_ns"] / 1e6,
                                 r["period_max_ns"] / 1e6))


def check_limit(candump, max_counts):
    frames = read_log(candump)
    rpdos = [m for m in frames if 0x201 <= m.arbitration_id <= 0x27F]
    if not rpdos:
        fail("no RPDO seen")
    worst = max(abs(i32(m.data[2:6])) for m in rpdos)
    if worst > max_counts:
        fail("an RPDO carried %d counts, beyond the limit %d" % (worst, max_counts))
    emcy = [m for m in frames if 0x081 <= m.arbitration_id <= 0x0FF and (m.data[0] | m.data[1] << 8) == 0x8612]
    if emcy:
        fail("a drive refused a target (EMCY 0x8612)")
    print("limit ok: %d RPDOs, largest |target| %d counts <= %d" % (len(rpdos), worst, max_counts))


def check_report(path, conditions):
    r = json.load(open(path))
    ops = {"==": lambda a, b: a == b, "<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b, "<": lambda a, b: a < b,
           ">": lambda a, b: a > b}
    for key, op, value in zip(conditions[0::3], conditions[1::3], conditions[2::3]):
        want = type(r[key])(value) if not isinstance(r[key], bool) else value == "true"
        if not ops[op](r[key], want):
            fail("report %s = %r, expected %s %s" % (key, r[key], op, value))
    print("report ok: " + " ".join(conditions))


def inject(iface, ready, done, frames):
    """Faults injected into a running stream: one process, already loaded and listening before the stream
    starts, so that a slow guest cannot deliver them after the stream has ended."""
    bus = can.interface.Bus(channel=iface, interface="socketcan")
    open(ready, "w").close()
    deadline = time.monotonic() + 60.0
    while True:
        m = bus.recv(timeout=0.5)
        if m is not None and m.arbitration_id == 0x080 and not m.is_error_frame:
            break
        if time.monotonic() > deadline:
            fail("inject: no SYNC within 60 s")
    for spec in frames:
        if spec == "error-frame":
            # CAN_ERR_CRTL with "TX error warning" in data[1].
            bus.send(can.Message(arbitration_id=0x004, is_error_frame=True, is_extended_id=False,
                                 data=[0, 0x08, 0, 0, 0, 0, 0, 0]))
        else:
            ident, data = spec.split("#")
            bus.send(can.Message(arbitration_id=int(ident, 16), is_extended_id=False, data=bytes.fromhex(data)))
    with open(done, "w") as f:
        f.write("%d frames after SYNC %d\n" % (len(frames), m.data[0] if m.data else -1))
    bus.shutdown()


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "capture":
        capture(*args)
    elif cmd == "check-e2e":
        check_e2e(*args)
    elif cmd == "check-soak":
        check_soak(args[0], args[1], int(args[2]), int(args[3]))
    elif cmd == "check-limit":
        check_limit(args[0], int(args[1]))
    elif cmd == "report":
        check_report(args[0], args[1:])
    elif cmd == "inject":
        inject(args[0], args[1], args[2], args[3:])
    else:
        fail("unknown command " + cmd)
