#!/usr/bin/env bash
# The board packages of a cross build (the firmware build for arm64 / armhf): built by cpack, their architecture,
# dependencies and contents checked, the ELF machine of the programs, and the unpacked program run under qemu-user.
# Usage: cross_package_test.sh BUILD_DIR WORK_DIR DEB_ARCH ELF_MACHINE EMULATOR...
#   e.g. cross_package_test.sh build/aarch64 /tmp/w arm64 AArch64 qemu-aarch64-static -L /usr/aarch64-linux-gnu
set -uo pipefail
build=$(realpath "$1") work=$2 arch=$3 machine=$4
shift 4
emulator=("$@")
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

(cd "$build" && cpack -G DEB -B "$work/packages" > "$work/cpack.log" 2>&1) || { cat cpack.log; exit 1; }
deb() { ls "$work"/packages/"$1"_*.deb 2>/dev/null | head -1; }
[ -n "$(deb arkin)" ] && [ -n "$(deb arkin-arm)" ] && [ -n "$(deb arkin-data)" ] || { ls packages; exit 1; }
for p in arkin arkin-arm; do
  [ "$(dpkg-deb -f "$(deb $p)" Architecture)" = "$arch" ] || fail "$p is not Architecture: $arch"
  case "$(deb $p)" in *_"$arch".deb) ;; *) fail "$p file name lacks _$arch.deb" ;; esac
  dpkg-deb -f "$(deb $p)" Depends | grep -q "libc6" || fail "$p does not depend on libc6"
done
[ "$(dpkg-deb -f "$(deb arkin-data)" Architecture)" = all ] || fail "arkin-data is not Architecture: all"
dpkg-deb -f "$(deb arkin)" Depends | grep -q "arkin-data (= " || fail "arkin does not depend on arkin-data"
dpkg-deb -f "$(deb arkin)" Depends | grep -q "opencv" && fail "the firmware package depends on OpenCV"
contents() { dpkg-deb -c "$(deb "$1")" | awk '{print $6}'; }
for f in ./usr/bin/arkin ./etc/arkin/scene.toml ./usr/lib/systemd/system/arkin.service; do
  contents arkin | grep -qx "$f" || fail "arkin lacks $f"
done
dpkg-deb -e "$(deb arkin)" control && grep -qx /etc/arkin/scene.toml control/conffiles || fail "/etc/arkin/scene.toml is not a conffile"

root=$work/root
for p in arkin arkin-arm arkin-data; do dpkg -x "$(deb $p)" "$root"; done
for prog in arkin arkin-arm; do
  got=$(readelf -h "$root/usr/bin/$prog" | sed -n 's/^ *Machine: *//p')
  case "$got" in *"$machine"*) ;; *) fail "$prog is a '$got' program, not $machine" ;; esac
  needed=$(readelf -d "$root/usr/bin/$prog" | grep -c NEEDED)
  [ "$needed" -le 30 ] || fail "$prog needs $needed shared libraries (at most 30)"
done
mkdir -p elsewhere && cd elsewhere || exit 1
"${emulator[@]}" "$root/usr/bin/arkin" version > version.out 2>&1 || fail "arkin version under ${emulator[0]}"
grep -q "^build: firmware" version.out || { fail "not the firmware build"; cat version.out; }
"${emulator[@]}" "$root/usr/bin/arkin" demo --frames 3 --lockstep --rt-priority 0 --quiet > demo.out 2>&1 ||
  { fail "installed demo: exit $?"; cat demo.out; }
grep -q "^arkin: $root/usr/share/arkin/scenes/demo.toml" demo.out || { fail "installed demo did not read its own data"; head -3 demo.out; }
[ -s out/summary.json ] || fail "installed demo wrote no ./out/summary.json"

[ $failures -eq 0 ] || { echo "packages: $failures failure(s)"; exit 1; }
echo "ok: packages $(cd "$work/packages" && ls *.deb | tr '\n' ' ')"
