#!/usr/bin/env bash
# The emulated aarch64 board's disk: Debian's arm64 kernel, a small initramfs and a debootstrap root file system,
# cached in BOARD_DIR (default build/board) so that only the first `make board-test` pays for it.
#   BOARD_DIR/vmlinuz        Debian's linux-image-arm64 kernel
#   BOARD_DIR/initrd.gz      busybox-static (arm64) + the modules that reach the root disk (virtio-pci, virtio-blk,
#                            ext4); its /init (init.sh) mounts /dev/vda and either runs debootstrap's second stage in
#                            a chroot (arkin.mode=second-stage) or hands over to systemd (switch_root /sbin/init)
#   BOARD_DIR/rootfs.ext4    bookworm arm64, second stage done, with arkin-board-guest.service (runs guest.sh from
#                            the disk labelled arkin-io, then powers off)
# This host has no binfmt_misc: the foreign first stage runs here, the second stage inside the VM on its first boot
# (qemu-system-aarch64, TCG). The root file system is rebuilt when its recipe below changes (rootfs.stamp), the
# initramfs when init.sh does (initrd.stamp); the guest unit is written into the image on every call (debugfs).
# usage: toolchain/board/build-rootfs.sh [BOARD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mkdir -p "${1:-build/board}" && cd "${1:-build/board}" && pwd)
suite=${BOARD_SUITE:-bookworm}
mirror=${BOARD_MIRROR:-http://deb.debian.org/debian}
include=linux-image-arm64,kmod,iproute2,systemd-sysv,udev,busybox-static
rootfs=$dir/rootfs
key=$(echo "rootfs-1 $suite minbase $include" | sha256sum | cut -c1-16)
t0=$SECONDS

# The guest unit, into the image (no mount: debugfs), and the initramfs when init.sh changed.
install_unit() {
  printf 'rm %s\nwrite %s %s\n' /etc/systemd/system/arkin-board-guest.service "$here/arkin-board-guest.service" \
    /etc/systemd/system/arkin-board-guest.service | debugfs -w -f - "$1" > /dev/null 2>&1
  debugfs -R "cat /etc/systemd/system/arkin-board-guest.service" "$1" 2> /dev/null |
    cmp -s - "$here/arkin-board-guest.service"
}
make_initrd() {
  local ikey
  ikey=$(sha256sum < "$here/init.sh" | cut -c1-16)
  if [ -f "$dir/initrd.stamp" ] && [ "$(cat "$dir/initrd.stamp")" = "$ikey" ] && [ -f "$dir/initrd.gz" ] &&
    [ -f "$dir/vmlinuz" ]; then
    return 0
  fi
  local archives=$rootfs/var/cache/apt/archives kdeb bdeb kver ird=$dir/initrd
  kdeb=$(ls "$archives"/linux-image-[0-9]*-arm64_*.deb | head -n 1)
  bdeb=$(ls "$archives"/busybox-static_*.deb | head -n 1)
  rm -rf "$dir/kernel" "$dir/busybox" "$ird"
  dpkg-deb -x "$kdeb" "$dir/kernel"
  dpkg-deb -x "$bdeb" "$dir/busybox"
  kver=$(ls "$dir/kernel/lib/modules")
  cp "$dir/kernel/boot/vmlinuz-$kver" "$dir/vmlinuz"
  depmod -b "$dir/kernel" "$kver"
  mkdir -p "$ird"/{bin,dev,proc,sys,newroot,modules}
  cp "$dir/busybox/bin/busybox" "$ird/bin/busybox"
  ln -s busybox "$ird/bin/sh"
  : > "$ird/modules/load"
  for m in virtio_pci virtio_blk ext4 crc32c_generic; do
    modprobe -d "$dir/kernel" -S "$kver" --show-depends "$m" | sed -n 's/^insmod \([^ ]*\).*/\1/p'
  done | awk '!seen[$0]++' | while read -r ko; do
    cp "$ko" "$ird/modules/"
    basename "$ko" >> "$ird/modules/load"
  done
  cp "$here/init.sh" "$ird/init"
  chmod 755 "$ird/init"
  (cd "$ird" && find . | cpio -o -H newc --quiet | gzip -9) > "$dir/initrd.gz"
  echo "$ikey" > "$dir/initrd.stamp"
  echo "board: kernel $kver, initramfs $(stat -c %s "$dir/initrd.gz") B ($(wc -l < "$ird/modules/load") modules)"
}

if [ -f "$dir/rootfs.stamp" ] && [ "$(cat "$dir/rootfs.stamp")" = "$key" ] && [ -f "$dir/rootfs.ext4" ] &&
  [ -d "$rootfs/var/cache/apt/archives" ]; then
  make_initrd
  install_unit "$dir/rootfs.ext4" || { echo "board: could not write the guest unit into $dir/rootfs.ext4"; exit 1; }
  echo "board: cached rootfs ($dir/rootfs.ext4, $key)"
  exit 0
fi
rm -f "$dir/rootfs.stamp"

# ---- 1. debootstrap, first stage (download and unpack; nothing runs).
if [ ! -f "$dir/first-stage.done" ]; then
  rm -rf "$rootfs"
  echo "board: debootstrap --foreign --arch=arm64 $suite (log: $dir/debootstrap.log)"
  debootstrap --foreign --arch=arm64 --variant=minbase \
    --include="$include" \
    "$suite" "$rootfs" "$mirror" > "$dir/debootstrap.log" 2>&1 || {
    tail -n 20 "$dir/debootstrap.log"
    exit 1
  }
  touch "$dir/first-stage.done"
fi
echo "board: first stage done ($((SECONDS - t0)) s)"

# ---- 2. The kernel and the initramfs, from the downloaded packages (the first stage unpacks neither).
make_initrd

# ---- 3. What the root file system needs beyond debootstrap: fstab, a name, the guest unit.
echo "/dev/vda / ext4 defaults 0 1" > "$rootfs/etc/fstab"
echo "LABEL=arkin-io /mnt/io ext4 defaults,nofail 0 0" >> "$rootfs/etc/fstab"
mkdir -p "$rootfs/mnt/io"
echo arkin-board > "$rootfs/etc/hostname"
mkdir -p "$rootfs/etc/systemd/system/multi-user.target.wants"
ln -sf ../arkin-board-guest.service "$rootfs/etc/systemd/system/multi-user.target.wants/arkin-board-guest.service"
# No login prompt on the console the harness reads.
ln -sf /dev/null "$rootfs/etc/systemd/system/serial-getty@ttyAMA0.service"
ln -sf /dev/null "$rootfs/etc/systemd/system/getty@tty1.service"

# ---- 4. The image (no loop mount: mkfs.ext4 -d), then the second stage inside the VM.
rm -f "$dir/rootfs-stage1.ext4"
mkfs.ext4 -q -F -L arkin-root -d "$rootfs" "$dir/rootfs-stage1.ext4" 3G
echo "board: second stage inside qemu-system-aarch64 (log: $dir/second-stage.log)"
t1=$SECONDS
"$here/qemu.sh" "$dir" "$dir/rootfs-stage1.ext4" "" second-stage 7200 > "$dir/second-stage.log" 2>&1 || true
if ! debugfs -R "cat /var/lib/arkin-board/second-stage.ok" "$dir/rootfs-stage1.ext4" 2> /dev/null | grep -q ok; then
  echo "board: the second stage failed; the end of its log:"
  tail -n 40 "$dir/second-stage.log"
  exit 1
fi
echo "board: second stage done ($((SECONDS - t1)) s)"
install_unit "$dir/rootfs-stage1.ext4" || { echo "board: could not write the guest unit"; exit 1; }
mv "$dir/rootfs-stage1.ext4" "$dir/rootfs.ext4"
echo "$key" > "$dir/rootfs.stamp"
echo "board: rootfs built in $((SECONDS - t0)) s: $dir/rootfs.ext4"
