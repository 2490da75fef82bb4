#!/usr/bin/env python3
"""Table-driven command-line rows (issue sweep of inputs and outputs): each row is a command, the exit code it must
give and the words its output must hold (regular expressions over stdout+stderr), plus optional checks of files it
must or must not leave behind. Usage: run_rows.py ARKIN SOURCE_DIR WORK_DIR [ROW_NAME_REGEX]."""
import os
import re
import shutil
import subprocess
import sys

ARKIN, SOURCE, WORK = (os.path.abspath(a) for a in sys.argv[1:4])
FILTER = re.compile(sys.argv[4]) if len(sys.argv) > 4 else None
MODELS = os.path.join(SOURCE, "models")
SCENES = os.path.join(SOURCE, "scenes")


def write(work, name, text, mode="w"):
    with open(os.path.join(work, name), mode) as f:
        f.write(text)


def calibration(width, height, extra="", model="plumb_bob", k1="-0.25"):
    return (f"image_width: {width}\nimage_height: {height}\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
            f"  data: [600.5, 0, {width / 2 - 0.5}, 0, 601.25, {height / 2 - 0.5}, 0, 0, 1]\n"
            f"distortion_model: {model}\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
            f"  data: [{k1}, 0.07, 0.0005, 0.0001, 0]\n{extra}")


def setup(work):
    """Inputs the rows use, written fresh each run."""
    write(work, "a_file", "not a folder\n")
    os.makedirs(os.path.join(work, "a_folder"), exist_ok=True)
    os.makedirs(os.path.join(work, "a_folder.stl"), exist_ok=True)
    os.makedirs(os.path.join(work, "a_folder.wrl"), exist_ok=True)
    demo = open(os.path.join(SCENES, "demo.toml")).read().replace(
        'model = "../models/seed_arm.toml"', f'model = "{MODELS}/seed_arm.toml"')
    write(work, "fisheye.yaml", calibration(640, 480, model="equidistant"))
    write(work, "small.yaml", calibration(320, 240))
    write(work, "huge_k1.yaml", calibration(640, 480, k1="1e30"))
    write(work, "scene_fisheye.toml", demo.replace('horizontal_fov_deg = 60', 'calibration = "fisheye.yaml"'))
    write(work, "scene_small_calib.toml", demo.replace('horizontal_fov_deg = 60', 'calibration = "small.yaml"'))
    write(work, "scene_huge_k1.toml", demo.replace('horizontal_fov_deg = 60', 'calibration = "huge_k1.yaml"'))
    write(work, "scene_role_typo.toml", demo.replace('role = "sensor"', 'role = "sensr"'))
    write(work, "scene_id_5000.toml", demo.replace('id = 1\n', 'id = 5000\n', 1))
    heavy = open(os.path.join(MODELS, "seed_arm.toml")).read().replace("mass = 0.9", "mass = 1e308", 1)
    write(work, "heavy_arm.toml", heavy)
    write(work, "targets_abc.csv", "x,y,z,qw,qx,qy,qz\n0.3,0.1,abc,0,1,0,0\n")
    write(work, "targets_far.csv", "x,y,z,qw,qx,qy,qz\n9,9,9,0,1,0,0\n")
    write(work, "board_one_spot.toml", "family = \"tag36h11\"\nside_m = 0.04\n"
          "[[markers]]\nid = 1\npose = { translation = [0.0, 0.0, 0.0] }\n"
          "[[markers]]\nid = 2\npose = { translation = [0.001, 0.0, 0.0] }\n")
    write(work, "binary.patt", b"12 34\0\x01\x02garbage\n", "wb")
    write(work, "huge.png", huge_png(), "wb")
    header = "t,q1,q2,q3,q4,q5,q6\n"
    write(work, "traj_nan.csv", header + "0,0,0,0,0,0,0\n0.5,nan,0,0,0,0,0\n1,0,0,0,0,0,0\n")
    write(work, "traj_far.csv", header + "0,0,0,0,0,0,0\n0.5,10,0,0,0,0,0\n1,0,0,0,0,0,0\n")


def huge_png():
    """A PNG whose header claims 100000 x 100000 pixels."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\0" * 10)) + chunk(b"IEND", b""))


# name, arguments, exit code, regexes that must appear ("!..." must not), files that must exist afterwards, files
# that must not
ROWS = [
    ("unknown-command", ["frobnicate"], 2, [r"unknown command 'frobnicate'", r"commands: .*demo"], [], []),
    ("frames-negative", ["demo", "--frames", "-1"], 2, [r"--frames: must be >= 0, got -1"], [], []),
    ("overlays-unknown", ["demo", "--frames", "2", "--overlays", "velocity,forces"], 2,
     [r"--overlays: unknown overlay \"forces\" \(expected velocity, .*, all or none\)"], [], []),
    ("seconds-nan", ["demo", "--seconds", "nan"], 2, [r"--seconds: 'nan' is not a finite number"], [], []),
    ("png-every-zero", ["demo", "--frames", "3", "--sink", "png:f%04d.png:0"], 1,
     [r"EVERY must be a whole number of frames, at least 1"], [], []),
    ("png-under-a-file", ["demo", "--frames", "3", "--sink", "png:a_file/x%04d.png", "--summary", "s1.json"], 1,
     [r"a_file is not a folder \(the PNG frames\)"], [], ["s1.json"]),
    ("png-invented-tree", ["demo", "--frames", "3", "--sink", "png:no/such/tree/x%04d.png"], 1,
     [r"folder no/such/tree does not exist|folder no/such does not exist|folder no does not exist"], [], ["no"]),
    ("png-leaf-created", ["demo", "--frames", "3", "--lockstep", "--sink", "png:leaf/x%04d.png", "--summary",
                          "s2.json", "--latency-png", "l2.png"], 0,
     [r"created folder leaf", r"wrote png:leaf/x%04d.png every 1 \(3 frames\)"], ["leaf/x0001.png", "s2.json", "l2.png"], []),
    ("summary-unwritable-first", ["demo", "--frames", "3", "--summary", "a_file/summary.json"], 1,
     [r"a_file is not a folder \(the telemetry summary\)", r"!wrote", r"!frames in"], [], []),
    ("summary-is-folder", ["demo", "--frames", "3", "--summary", "a_folder"], 1,
     [r"a_folder is a folder, expected a file name \(the telemetry summary\)"], [], []),
    ("latency-png-invented-tree", ["demo", "--frames", "3", "--latency-png", "x/y/latency.png"], 1,
     [r"folder x does not exist \(the latency plot"], [], ["x"]),
    ("mp4-under-a-file", ["demo", "--frames", "3", "--sink", "mp4:a_file/v.mp4"], 1,
     [r"a_file is not a folder \(the video\)"], [], []),
    ("frames-jsonl-is-folder", ["demo", "--frames", "3", "--frames-jsonl", "a_folder"], 1,
     [r"a_folder is a folder"], [], []),
    # One trajectory reader for replay and can-stream: finite, increasing, inside the limits (or --clamp)
    ("replay-trajectory-nan", ["run", "--scene", f"{SCENES}/replay.toml", "--trajectory", "traj_nan.csv", "--frames",
                               "2", "--lockstep"], 1,
     [r"traj_nan.csv:3: column 2 \(q1\): expected a finite number, got 'nan'"], [], []),
    ("replay-trajectory-outside-limits", ["run", "--scene", f"{SCENES}/replay.toml", "--trajectory", "traj_far.csv",
                                          "--frames", "2", "--lockstep"], 1,
     [r"traj_far.csv:3: column 2 \(q1\): 10 is outside the joint's limits \[.*\] \(--clamp to clamp\)"], [], []),
    ("replay-trajectory-clamped", ["run", "--scene", f"{SCENES}/replay.toml", "--trajectory", "traj_far.csv",
                                   "--frames", "2", "--lockstep", "--clamp", "--sink", "none", "--summary",
                                   "replay.json"], 0, [r"1 joint positions clamped into the model's limits"], [], []),
    ("replay-trajectory-missing", ["run", "--scene", f"{SCENES}/replay.toml", "--trajectory", "none.csv", "--frames",
                                   "2"], 1, [r"none.csv: no such file; make it with `arkin simulate"], [], []),
    ("can-stream-mapping-without-robot", ["can-stream", "--can", "loopback", "--trajectory", "traj_nan.csv",
                                          "--mapping", "m.toml"], 2, [r"--mapping needs --robot"], [], []),
    ("can-stream-trajectory-nan", ["can-stream", "--can", "loopback", "--trajectory", "traj_nan.csv"], 1,
     [r"traj_nan.csv:3: column 2 \(q1\): expected a finite number, got 'nan'"], [], []),
    ("can-stream-trajectory-outside-limits", ["can-stream", "--can", "loopback", "--trajectory", "traj_far.csv"], 1,
     [r"traj_far.csv:3: column 2 \(q1\): 10 is outside the joint's limits"], [], []),
    # Outputs of the tools
    ("can-stream-report-unwritable", ["can-stream", "--can", "loopback", "--hold", "--cycles", "3", "--report",
                                      "a_file/report.json"], 1, [r"a_file"], [], []),
    ("sheet-nothing-fits", ["marker", "--sheet", "sheet.svg", "--ids", "0-3", "--size-mm", "400"], 1,
     [r"--size-mm 400 does not fit on an A4 sheet", r"nothing written"], [], ["sheet.svg"]),
    ("pick-frame-out-frames-invented-tree", ["pen", "pick-frame", "--scene", f"{SCENES}/demo.toml", "--name", "f", "--synthetic", "--out-frames",
                                             "no/such/frames"], 1, [r"folder no(/such)? does not exist \(--out-frames"],
     [], ["no"]),
    # Calibration
    ("calibration-fisheye", ["run", "--scene", "scene_fisheye.toml", "--frames", "2", "--lockstep"], 1,
     [r"fisheye.yaml:\d+: distortion_model: 'equidistant' is not supported", r"fisheye lens"], [], []),
    ("calibration-other-size", ["run", "--scene", "scene_small_calib.toml", "--frames", "2", "--lockstep"], 1,
     [r"width x height 640x480 but .*small.yaml was calibrated at 320x240"], [], []),
    ("calibration-k1-1e30", ["run", "--scene", "scene_huge_k1.toml", "--frames", "2", "--lockstep"], 1,
     [r"huge_k1.yaml:\d+: distortion_coefficients: k1 = .* is outside \+-100"], [], []),
    # Numbers without bounds
    ("simulate-huge-output", ["simulate", "--model", f"{MODELS}/seed_arm.toml", "--script",
                              f"{MODELS}/scripts/seed_arm_wave.toml", "--duration", "100", "--dt", "1e-7",
                              "--out", "huge.csv"], 1, [r"1e\+09 samples \(about \d+ MB of CSV\)", r"--force"], [],
     ["huge.csv", "huge.csv.partial"]),
    ("simulate-mass-1e308", ["simulate", "--model", "heavy_arm.toml", "--script",
                             f"{MODELS}/scripts/seed_arm_wave.toml", "--out", "heavy.csv"], 1,
     [r"heavy_arm.toml:\d+: .*mass: expected at most 100000 kg, got 1e\+308"], [], ["heavy.csv"]),
    ("simulate-dt-too-large", ["simulate", "--model", f"{MODELS}/seed_arm.toml", "--script",
                               f"{MODELS}/scripts/seed_arm_wave.toml", "--duration", "5", "--dt", "0.5", "--out",
                               "coarse.csv"], 1, [r"nothing written"], [], ["coarse.csv", "coarse.csv.partial"]),
    ("workspace-huge-samples", ["workspace", "--model", f"{MODELS}/seed_arm.toml", "--samples", "1000000000"], 1,
     [r"--samples 1000000000 is more than 10000000", r"--force"], [], []),
    ("seconds-inf", ["demo", "--seconds", "inf"], 2, [r"--seconds: 'inf' is not a finite number"], [], []),
    # ik --batch
    ("ik-batch-not-a-number", ["ik", "--model", f"{MODELS}/seed_arm.toml", "--batch", "targets_abc.csv", "--out",
                               "solutions.csv"], 1, [r"targets_abc.csv:2: field 3 \(z\) 'abc' is not a finite number"],
     [], ["solutions.csv"]),
    ("ik-batch-unsolved-exits-3", ["ik", "--model", f"{MODELS}/seed_arm.toml", "--batch", "targets_far.csv"], 3,
     [r"0 of 1 targets solved"], [], []),
    # Board and scene cross checks
    ("board-two-markers-one-spot", ["marker", "--board", "board_one_spot.toml"], 1,
     [r"board_one_spot.toml:\d+: markers\[1\]\.pose: markers 1 and 2 are at one spot"], [], []),
    ("scene-role-typo-once", ["run", "--scene", "scene_role_typo.toml", "--frames", "1"], 1,
     [r"role: expected one of", r"!more than one marker has role"], [], []),
    ("scene-id-5000-once", ["run", "--scene", "scene_id_5000.toml", "--frames", "1"], 1,
     [r"id: expected an integer in \[0, 4095\]|id: .*4095", r"!declared twice"], [], []),
    # Messages
    ("detect-min-confidence-named", ["detect", "--min-confidence", "5", "huge.png"], 2,
     [r"--min-confidence: must be <= 1, got 5"], [], []),
    ("frame-cpu-not-on-this-machine", ["demo", "--frames", "1", "--frame-cpu", "99"], 2,
     [r"--frame-cpu: must be <= \d+, got 99"], [], []),
    ("can-stream-robot-as-arm-model", ["can-stream", "--can", "loopback", "--model", f"{MODELS}/seed_arm.toml",
                                       "--hold", "--cycles", "3"], 2,
     [r"--model is the in-process virtual arm's behaviour .* a robot model goes in --robot"], [], []),
    ("patt-binary-visible", ["patt", "binary.patt"], 1, [r"binary.patt:1: '34\\0\\x01\\x02garbage' is not an integer", r"a binary file\?"],
     [], []),
    ("png-header-claims-huge", ["detect", "huge.png"], 1,
     [r"huge.png: the image is larger than OpenCV reads"], [], []),
    ("folder-as-scene", ["run", "--scene", "a_folder"], 1, [r"a_folder: is a folder, expected a TOML file"], [], []),
    ("folder-as-image", ["detect", "a_folder"], 1, [r"a_folder: is a folder, expected an image file"], [], []),
    ("folder-as-patt", ["patt", "a_folder"], 1, [r"a_folder: is a folder, expected a .patt file"], [], []),
    ("folder-as-stl", ["render", "--mesh", "a_folder.stl", "--pose", "0", "0", "2", "1", "0", "0", "0", "--out",
                       "r.png"], 1, [r"a_folder.stl: is a folder, expected an STL file"], [], ["r.png"]),
    ("folder-as-wrl", ["render", "--mesh", "a_folder.wrl", "--pose", "0", "0", "2", "1", "0", "0", "0", "--out",
                       "r.png"], 1, [r"a_folder.wrl: is a folder, expected a VRML file"], [], ["r.png"]),
]


def main():
    if os.path.isdir(WORK):
        shutil.rmtree(WORK)
    os.makedirs(WORK)
    setup(WORK)
    failed = []
    ran = 0
    for name, args, code, patterns, must_exist, must_not_exist in ROWS:
        if FILTER and not FILTER.search(name):
            continue
        ran += 1
        env = dict(os.environ, ARKIN_MODELS=MODELS)
        try:
            p = subprocess.run([ARKIN] + args, cwd=WORK, capture_output=True, text=True, timeout=120, env=env)
            out, rc = p.stdout + p.stderr, p.returncode
        except subprocess.TimeoutExpired:
            out, rc = "(timed out after 120 s)", None
        problems = []
        if rc != code:
            problems.append(f"exit {rc}, expected {code}")
        # A pattern starting with "!" must not appear (a cascade of follow-up errors, a false "wrote").
        problems += [f"no match for /{pat}/" for pat in patterns if not pat.startswith("!") and not re.search(pat, out)]
        problems += [f"unwanted /{pat[1:]}/" for pat in patterns if pat.startswith("!") and re.search(pat[1:], out)]
        problems += [f"missing {f}" for f in must_exist if not os.path.exists(os.path.join(WORK, f))]
        problems += [f"left {f} behind" for f in must_not_exist if os.path.exists(os.path.join(WORK, f))]
        print(f"{'ok  ' if not problems else 'FAIL'} {name}: arkin {' '.join(args)} -> exit {rc}")
        if problems:
            failed.append(name)
            print("     " + "; ".join(problems))
            print("     output: " + out.strip().replace("\n", "\n             ")[-1500:])
    print(f"{ran - len(failed)} of {ran} rows ok")
    return 1 if failed or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
