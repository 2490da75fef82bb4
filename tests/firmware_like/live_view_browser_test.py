#!/usr/bin/env python3
"""The live view in a real browser: headless Chromium loads the page of a lockstep run (`arkin demo --lockstep
--http 127.0.0.1:0`), driven over the DevTools protocol (--remote-debugging-port; a small WebSocket client below,
no packages needed). Checks the DOM: the MJPEG <img> decoded frames of the camera's size, a sparkline canvas per
stage with pixels drawn, the percentiles filled, joints, CAN nodes, the scene's name; saves a screenshot. Then the
mode switch: replay disabled for the demo scene (no trajectory); a run of a scene with a trajectory, where clicking
"replay" switches the run (the page shows it from the frames' own mode).
Usage: live_view_browser_test.py ARKIN CHROMIUM OUT_DIR [COPY_SCREENSHOT_TO]"""
import base64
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
import tempfile
import time
import urllib.request

ARKIN, CHROMIUM, OUT = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
COPY_TO = sys.argv[4] if len(sys.argv) > 4 else None
failures = []


def expect(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)


class WebSocket:
    """Just enough RFC 6455 for the DevTools protocol: text frames, client masking, no extensions."""

    def __init__(self, url):
        host, port, path = re.match(r"ws://([^:/]+):(\d+)(/.*)", url).groups()
        self.sock = socket.create_connection((host, int(port)), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n")
                          .encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError(head.decode(errors="replace"))
        self.next_id = 0

    def _recv_exact(self, n):
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise RuntimeError("websocket closed")
            data += chunk
        return data

    def send(self, text):
        payload = text.encode()
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else
                                bytes([0x80 | 126]) + struct.pack(">H", n) if n < 65536 else
                                bytes([0x80 | 127]) + struct.pack(">Q", n))
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def recv(self):
        message = b""
        while True:
            b0, b1 = self._recv_exact(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._recv_exact(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._recv_exact(8))[0]
            message += self._recv_exact(n)
            if b0 & 0x80:
                return message.decode()

    def call(self, method, **params):
        self.next_id += 1
        self.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]


PROBE = """JSON.stringify((() => {
  const img = document.getElementById('video');
  const rows = [...document.querySelectorAll('#stages tbody tr')];
  const drawn = c => { const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                       let n = 0; for (let i = 3; i < d.length; i += 4) n += d[i] > 0; return n; };
  return {
    img: {complete: img.complete, width: img.naturalWidth, height: img.naturalHeight},
    stages: rows.map(r => ({name: r.dataset.stage, p99: r.cells[4].textContent, pixels: drawn(r.cells[2].firstChild)})),
    joints: document.querySelectorAll('#joints tbody tr').length,
    nodes: [...document.querySelectorAll('#nodes tbody tr')].map(r => r.cells[1].textContent),
    frame: lastFrame ? lastFrame.frame : 0,
    scene: document.getElementById('scene').textContent,
    mode: document.getElementById('mode').textContent,
    badge: document.getElementById('badge').textContent,
    controls: !document.getElementById('controls').hidden,
    modeButtons: [...document.querySelectorAll('#modectl button')].map(b => ({mode: b.dataset.mode, disabled: b.disabled,
                                                                          on: b.classList.contains('on')})),
    frameMode: lastFrame ? lastFrame.mode : null,
  };
})())"""


def start_run(command, token):
    run = subprocess.Popen([ARKIN, *command, "--sink", "none", "--quiet", "--http", "127.0.0.1:0", "--http-token",
                            token, "--http-control", "--http-linger", "30", "--summary", "summary.json",
                            "--latency-png", "latency.png"], cwd=OUT, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    url, said = None, []
    for _ in range(50):
        said.append(run.stdout.readline())
        m = re.search(r"live view at (http://[0-9.]+:[0-9]+/)", said[-1])
        if m or not said[-1]:
            url = m.group(1) if m else None
            break
    return run, url, said


def probe(ws):
    return json.loads(ws.call("Runtime.evaluate", expression=PROBE, returnByValue=True)["result"]["value"])


def main():
    shutil.rmtree(OUT, ignore_errors=True)
    OUT.mkdir(parents=True, exist_ok=True)
    profile = tempfile.mkdtemp(prefix="arkin-chromium-")
    token = "browser-test"
    # Runs far longer than the test (it stops them with SIGINT): a lockstep run goes as fast as the machine, and
    # one that ended before the page loaded would show "run ended" and drives quick-stopped.
    run, url, said = start_run(["demo", "--lockstep", "--frames", "1000000"], token)
    if url is None:
        run.kill()
        print("no live view URL; the run said:\n" + "".join(said))
        return 1
    browser = subprocess.Popen([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                                "--window-size=1280,1040", "--remote-debugging-port=0",
                                f"--user-data-dir={profile}", "about:blank"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)  # its own process group: Debian's wrapper script forks
    try:
        debug = None
        deadline = time.time() + 30
        while time.time() < deadline and debug is None:
            m = re.search(r"DevTools listening on (ws://\S+)", browser.stderr.readline())
            if m:
                debug = m.group(1)
        expect(debug is not None, "Chromium's DevTools endpoint")
        if debug is None:
            return 1
        port = re.match(r"ws://[^:]+:(\d+)/", debug).group(1)
        targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
        page = next(t for t in targets if t["type"] == "page")
        ws = WebSocket(page["webSocketDebuggerUrl"])
        ws.call("Page.enable")
        ws.call("Page.navigate", url=f"{url}?token={token}")
        state = {}
        deadline = time.time() + 20
        while time.time() < deadline:  # until the stream and the charts are up (a few seconds)
            time.sleep(0.5)
            state = json.loads(ws.call("Runtime.evaluate", expression=PROBE, returnByValue=True)["result"]["value"])
            drawn = [s for s in state["stages"] if s["pixels"] > 0]
            if state["img"]["width"] > 0 and len(drawn) >= 7 and state["frame"] > 0 and state["nodes"]:
                time.sleep(2.5)  # a longer trend in the picture
                state = json.loads(ws.call("Runtime.evaluate", expression=PROBE, returnByValue=True)["result"]["value"])
                break
        print(json.dumps(state, indent=1), flush=True)
        shot = base64.b64decode(ws.call("Page.captureScreenshot", format="png")["data"])
        (OUT / "live_view.png").write_bytes(shot)
        if COPY_TO:
            pathlib.Path(COPY_TO).write_bytes(shot)
        expect(shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 50_000, f"screenshot {len(shot)} bytes")
        expect(state["img"]["complete"] or state["img"]["width"] > 0, "the stream's <img>")
        expect((state["img"]["width"], state["img"]["height"]) == (640, 480),
               f"stream decoded at {state['img']['width']}x{state['img']['height']}")
        names = [s["name"] for s in state["stages"]]
        expect({"detect", "pose", "ik", "fk", "render", "overlay", "frame"} <= set(names), f"stages {names}")
        for s in state["stages"]:
            if s["name"] in ("detect", "render", "frame"):
                expect(s["pixels"] > 20, f"sparkline of {s['name']}: {s['pixels']} pixels drawn")
                expect(re.fullmatch(r"[0-9.]+", s["p99"] or "") is not None, f"p99 of {s['name']}: {s['p99']!r}")
        expect(state["joints"] == 6, f"{state['joints']} joint rows")
        expect(state["nodes"] == ["operation-enabled"] * 6, f"CAN nodes {state['nodes']}")
        expect(state["scene"] == "demo.toml", f"scene {state['scene']!r}")
        expect("interactive" in state["mode"] and "lockstep" in state["mode"], f"mode {state['mode']!r}")
        expect(state["frame"] > 0, "per-frame events reached the page")
        buttons = {b["mode"]: b for b in state["modeButtons"]}
        expect(state["controls"] and buttons["replay"]["disabled"] and not buttons["interactive"]["disabled"] and
               buttons["interactive"]["on"], f"mode buttons of the demo scene: {state['modeButtons']}")

        # A scene with a trajectory: click "replay", the run switches (the page shows the frames' own mode).
        run.send_signal(signal.SIGINT)
        run.communicate(timeout=30)
        src = pathlib.Path(__file__).resolve().parents[2]
        subprocess.run([ARKIN, "simulate", "--model", str(src / "models" / "seed_arm.toml"), "--script",
                        str(src / "models" / "scripts" / "seed_arm_wave.toml"), "--duration", "3", "--out",
                        "wave.csv", "--quiet"], cwd=OUT, check=True, timeout=120)
        scene = (src / "scenes" / "demo.toml").read_text().replace('"../models/', f'"{src}/models/')
        (OUT / "both.toml").write_text(scene + '\n[replay]\ntrajectory = "wave.csv"\n')
        run, url, said = start_run(["run", "--scene", "both.toml", "--lockstep", "--frames", "1000000"], token)
        expect(url is not None, "the run with a trajectory: " + "".join(said))
        if url is None:
            return 1
        ws.call("Page.navigate", url=f"{url}?token={token}")
        deadline = time.time() + 20
        while time.time() < deadline:
            time.sleep(0.3)
            state = probe(ws)
            if state["frameMode"] and not {b["mode"]: b for b in state["modeButtons"]}["replay"]["disabled"]:
                break
        expect(state["frameMode"] == "interactive", f"before the click: {state['frameMode']}")
        ws.call("Runtime.evaluate", expression="document.getElementById('m-replay').click()")
        # The frames' mode arrives with the events; the header and the buttons follow on the page's next refresh
        # (every 250 ms): wait for all three.
        def switched(st):
            return (st["frameMode"] == "replay" and "replay" in st["mode"] and
                    {b["mode"]: b for b in st["modeButtons"]}["replay"]["on"])
        deadline = time.time() + 20
        state = probe(ws)
        while time.time() < deadline and not switched(state):
            time.sleep(0.3)
            state = probe(ws)
        buttons = {b["mode"]: b for b in state["modeButtons"]}
        expect(state["frameMode"] == "replay" and buttons["replay"]["on"] and "replay" in state["mode"],
               f"after clicking replay: {state['frameMode']} {state['mode']!r} {state['modeButtons']}")
        expect("undefined" not in state["mode"], f"the header's mode line: {state['mode']!r}")
    finally:
        # The whole group: Debian's /usr/bin/chromium-headless-shell is a script whose child is the browser.
        try:
            os.killpg(browser.pid, signal.SIGTERM)
            browser.wait(timeout=10)
            time.sleep(0.5)
            os.killpg(browser.pid, signal.SIGKILL)  # what is left of the group (renderers, zygotes)
        except (ProcessLookupError, PermissionError):
            pass
        except subprocess.TimeoutExpired:
            os.killpg(browser.pid, signal.SIGKILL)
        run.send_signal(signal.SIGINT)
        try:
            run.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            run.kill()
        shutil.rmtree(profile, ignore_errors=True)
    print("live view browser test:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
