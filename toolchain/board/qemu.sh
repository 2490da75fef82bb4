#!/usr/bin/env bash
# Boots the emulated aarch64 board: qemu-system-aarch64 -M virt, cortex-a72, software emulation (TCG), the serial
# console on stdout. ROOT is /dev/vda; IO (optional) is /dev/vdb. MODE: boot (systemd) or second-stage.
# A boot that has not powered off after TIMEOUT s is killed (exit 124).
# usage: toolchain/board/qemu.sh BOARD_DIR ROOT.ext4 IO.ext4|"" MODE TIMEOUT [snapshot]
set -uo pipefail
dir=$1 root=$2 io=$3 mode=$4 limit=$5 snapshot=${6:-}
disks=(-drive "file=$root,if=none,id=root,format=raw${snapshot:+,snapshot=on}" -device virtio-blk-pci,drive=root)
[ -n "$io" ] && disks+=(-drive "file=$io,if=none,id=io,format=raw" -device virtio-blk-pci,drive=io)
exec timeout --foreground -k 10 "$limit" qemu-system-aarch64 -M virt -cpu cortex-a72 -m 2G -smp 2 \
  -accel tcg,thread=multi -nographic -no-reboot -nic none \
  -kernel "$dir/vmlinuz" -initrd "$dir/initrd.gz" \
  -append "console=ttyAMA0 panic=-1 arkin.mode=$mode" "${disks[@]}" < /dev/null
