#!/usr/bin/env bash
# The Debian packages: built by cpack from this build tree, their contents and dependencies checked, then unpacked
# into an empty root and run from another folder: the installed program must find its data under ROOT/usr/share/arkin
# (not in this checkout) and write its outputs where it runs.
# Usage: package_test.sh BUILD_DIR WORK_DIR
set -uo pipefail
build=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

(cd "$build" && cpack -G DEB -B "$work/packages" > "$work/cpack.log" 2>&1) || { cat cpack.log; exit 1; }
deb() { ls "$work"/packages/"$1"_*.deb 2>/dev/null | head -1; }
for p in arkin arkin-arm arkin-data; do [ -n "$(deb $p)" ] || fail "no $p package"; done
[ $failures -eq 0 ] || exit 1

contents() { dpkg-deb -c "$(deb "$1")" | awk '{print $6}'; }
for f in ./usr/bin/arkin ./etc/arkin/scene.toml ./usr/lib/systemd/system/arkin.service; do
  contents arkin | grep -qx "$f" || fail "arkin lacks $f"
done
contents arkin-arm | grep -qx ./usr/bin/arkin-arm || fail "arkin-arm lacks /usr/bin/arkin-arm"
for f in scenes/demo.toml models/seed_arm.toml models/urdf/ur5/ur5.urdf scenes/patterns examples/arkin-arm.eds; do
  contents arkin-data | grep -q "^./usr/share/arkin/$f" || fail "arkin-data lacks /usr/share/arkin/$f"
done
contents arkin-data | grep -q '\.py$' && fail "arkin-data ships the model generator script"
dpkg-deb -f "$(deb arkin)" Depends | grep -q "arkin-data (= " || fail "arkin does not depend on arkin-data"
dpkg-deb -f "$(deb arkin)" Depends | grep -q "libopencv-core" || fail "arkin's shared-library dependencies missing"
[ "$(dpkg-deb -f "$(deb arkin-data)" Architecture)" = all ] || fail "arkin-data is not Architecture: all"
dpkg-deb -e "$(deb arkin)" control && grep -qx /etc/arkin/scene.toml control/conffiles || fail "/etc/arkin/scene.toml is not a conffile"
for key in "ExecStart=/usr/bin/arkin run --scene /etc/arkin/scene.toml" LimitRTPRIO= LimitMEMLOCK=infinity \
           CPUAffinity= Restart=on-failure KillSignal=SIGTERM StandardOutput=journal; do
  dpkg-deb --fsys-tarfile "$(deb arkin)" | tar -xO ./usr/lib/systemd/system/arkin.service | grep -q "^$key" ||
    fail "arkin.service lacks $key"
done

# Unpacked into an empty root and run from elsewhere.
root=$work/root
for p in arkin arkin-arm arkin-data; do dpkg -x "$(deb $p)" "$root"; done
mkdir -p elsewhere && cd elsewhere || exit 1
"$root/usr/bin/arkin" demo --frames 3 --lockstep --rt-priority 0 > demo.out 2>&1 || { fail "installed demo: exit $?"; cat demo.out; }
grep -q "^arkin: $root/usr/share/arkin/scenes/demo.toml" demo.out || { fail "installed demo did not read its own data"; head -3 demo.out; }
[ -s out/summary.json ] || fail "installed demo wrote no ./out/summary.json"
[ -e "$root/usr/share/arkin/out" ] && fail "installed demo wrote into share/arkin"
# The service's scene is valid (its /usr/share/arkin paths moved into the unpacked root).
sed "s#\"/usr/share/arkin/#\"$root/usr/share/arkin/#g; s#\"/var/lib/arkin/#\"$work/elsewhere/state/#g" \
  "$root/etc/arkin/scene.toml" > service_scene.toml
mkdir -p state
"$root/usr/bin/arkin" run --scene service_scene.toml --frames 3 --lockstep --rt-priority 0 > service.out 2>&1 ||
  { fail "the service's scene: exit $?"; tail -5 service.out; }
[ -s state/summary.json ] || fail "the service's scene wrote no summary"
"$root/usr/bin/arkin-arm" --help > /dev/null 2>&1 || fail "arkin-arm --help"

[ $failures -eq 0 ] || { echo "packages: $failures failure(s)"; exit 1; }
echo "ok: packages $(cd "$work/packages" && ls *.deb | tr '\n' ' ')"
