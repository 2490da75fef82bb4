#!/usr/bin/env python3
"""The live view end to end (docs/LIVE_VIEW.md): `arkin demo --lockstep --http 127.0.0.1:0` with a token and
controls, eight MJPEG viewers attached for the whole run (one of them never reads), then:
  - the page, /api/summary, /api/frame, /api/status, /frame.jpg answer (and 401 without the token);
  - the MJPEG stream's parts are JPEGs of the camera's size; the 9th stream is refused with 503;
  - the SSE events' frame numbers increase and each event equals the run's per-frame JSON line;
  - pause stops the frames, resume restarts them; re-pick restarts the pen's frame pick (a pen scene's run);
  - switch mode: a scene with both markers and a trajectory switched to replay (the targets ramp within the arm's
    limits to the clip's first sample, then follow the clip from t = 0) and back; 409 for a mode the scene cannot
    run, 400 for a body that is not a mode, 401 without the token, 403 without --http-control;
  - after the run /api/summary equals summary.json, allocations after start-up 0 with the viewers attached.
Then a run without --http-control refuses controls (403), --http-control without a token is a start-up error,
and a taken port too.  Usage: live_view_test.py ARKIN OUT_DIR"""
import csv
import json
import os
import pathlib
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import tomllib
import urllib.error
import urllib.request

ARKIN, OUT = sys.argv[1], pathlib.Path(sys.argv[2])
TOKEN = "cell-7-token"
# The main run's length: long enough in wall time for the viewers, the page checks, 2.5 s of SSE and a pause while
# it goes on, although a lockstep run goes as fast as the machine (1,500 frames took 6.8 s in release beside a build).
FRAMES = 1500
failures = []


def expect(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)


def start(args, cwd, command=("demo",)):
    proc = subprocess.Popen([ARKIN, *command, "--lockstep", "--sink", "none", "--quiet"] + args, cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    deadline = time.time() + 30
    while time.time() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        m = re.search(r"live view at (http://[0-9.]+:[0-9]+/)", line)
        if m:
            return proc, m.group(1), lines
    return proc, None, lines


def get(url, token=None, bearer=False, method="GET", body=None):
    if token and not bearer:
        url += ("&" if "?" in url else "?") + "token=" + token
    req = urllib.request.Request(url, method=method, data=body)
    if token and bearer:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read(), r.headers
    except urllib.error.HTTPError as e:
        return e.code, e.read(), e.headers


def jpeg_size(data):
    """(width, height) from a baseline JPEG's SOF0 marker; None when it is not a whole JPEG."""
    if data[:2] != b"\xff\xd8" or data[-2:] != b"\xff\xd9":
        return None
    i = 2
    while i + 4 < len(data):
        if data[i] != 0xFF:
            return None
        marker, length = data[i + 1], struct.unpack(">H", data[i + 2:i + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2):
            h, w = struct.unpack(">HH", data[i + 5:i + 9])
            return w, h
        i += 2 + length
    return None


class Viewer(threading.Thread):
    """An MJPEG client reading the stream for the whole run (raw socket, HTTP/1.1 chunked), parsing as it reads and
    keeping (frame number, JPEG size) of each part only."""

    PART = re.compile(rb"--arkinframe\r\nContent-Type: image/jpeg\r\nContent-Length: (\d+)\r\nX-Frame: (\d+)\r\n\r\n")

    def __init__(self, host, port):
        super().__init__(daemon=True)
        self.sock = socket.create_connection((host, port), timeout=20)
        self.sock.sendall(f"GET /stream.mjpg?token={TOKEN} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
        self.stop = False
        self.status = None
        self.parts = []  # (frame number, (width, height) of the JPEG or None)
        self.head = b""
        self.chunked = bytearray()  # received body, still chunk-framed
        self.raw = bytearray()      # de-chunked, not parsed yet

    def _parse(self):
        while True:  # de-chunk what is complete
            j = self.chunked.find(b"\r\n")
            if j < 0:
                break
            size = int(bytes(self.chunked[:j]).split(b";")[0] or b"0", 16)
            if len(self.chunked) < j + 2 + size + 2:
                break
            self.raw += self.chunked[j + 2:j + 2 + size]
            del self.chunked[:j + 2 + size + 2]
        while True:  # whole parts
            m = self.PART.match(self.raw)
            if not m or len(self.raw) < m.end() + int(m.group(1)) + 2:
                break
            n = int(m.group(1))
            self.parts.append((int(m.group(2)), jpeg_size(bytes(self.raw[m.end():m.end() + n]))))
            del self.raw[:m.end() + n + 2]

    def run(self):
        try:
            while not self.stop:
                chunk = self.sock.recv(65536)
                if not chunk:
                    break
                if self.status is None:
                    self.head += chunk
                    if b"\r\n\r\n" not in self.head:
                        continue
                    head, _, chunk = self.head.partition(b"\r\n\r\n")
                    self.status = head.split(b"\r\n")[0].decode(errors="replace")
                self.chunked += chunk
                self._parse()
        except OSError:
            pass


def read_events(url, seconds, enough=20):
    """SSE events (id, data) through a raw socket: at least `seconds`, then until `enough` arrived (15 s at most)."""
    host, port = re.match(r"http://([0-9.]+):([0-9]+)/", url).groups()
    s = socket.create_connection((host, int(port)), timeout=5)
    s.sendall(f"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer {TOKEN}\r\n\r\n".encode())
    data = bytearray()
    start = time.time()
    s.settimeout(0.5)
    while time.time() < start + seconds or (data.count(b"\n\n") < enough + 1 and time.time() < start + 15):
        try:
            chunk = s.recv(65536)
        except socket.timeout:
            continue
        if not chunk:
            break
        data += chunk
    s.close()
    text = data.decode(errors="replace")
    expect(text.startswith("HTTP/1.1 200"), "events: " + text[:80])
    expect("text/event-stream" in text.split("\r\n\r\n")[0], "events: content type")
    return [(int(i), json.loads(d)) for i, d in re.findall(r"id: (\d+)\ndata: (\{.*?\})\n\n", text)]


def keys_of(value, prefix=""):
    if isinstance(value, dict):
        out = set()
        for k, v in value.items():
            out.add(prefix + k)
            if k != "stages":  # stage names equal, checked below
                out |= keys_of(v, prefix + k + ".")
        return out
    return set()


def joint_limits(model_path):
    """Per DOF (velocity, acceleration) of a TOML model: a joint's limits are numbers, or lists (a spherical joint)."""
    out = []
    for joint in tomllib.loads(model_path.read_text())["joint"]:
        v, a = joint["limits"]["velocity"], joint["limits"]["acceleration"]
        out += list(zip(v, a)) if isinstance(v, list) else [(v, a)]
    return out


def interpolate(rows, t, column):
    for a, b in zip(rows, rows[1:]):
        if a[0] <= t <= b[0]:
            return a[column] + (t - a[0]) / (b[0] - a[0]) * (b[column] - a[column])
    return rows[-1][column]


def mode_switch(src):
    """A scene with markers and a trajectory, starting interactive: switched to replay while paused, then back."""
    subprocess.run([ARKIN, "simulate", "--model", str(src / "models" / "seed_arm.toml"), "--script",
                    str(src / "models" / "scripts" / "seed_arm_wave.toml"), "--duration", "3", "--dt", "0.005",
                    "--out", "wave.csv", "--quiet"], cwd=OUT, check=True, timeout=120)
    scene = (src / "scenes" / "demo.toml").read_text().replace('"../models/', f'"{src}/models/')
    (OUT / "both.toml").write_text(scene + '\n[replay]\ntrajectory = "wave.csv"\n')
    proc, url, lines = start(["--scene", "both.toml", "--frames", "1160", "--http", "127.0.0.1:0", "--http-token",
                              TOKEN, "--http-control", "--summary", "s6.json", "--frames-jsonl", "f6.jsonl",
                              "--latency-png", "l6.png"], OUT, command=("run",))
    expect(url is not None, "mode run: " + "".join(lines))
    if not url:
        return

    def frame_now():
        status, body, _ = get(url + "api/frame", TOKEN)
        return json.loads(body)["frame"] if status == 200 else 0

    def post_mode(body, token=TOKEN):
        return get(url + "api/control/mode", token, bearer=True, method="POST", body=body)

    def switch_at(frame, mode):
        """Pause once the run is past `frame`, ask for `mode`, resume: the switch lands on the next frame."""
        deadline = time.time() + 60
        while time.time() < deadline and frame_now() < frame:
            time.sleep(0.05)
        get(url + "api/control/pause", TOKEN, bearer=True, method="POST")
        time.sleep(0.3)
        status, body, _ = post_mode(mode.encode())
        expect(status == 200 and json.loads(body)["mode_requested"] == mode, f"switch to {mode}: {status} {body}")
        get(url + "api/control/resume", TOKEN, bearer=True, method="POST")

    st = json.loads(get(url + "api/status", TOKEN)[1])
    expect(st["modes"] == ["interactive", "replay"] and st["mode_requested"] == "interactive", f"status: {st}")
    expect(post_mode(b"replay", token=None)[0] == 401, "mode without the token")
    expect(post_mode(b"sideways")[0] == 400, "a body that is not a mode: 400")
    switch_at(60, "replay")
    switch_at(700, "interactive")  # after a play, a return to the clip's start and part of a second play
    proc.communicate(timeout=240)
    expect(proc.returncode == 0, f"mode run: exit {proc.returncode}")

    summary = json.loads((OUT / "s6.json").read_text())
    frames = [json.loads(line) for line in (OUT / "f6.jsonl").read_text().splitlines()]
    table = list(csv.reader(open(OUT / "wave.csv")))
    rows = [list(map(float, r)) for r in table[1:]]
    limits = joint_limits(src / "models" / "seed_arm.toml")
    dt = 1.0 / 60.0
    config = summary["config"]
    expect(config["mode"] == "interactive" and config["mode_in_force"] == "interactive" and
           config["mode_switches"] == 2, f"summary config: {config}")
    expect(config["mode_ramp_frames"] == sum(f["switching"] for f in frames), "ramp frames counted")
    expect(summary["allocations_after_freeze"] == 0, "allocations after start-up with two switches")
    modes = [f["mode"] for f in frames]
    if "replay" not in modes:
        expect(False, "no frame in replay")
        return
    on = modes.index("replay")
    back = on + modes[on:].index("interactive") if "interactive" in modes[on:] else None
    expect(on >= 60 and all(m == "interactive" for m in modes[:on]), f"the switch to replay at frame {on + 1}")
    expect(back is not None and all(m == "interactive" for m in modes[back:]), "the switch back")
    if back is None:
        return
    # To replay: a ramp (never beyond the arm's velocity and acceleration limits), then the clip from t = 0.
    clip = on
    while clip < back and frames[clip]["switching"]:  # the switch's ramp: the first frames after the switch
        clip += 1
    ramp = list(range(on, clip))
    expect(ramp, "the ramp is the first frames after the switch")
    for k in range(on - 1, clip):  # up to the frame the clip starts (its own motion after that is the clip's)
        for j, (v, a) in enumerate(limits):
            rate = (frames[k + 1]["q_target"][j] - frames[k]["q_target"][j]) / dt
            expect(abs(rate) <= v + 1e-3, f"frame {k + 2} joint {j + 1}: {rate:.3f} rad/s over {v}")
            accel = (frames[k + 1]["q_target"][j] - 2 * frames[k]["q_target"][j] + frames[k - 1]["q_target"][j])
            expect(abs(accel / dt ** 2) <= a + 0.2, f"frame {k + 2} joint {j + 1}: {accel / dt ** 2:.2f} rad/s^2")
    # Then plays of the clip, each from t = 0 on its samples; the wave ends away from where it starts, so between
    # two plays the targets go back to its start on the ramp (the clip's time held at 0), within the limits.
    worst, k, plays, returns = 0.0, clip, 0, 0
    while k < back:
        play_start = k
        while k < back and not frames[k]["switching"]:
            f, n = frames[k], k - play_start
            expect(f["replay_t_s"] is not None, f"frame {f['frame']}: {f}")
            off = abs(f["replay_t_s"] - (n * dt) % rows[-1][0])
            expect(min(off, rows[-1][0] - off) < 1e-4, f"frame {f['frame']}: t {f['replay_t_s']}, expected {n * dt}")
            worst = max(worst, max(abs(q - interpolate(rows, f["replay_t_s"], 1 + j))
                                   for j, q in enumerate(f["q_target"])))
            k += 1
        plays += 1
        began = k
        while k < back and frames[k]["switching"]:
            expect(frames[k]["replay_t_s"] == 0.0, f"frame {frames[k]['frame']}: the clip waits at 0 on the return")
            k += 1
        if k == began or k >= back:
            continue
        returns += 1
        for m in range(began - 1, k):  # from the clip's end up to the frame the return lands on its start
            for j, (v, a) in enumerate(limits):
                rate = (frames[m + 1]["q_target"][j] - frames[m]["q_target"][j]) / dt
                expect(abs(rate) <= v + 1e-3, f"return, frame {m + 2} joint {j + 1}: {rate:.3f} rad/s over {v}")
                accel = (frames[m + 1]["q_target"][j] - 2 * frames[m]["q_target"][j] + frames[m - 1]["q_target"][j])
                expect(abs(accel / dt ** 2) <= a + 0.2,
                       f"return, frame {m + 2} joint {j + 1}: {accel / dt ** 2:.2f} rad/s^2")
    expect(worst < 1e-4, f"replay targets off the clip's samples by {worst}")
    expect(plays >= 2 and returns >= 1, f"{plays} plays of the clip, {returns} returns to its start")
    expect(config["replay_returns"] >= returns, f"replay_returns {config['replay_returns']}, seen {returns}")
    # Back to interactive: a ramp again, then the hand's IK targets; the clip's time is gone from the lines.
    after = [f for f in frames[back:]]
    expect(after[0]["switching"] and any(not f["switching"] for f in after), "the ramp back to interactive ends")
    expect(all(f["replay_t_s"] is None for f in after), "interactive lines carry no clip time")
    expect(all(abs(frames[back]["q_target"][j] - frames[back - 1]["q_target"][j]) <= v * dt + 1e-3
               for j, (v, _) in enumerate(limits)), "no step at the switch back")
    print(f"mode switch: replay at frame {on + 1}, ramp {len(ramp)} frames, clip from frame {clip + 1}, "
          f"interactive at {back + 1}, ramp back {sum(f['switching'] for f in after)} frames", flush=True)


def main():
    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    proc, url, lines = start(["--frames", str(FRAMES), "--http", "127.0.0.1:0", "--http-token", TOKEN,
                              "--http-control", "--http-linger", "60", "--summary", "summary.json",
                              "--frames-jsonl", "frames.jsonl", "--latency-png", "latency.png"], OUT)
    if url is None:
        print("".join(lines))
        proc.kill()
        return 1
    host, port = re.match(r"http://([0-9.]+):([0-9]+)/", url).groups()
    port = int(port)
    print("live view at", url, flush=True)

    # Eight viewers for the whole run: seven reading, one that never reads (a small receive buffer, soon full);
    # then the ninth refused.
    stalled = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    stalled.connect((host, port))
    stalled.sendall(f"GET /stream.mjpg?token={TOKEN} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
    viewers = [Viewer(host, port) for _ in range(7)]
    for v in viewers:
        v.start()
    time.sleep(0.5)
    status, body, _ = get(url + "stream.mjpg", TOKEN)
    expect(status == 503 and b"8 video streams at most" in body, f"9th stream: {status} {body[:120]}")

    # The first frame (start-up may take a while on a loaded machine).
    deadline = time.time() + 30
    while time.time() < deadline and get(url + "api/frame", TOKEN)[0] != 200:
        time.sleep(0.1)
    while time.time() < deadline and get(url + "frame.jpg", TOKEN)[0] != 200:
        time.sleep(0.1)

    # Token: 401 without, 200 with either form.
    expect(get(url)[0] == 401, "page without token")
    expect(get(url + "api/summary", "wrong")[0] == 401, "summary with a wrong token")
    status, page, headers = get(url, TOKEN)
    expect(status == 200 and b"EventSource" in page and b"<canvas" in page and b"stream.mjpg" in page,
           "the page")
    expect(b"http://" not in page.replace(b"http://www.w3.org", b""), "the page loads nothing from elsewhere")
    status, frame_json, _ = get(url + "api/frame", TOKEN, bearer=True)
    expect(status == 200 and "frame" in json.loads(frame_json), f"/api/frame {status}")
    status, jpeg, headers = get(url + "frame.jpg", TOKEN)
    expect(status == 200 and jpeg_size(jpeg) == (640, 480), f"/frame.jpg {status} {jpeg_size(jpeg)}")

    # SSE while the run goes on.
    events = read_events(url, 2.5)
    expect(len(events) >= 20, f"{len(events)} SSE events")
    numbers = [e[1]["frame"] for e in events]
    expect(all(x < y for x, y in zip(numbers, numbers[1:])), "SSE frame numbers increase")
    expect(all(i == e["frame"] for i, e in events), "SSE ids are the frame numbers")

    # Controls: pause without the token refused, with it the frames stop; resume restarts them.
    expect(get(url + "api/control/pause", method="POST")[0] == 401, "pause without the token")
    status, _, _ = get(url + "api/control/pause", TOKEN, bearer=True, method="POST")
    expect(status == 200, f"pause: {status}")
    time.sleep(0.6)
    a = json.loads(get(url + "api/frame", TOKEN)[1])["frame"]
    time.sleep(0.8)
    b = json.loads(get(url + "api/frame", TOKEN)[1])["frame"]
    expect(a == b, f"paused: frame {a} then {b}")
    expect(json.loads(get(url + "api/status", TOKEN)[1])["paused"] is True, "status says paused")
    get(url + "api/control/resume", TOKEN, bearer=True, method="POST")
    # The demo scene names no trajectory: replay refused with 409 and the reason; the status says what it can run.
    status, body, _ = get(url + "api/control/mode", TOKEN, bearer=True, method="POST", body=b"replay")
    expect(status == 409 and b"no [replay] trajectory" in body, f"replay without a trajectory: {status} {body}")
    st = json.loads(get(url + "api/status", TOKEN)[1])
    expect(st["modes"] == ["interactive"] and st["mode_requested"] == "interactive", f"status modes: {st}")
    live_summary = json.loads(get(url + "api/summary", TOKEN)[1])

    # The end of the run: the summary becomes the final one.
    deadline = time.time() + 60
    while time.time() < deadline and not json.loads(get(url + "api/status", TOKEN)[1])["ended"]:
        time.sleep(0.2)
    final = json.loads(get(url + "api/summary", TOKEN)[1])
    status_after = json.loads(get(url + "api/status", TOKEN)[1])
    for v in viewers:
        v.stop = True
    stalled.close()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    print(out[-600:], flush=True)
    expect(proc.returncode == 0, f"exit {proc.returncode}")
    summary = json.loads((OUT / "summary.json").read_text())
    expect(final == summary, "/api/summary after the run equals summary.json")
    expect(keys_of(live_summary) == keys_of(summary), f"live summary keys differ: "
           f"{sorted(keys_of(live_summary) ^ keys_of(summary))}")
    expect(set(live_summary["stages"]) == set(summary["stages"]), "live summary stages")
    expect(0 < live_summary["frames"] <= summary["frames"], "live summary frames")
    expect(summary["frames"] == FRAMES, f"frames {summary['frames']}")
    expect(summary["allocations_after_freeze"] == 0, "allocations after start-up with eight viewers attached")
    expect(len(summary["can"]["node_states"]) == 6, "CAN node states in the summary")

    per_frame = {}
    for line in (OUT / "frames.jsonl").read_text().splitlines():
        record = json.loads(line)
        per_frame[record["frame"]] = record
    expect(all(per_frame.get(e["frame"]) == e for _, e in events), "SSE events equal the per-frame JSON lines")

    # Every viewer got JPEG frames of the camera's size, in increasing order.
    for k, v in enumerate(viewers):
        parts = list(v.parts)
        expect(v.status == "HTTP/1.1 200 OK", f"viewer {k}: {v.status}")
        expect(len(parts) >= 3, f"viewer {k}: {len(parts)} frames")
        expect(all(size == (640, 480) for _, size in parts), f"viewer {k}: not 640x480 JPEGs")
        seq = [s for s, _ in parts]
        expect(all(x < y for x, y in zip(seq, seq[1:])), f"viewer {k}: frame numbers {seq[:10]}")
        # The stalled client did not hold the others back: they saw frames to the end of the run, to within two of
        # the stream's periods (in frames of this lockstep run, which goes faster than the stream's rate).
        gap = 2 * FRAMES // max(1, status_after["frames_encoded"])
        expect(seq and seq[-1] >= FRAMES - max(40, gap), f"viewer {k}: last frame {seq[-1] if seq else None}")
    # Every JPEG a viewer got was encoded once (how many there are follows the run's wall time at the stream's
    # rate: a lockstep run as fast as this one gives a few).
    most = max(len(v.parts) for v in viewers)
    expect(status_after["frames_encoded"] >= max(3, most), f"frames encoded {status_after['frames_encoded']}, a viewer got {most}")
    print(f"{len(events)} SSE events, viewer 0: {len(viewers[0].parts)} JPEG frames", flush=True)

    # Without --http-control: controls refused (403). Controls without a token: a start-up error.
    proc, url2, lines = start(["--frames", "20", "--http", "127.0.0.1:0", "--http-linger", "30",
                               "--summary", "s2.json", "--latency-png", "l2.png"], OUT)
    expect(url2 is not None, "second run: " + "".join(lines))
    if url2:
        expect(get(url2 + "api/control/pause", method="POST")[0] == 403, "controls off: 403")
        expect(get(url2 + "api/control/mode", method="POST", body=b"interactive")[0] == 403, "mode, controls off")
        expect(get(url2)[0] == 200, "no token configured: the page opens")
        # The port is taken: a start-up error naming it.
        taken = subprocess.run([ARKIN, "demo", "--lockstep", "--frames", "5", "--sink", "none", "--http",
                                url2[len("http://"):-1], "--summary", "s3.json", "--latency-png", "l3.png"],
                               cwd=OUT, capture_output=True, text=True, timeout=60)
        expect(taken.returncode == 1 and "cannot listen on" in taken.stderr, "taken port: " + taken.stderr)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    bad = subprocess.run([ARKIN, "demo", "--lockstep", "--frames", "5", "--sink", "none", "--http", "127.0.0.1:0",
                          "--http-control", "--summary", "s4.json", "--latency-png", "l4.png"],
                         cwd=OUT, capture_output=True, text=True, timeout=60)
    expect(bad.returncode == 1 and "need an access token" in bad.stderr, "control without token: " + bad.stderr)
    bad = subprocess.run([ARKIN, "demo", "--lockstep", "--frames", "5", "--sink", "none", "--http", "localhost:x"],
                         cwd=OUT, capture_output=True, text=True, timeout=60)
    expect(bad.returncode == 1 and "expected HOST:PORT" in bad.stderr, "bad address: " + bad.stderr)

    # Re-pick: a run picking a frame with the pen, paused at once; two re-pick requests, then resume. The frame
    # thread restarts the pick once (the requests it had not yet seen), counted in the summary's pen section.
    src = pathlib.Path(__file__).resolve().parents[2]
    scene = (src / "scenes" / "pen_demo.toml").read_text().replace('"../models/', f'"{src}/models/')
    (OUT / "pen.toml").write_text(scene + "\n[pen]\nmarker = 5\ntip = [0.003, -0.120, -0.006]\n")
    proc, url5, lines = start(["--scene", "pen.toml", "--pick-frame", "flange", "--frames", "630", "--http",
                               "127.0.0.1:0", "--http-token", TOKEN, "--http-control", "--summary", "s5.json",
                               "--latency-png", "l5.png"], OUT, command=("run",))
    expect(url5 is not None, "pen run: " + "".join(lines))
    if url5:
        expect(get(url5 + "api/control/pause", TOKEN, bearer=True, method="POST")[0] == 200, "pen run: pause")
        expect(get(url5 + "api/control/repick", method="POST")[0] == 401, "re-pick without the token")
        for _ in range(2):
            expect(get(url5 + "api/control/repick", TOKEN, bearer=True, method="POST")[0] == 200, "re-pick")
        st = json.loads(get(url5 + "api/status", TOKEN)[1])
        expect(st["repick_requests"] == 2, f"status: {st.get('repick_requests')} re-pick requests")
        get(url5 + "api/control/resume", TOKEN, bearer=True, method="POST")
        proc.communicate(timeout=240)
        pen = json.loads((OUT / "s5.json").read_text())["pen"]
        expect(pen["restarted"] == 1, f"pen section after two re-picks while paused: {pen}")

    mode_switch(src)

    print("live view test:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
