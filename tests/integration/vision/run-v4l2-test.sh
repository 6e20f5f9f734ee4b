#!/bin/bash
# The vision node against a real V4L2 device: a Debian kernel booted under qemu (TCG) with vivid,
# the kernel's virtual camera, runs armtrack-vision-node on /dev/video0 and armtrack-monitor beside
# it, on the guest's loopback. Checked on the host from the guest's console:
#   - frames flow: Detections at the camera rate reach the monitor, stamped on the wall clock: the
#     driver's CLOCK_MONOTONIC buffer time mapped to CLOCK_REALTIME puts the stamp within a few frames
#     of its receipt (unmapped, it would be off by the guest's whole uptime or epoch). vivid stamps a
#     frame with its ideal end time, up to about a frame period after it hands the frame over, so the
#     exposure-to-receipt latency here is a few tens of ms below zero; a real camera's is above it;
#   - the camera unplugged (vivid unbound) is reported and, once it is back (bound again), reopened,
#     and Detections flow again;
#   - SIGINT ends the node cleanly (exit 0).
#   run-v4l2-test.sh BIN_DIR CYCLONE_CONFIG WORK_DIR
# Exit: 0 pass, 1 fail, 77 skipped (qemu / busybox / kernel package cannot be had).
set -euo pipefail
BIN=${1:?usage: run-v4l2-test.sh BIN_DIR CYCLONE_CONFIG WORK_DIR}
CONFIG=${2:?usage: run-v4l2-test.sh BIN_DIR CYCLONE_CONFIG WORK_DIR}
WORK=${3:?usage: run-v4l2-test.sh BIN_DIR CYCLONE_CONFIG WORK_DIR}
BOOT_TIMEOUT=${V4L2_BOOT_TIMEOUT:-400}
BIN=$(cd "$BIN" && pwd)
source "$(dirname "$0")/../../vm/guest-vm.sh"
vm_init "$WORK" v4l2-test
vm_host_tools
vm_kernel

# A colour model, as a patient's calibration would save it (from a simulated session's samples).
SIM="$WORK/sim"
rm -rf "$SIM"
"$BIN/armtrack" sim --pattern circle --duration 1 --video -o "$SIM" >/dev/null
"$BIN/armtrack" track "$SIM/video.avi" --frames "$SIM/frames.csv" --colour-samples "$SIM/colour_samples.csv" \
    --save-model "$SIM/model.yaml" -o "$SIM/detections.csv" >/dev/null

vm_initrd_begin
vm_addmod vivid
vm_add_binary "$BIN/armtrack-vision-node" "$BIN/armtrack-monitor"
mkdir -p "$IR/out"  # the guest's logs (the initramfs is RAM; a tmpfs on /tmp would hide a build under /tmp)
cp "$CONFIG" "$IR/cyclonedds.xml"
cp "$SIM/model.yaml" "$IR/model.yaml"
# vivid: one device, a video capture node only, one webcam input.
cat >"$IR/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev 2>/dev/null
for m in ${VM_MODULES[*]}; do
  case \$m in vivid) args="n_devs=1 node_types=0x1 num_inputs=1 input_types=0x0" ;; *) args="" ;; esac
  insmod /lib/modules/\$m.ko \$args || echo "V4L2-INIT: insmod \$m failed"
done
ip link set lo up
for i in 1 2 3 4 5 6 7 8 9 10; do [ -e /dev/video0 ] && break; sleep 1; done
ls -l /dev/video0 || echo "V4L2-INIT: no /dev/video0"
export CYCLONEDDS_URI=file:///cyclonedds.xml HOME=/out
$BIN/armtrack-vision-node --device /dev/video0 --model /model.yaml --health-period 0.5 --reopen-delay 0.5 >/out/node.log 2>&1 &
node=\$!
$BIN/armtrack-monitor --duration 20 --interval 5 --json >/out/mon1.json 2>/out/mon1.err
echo "V4L2-STEP: unplug"
echo vivid.0 >/sys/bus/platform/drivers/vivid/unbind
sleep 4
echo "V4L2-STEP: plug back"
echo vivid.0 >/sys/bus/platform/drivers/vivid/bind
$BIN/armtrack-monitor --duration 20 --interval 5 --json >/out/mon2.json 2>/out/mon2.err
kill -INT \$node; wait \$node; echo "V4L2-NODE-EXIT: \$?"
echo "V4L2-LOG-BEGIN node"; cat /out/node.log; echo "V4L2-LOG-END"
echo "V4L2-LOG-BEGIN mon1"; tail -n 1 /out/mon1.json; cat /out/mon1.err; echo "V4L2-LOG-END"
echo "V4L2-LOG-BEGIN mon2"; tail -n 1 /out/mon2.json; cat /out/mon2.err; echo "V4L2-LOG-END"
echo "V4L2-DONE"
poweroff -f
INIT
vm_boot 2048 2 "$BOOT_TIMEOUT" 'V4L2-DONE' || { vm_log "FAIL: the guest did not finish (serial console in $WORK/serial.log)"; exit 1; }

# ---- the verdict, from the console
LOG="$WORK/serial.log"
section() { awk -v s="V4L2-LOG-BEGIN $1" '$0==s{on=1;next} /^V4L2-LOG-END/{on=0} on' "$LOG"; }
fail=0
check() { if eval "$2"; then vm_log "ok: $1"; else vm_log "FAIL: $1"; fail=1; fi; }
# The monitor's last report: the Detection writer's sample count and latency (exposure -> receipt).
field() { section "$1" | grep -o '{"topic":"detection"[^}]*}' | head -1 | grep -o "\"$2\":[-0-9.e]*" | cut -d: -f2; }
n1=$(field mon1 samples); n2=$(field mon2 samples)
l1=$(field mon1 latency_p50_us); l2=$(field mon2 latency_p50_us)
vm_log "before the unplug: ${n1:-no} detections, latency p50 ${l1:-?} us; after it: ${n2:-no} detections, latency p50 ${l2:-?} us"
opens=$(section node | grep -c '/dev/video0 open$' || true)
check "the camera was opened, and opened again after it came back (opens: $opens)" '[ "$opens" -ge 2 ]'
lost=$(section node | grep -c '/dev/video0 disconnected, reopening' || true)
check "the unplug was reported, once (not again at SIGINT): $lost" '[ "$lost" -eq 1 ]'
check "the unplugged camera was explained in plain words" \
    'section node | grep -q "there is no camera at /dev/video0 (is it plugged in?"'
check "detections reached the monitor before the unplug" '[ "${n1:-0}" -ge 20 ]'
check "detections reached the monitor after the camera came back" '[ "${n2:-0}" -ge 20 ]'
check "exposure times are on the wall clock: |latency p50| < 0.5 s" \
    'awk -v a="${l1:-x}" -v b="${l2:-x}" "BEGIN{exit !(a!=\"x\" && b!=\"x\" && a*a<0.25e12 && b*b<0.25e12)}"'
check "the node ended cleanly on SIGINT" 'grep -aq "V4L2-NODE-EXIT: 0" "$LOG"'
[ $fail = 0 ] && { vm_log PASS; exit 0; }
vm_log "FAIL (serial console in $LOG)"
exit 1
