#!/bin/bash
# Boots a Debian kernel with vcan under qemu (TCG, no KVM needed) and runs a statically linked test
# binary in it; passes when the guest prints "VCAN-RESULT: PASS".
#   run-vcan-test.sh GUEST_BINARY WORK_DIR [GUEST_ARGS...]
# WORK_DIR caches the kernel .deb and its extracted modules (CI: under the build dir).
# Exit: 0 pass, 1 fail, 77 skipped (qemu / busybox / kernel package cannot be had).
set -euo pipefail
GUEST=${1:?usage: run-vcan-test.sh GUEST_BINARY WORK_DIR}
WORK=${2:?usage: run-vcan-test.sh GUEST_BINARY WORK_DIR}
shift 2
GUEST_ARGS=${*:-vcan0}
BOOT_TIMEOUT=${VCAN_BOOT_TIMEOUT:-240}
source "$(dirname "$0")/../../vm/guest-vm.sh"
vm_init "$WORK" vcan-test
vm_host_tools
file "$GUEST" 2>/dev/null | grep -q 'statically linked' || vm_log "warning: $GUEST may not be statically linked"
vm_kernel

# ---- initramfs: busybox, the CAN modules with their dependencies, the test
vm_initrd_begin
vm_addmod can-dev vcan can can-raw
cp "$GUEST" "$IR/guest"; chmod +x "$IR/guest"
cat >"$IR/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev 2>/dev/null
ok=1
for m in ${VM_MODULES[*]}; do insmod /lib/modules/\$m.ko || { echo "VCAN-INIT: insmod \$m failed"; ok=0; }; done
ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 && ip link set up vcan0 || { echo "VCAN-INIT: vcan0 setup failed"; ok=0; }
/guest $GUEST_ARGS; rc=\$?
echo "VCAN-INIT: guest exit code \$rc"
if [ \$ok = 1 ] && [ \$rc = 0 ]; then echo "VCAN-RESULT: PASS"; else echo "VCAN-RESULT: FAIL"; fi
poweroff -f
INIT
vm_boot 512 1 "$BOOT_TIMEOUT" 'VCAN-RESULT: PASS' && { vm_log PASS; exit 0; }
vm_log "FAIL (serial console in $WORK/serial.log)"
exit 1
