#!/usr/bin/env bash
# The pen through a camera source (`arkin pen ... --camera`): frames recorded from the synthetic pen world
# (--record) and read back through OpenCV as the scene's [camera] source give the same tip and the same picked
# frame as the synthetic run that drew them; a synthetic source is refused for --camera.
#   pen_camera_cli_test.sh ARKIN SOURCE_DIR WORK_DIR
set -euo pipefail
arkin=$1 src=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work/pivot" "$work/pick" "$work/view" "$work/live" && cd "$work"
sed "s#\"../models/#\"$src/models/#" "$src/scenes/pen_demo.toml" > s.toml

"$arkin" pen calibrate --scene s.toml --marker 5 --synthetic --fps 10 --record pivot > synthetic_calibrate.txt
sed "s#source = \"synthetic\"#source = \"$work/pivot/frame_%05d.png\"#" s.toml > pivot.toml
"$arkin" pen calibrate --scene pivot.toml --marker 5 --camera --fps 10 --dry-run > camera_calibrate.txt 2> /dev/null
grep -q "120 frames, pen seen in 120" camera_calibrate.txt || fail "$(cat camera_calibrate.txt)"
[ "$(grep 'tip (pen marker frame)' synthetic_calibrate.txt)" = "$(grep 'tip (pen marker frame)' camera_calibrate.txt)" ] \
  || fail "tips differ: $(grep tip synthetic_calibrate.txt) / $(grep tip camera_calibrate.txt)"

"$arkin" pen pick-frame --scene s.toml --name flange --synthetic --fps 15 --dry-run --record pick > synthetic_pick.txt
sed "s#source = \"synthetic\"#source = \"$work/pick/frame_%05d.png\"#" s.toml > pick.toml
"$arkin" pen pick-frame --scene pick.toml --name flange --camera --fps 15 --out-frames view \
  --view "png:$work/live/frame_%04d.png" > camera_pick.txt 2> /dev/null
[ "$(grep 'frame "flange" in marker 0' synthetic_pick.txt)" = "$(grep 'frame "flange" in marker 0' camera_pick.txt)" ] \
  || fail "frames differ: $(cat synthetic_pick.txt) / $(cat camera_pick.txt)"
grep -q 'name = "flange"' pick.toml || fail "the picked frame was not written: $(cat camera_pick.txt)"
test -s view/pick_final.png || fail "no live view"
# --view gets every frame until the third point is picked and the last one with the picked axes (the PNG folder
# every third): measured 105 against 36.
[ "$(ls live | wc -l)" -ge "$(( 2 * $(ls view | wc -l) ))" ] || fail "view sink: $(ls live | wc -l) frames, folder $(ls view | wc -l)"
if "$arkin" pen pick-frame --scene pick.toml --name x --camera --fps 15 --view "nosuch:sink" > out.txt 2>&1; then
  fail "a bad --view sink was accepted"
fi
grep -q -- "--view nosuch:sink" out.txt || fail "$(cat out.txt)"

if "$arkin" pen calibrate --scene s.toml --marker 5 --camera > out.txt 2>&1; then fail "--camera on a synthetic source"; fi
grep -q 'source is "synthetic"; use --synthetic' out.txt || fail "$(cat out.txt)"
echo "pen through the camera source: same tip and frame as the synthetic run"
