#!/bin/sh
# The board's initramfs /init (busybox-static): loads the modules that reach the root disk, mounts /dev/vda, then
#   arkin.mode=second-stage  runs debootstrap's second stage in a chroot (the first boot) and powers off;
#   otherwise                hands the root over to systemd.
export PATH=/bin
busybox mount -t proc proc /proc
busybox mount -t sysfs sys /sys
busybox mount -t devtmpfs dev /dev
for m in $(busybox cat /modules/load); do busybox insmod "/modules/$m" || echo "init: insmod $m failed"; done
i=0
while [ ! -b /dev/vda ] && [ $i -lt 100 ]; do busybox sleep 0.1; i=$((i + 1)); done
busybox mount -t ext4 /dev/vda /newroot || { echo "init: cannot mount /dev/vda"; busybox poweroff -f; }
mode=boot
for word in $(busybox cat /proc/cmdline); do
  case "$word" in arkin.mode=*) mode=${word#arkin.mode=} ;; esac
done
if [ "$mode" = second-stage ]; then
  for d in proc sys dev; do busybox mount --bind /$d /newroot/$d; done
  echo "init: debootstrap --second-stage"
  # No Debian initrd (this initramfs boots the board): update-initramfs under TCG is the slowest step of all.
  export INITRD=No
  if busybox chroot /newroot /debootstrap/debootstrap --second-stage; then
    busybox chroot /newroot /usr/bin/apt-get clean
    busybox mkdir -p /newroot/var/lib/arkin-board
    echo ok > /newroot/var/lib/arkin-board/second-stage.ok
    echo "init: second stage ok"
  else
    echo "init: second stage FAILED"
    busybox tail -n 30 /newroot/debootstrap/debootstrap.log
  fi
  for d in dev sys proc; do busybox umount /newroot/$d; done
  busybox sync
  busybox umount /newroot
  busybox poweroff -f
fi
busybox umount /proc /sys
busybox mount --move /dev /newroot/dev
exec busybox switch_root /newroot /sbin/init
