#!/usr/bin/env python3
"""Checks the include rules of docs/ARCHITECTURE.md: which folder (and which room of firmware_like/) may include
which. Run from anywhere: include_rules.py SOURCE_DIR. Prints every broken rule as file:line and exits 1."""
import pathlib
import re
import sys

# Folder (or room) -> project folders its files may include. A folder always may include itself.
ALLOWED = {
    "base": set(),
    "vision": {"base"},
    "kinematics": {"base"},
    "render": {"base"},
    "hal": {"base"},
    "config": {"base"},
    "firmware_like/scene": {"base", "config", "hal"},
    "firmware_like/synthetic": {"base", "vision", "hal", "firmware_like/pen"},
    "firmware_like/pen": {"base", "vision"},
    "firmware_like/loop": {"base", "config", "vision", "kinematics", "render", "hal",
                           "firmware_like/scene", "firmware_like/synthetic", "firmware_like/pen"},
    "firmware_like/commands": None,  # the program's edge: everything
    "firmware_like": None,           # main.cpp, the command registry, data paths
}
# Only these may include OpenCV: hal's host-side sub-folders, the code-table generator, and the program's host edge.
OPENCV_OK = ("hal/camera/", "hal/sink/", "hal/opencv/", "vision/tools/", "firmware_like/commands/",
             "firmware_like/loop/loop_runner", "firmware_like/loop/latency_plot",
             "firmware_like/loop/robot_description", "firmware_like/main")
# The live view's libraries (cpp-httplib, libjpeg-turbo) only in hal/http/.
HTTP_OK = ("hal/http/",)
HTTP_HEADERS = ("httplib.h", "turbojpeg.h")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def owner(relative):
    """The most specific folder of ALLOWED that holds the file."""
    parts = relative.parts
    for depth in (2, 1):
        key = "/".join(parts[:depth])
        if len(parts) > depth and key in ALLOWED:
            return key
    return None


def target_folder(header):
    """The project folder an include names, with firmware_like's rooms told apart; None for system headers."""
    parts = header.split("/")
    if parts[0] == "firmware_like" and len(parts) > 2:
        return "/".join(parts[:2])
    if parts[0] in ALLOWED and len(parts) > 1:
        return parts[0]
    return None


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    broken = []
    checked = 0
    for path in sorted(root.glob("**/*.[ch]pp")):
        relative = path.relative_to(root)
        if relative.parts[0] in ("build", "tests", "bench", "toolchain"):
            continue
        folder = owner(relative)
        if folder is None:
            continue
        checked += 1
        allowed = ALLOWED[folder]
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            header = match.group(1)
            if header.startswith("opencv2/") and not str(relative.with_suffix("")).startswith(OPENCV_OK):
                broken.append(f"{relative}:{number}: {folder} may not include OpenCV ({header})")
            if header in HTTP_HEADERS and not str(relative).startswith(HTTP_OK):
                broken.append(f"{relative}:{number}: only hal/http/ may include {header}")
            target = target_folder(header)
            if allowed is None or target is None or target == folder:
                continue
            if target == "firmware_like/commands" or target not in allowed:
                broken.append(f"{relative}:{number}: {folder} may not include {header}")
    for line in broken:
        print(line)
    print(f"include rules: {checked} files checked, {len(broken)} broken")
    return 1 if broken or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
