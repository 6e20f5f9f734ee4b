# Shared by the tests that need a real Linux kernel this machine's kernel lacks (SocketCAN, V4L2):
# a Debian kernel booted under qemu (TCG, no KVM needed) from an initramfs with busybox, the kernel
# modules asked for (dependencies first) and the test's files. Sourced, not run:
#   source guest-vm.sh; vm_init WORK_DIR TAG
#   vm_host_tools; vm_kernel; vm_initrd_begin; vm_addmod MOD...; [vm_add_binary PATH...]
#   (write "$IR/init", using ${VM_MODULES[*]}); vm_boot MEM_MB SMP TIMEOUT_S MARKER
# WORK_DIR caches the kernel .deb and its extracted modules (CI: under the build dir).
# A test exits 77 (skipped, with the reason) only when qemu, busybox or the kernel cannot be had.

vm_init() {
    VM_WORK=${1:?vm_init WORK_DIR TAG}
    VM_TAG=${2:?vm_init WORK_DIR TAG}
    mkdir -p "$VM_WORK/cache"
}
vm_log() { echo "[$VM_TAG] $(date +%T) $*" >&2; }
vm_skip() { echo "SKIPPED: $*" >&2; exit 77; }

# qemu, busybox and cpio: installed when missing and allowed, else the test is skipped with the reason.
vm_host_tools() {
    local missing=""
    command -v qemu-system-x86_64 >/dev/null || missing="$missing qemu-system-x86"
    [ -x /bin/busybox ] && /bin/busybox --list 2>/dev/null | grep -qx insmod || missing="$missing busybox-static"
    command -v cpio >/dev/null || missing="$missing cpio"
    [ -z "$missing" ] && return 0
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        vm_log "installing:$missing"
        { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null; } \
            || vm_skip "could not install$missing (no network to the Debian mirrors?)"
    else
        vm_skip "needs$missing (install them: apt-get install$missing)"
    fi
}

# The package behind linux-image-amd64, downloaded once and cached: sets VMLINUZ, KVER, MODROOT.
vm_kernel() {
    local kpkg cached kdir deb
    kpkg=${KERNEL_PKG:-$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')}
    if [ -z "$kpkg" ]; then
        cached=$(ls -d "$VM_WORK"/cache/linux-image-*/ 2>/dev/null | head -1 || true)
        [ -n "$cached" ] && kpkg=$(basename "$cached") || vm_skip "cannot tell the kernel package (apt-cache depends linux-image-amd64 says nothing; run apt-get update)"
    fi
    kdir="$VM_WORK/cache/$kpkg"
    if [ ! -f "$kdir/.extracted" ]; then
        deb=$(ls "$VM_WORK/cache/${kpkg}"_*.deb 2>/dev/null | head -1 || true)
        if [ -z "$deb" ]; then
            vm_log "downloading $kpkg (cached in $VM_WORK/cache)"
            (cd "$VM_WORK/cache" && apt-get download -q "$kpkg" >/dev/null 2>&1) || vm_skip "apt-get download $kpkg failed (no network?)"
            deb=$(ls "$VM_WORK/cache/${kpkg}"_*.deb | head -1)
        fi
        rm -rf "$kdir"; dpkg -x "$deb" "$kdir"; touch "$kdir/.extracted"
    fi
    VMLINUZ=$(ls "$kdir"/boot/vmlinuz-* | head -1)
    KVER=${VMLINUZ##*/vmlinuz-}
    MODROOT="$kdir/lib/modules/$KVER"
}

# A fresh initramfs tree in $IR with busybox; VM_MODULES collects the modules in load order.
vm_initrd_begin() {
    IR="$VM_WORK/initrd"
    rm -rf "$IR"; mkdir -p "$IR"/{bin,proc,sys,dev,tmp,lib/modules}
    cp /bin/busybox "$IR/bin/busybox"
    VM_MODULES=()
    declare -gA VM_SEEN=()
}

# A kernel module and (first) everything it depends on, as its modinfo "depends=" says.
vm_addmod() {
    local name f dst deps d
    for name in "$@"; do
        name=${name//_/-}
        [ -n "${VM_SEEN[$name]:-}" ] && continue
        VM_SEEN[$name]=1
        f=$(find "$MODROOT/kernel" \( -name "$name.ko*" -o -name "${name//-/_}.ko*" \) | head -1)
        [ -n "$f" ] || { vm_log "module $name is not in the kernel package"; exit 1; }
        dst="$IR/lib/modules/$name.ko"
        case "$f" in *.xz) xz -dc "$f" >"$dst" ;; *.zst) zstd -qdc "$f" >"$dst" ;; *) cp "$f" "$dst" ;; esac
        deps=$(tr '\0' '\n' <"$dst" | sed -n 's/^depends=//p' | head -1 | tr ',' ' ')
        for d in $deps; do vm_addmod "$d"; done
        VM_MODULES+=("$name")
    done
}

# Dynamically linked host binaries with every shared library they load, at the same paths in the
# guest, so that RUNPATHs and the loader's built-in folders (/lib/x86_64-linux-gnu, ...) find them
# there too without an ld.so.cache.
vm_add_binary() {
    local b lib
    for b in "$@"; do
        cp -L --parents "$b" "$IR/"
        for lib in $(ldd "$b" | awk '/=> \//{print $3} /^\t\//{print $1}'); do
            [ -e "$IR$lib" ] || cp -L --parents "$lib" "$IR/"
        done
    done
}

# Packs $IR (uncompressed: unpacking gzip under TCG costs more than it saves) and boots it; the
# serial console goes to stdout and $VM_WORK/serial.log. Returns 0 when MARKER was printed.
vm_boot() {
    local mem=$1 smp=$2 timeout_s=$3 marker=$4 t0
    chmod +x "$IR/init"
    (cd "$IR" && find . | cpio -o -H newc --quiet) >"$VM_WORK/initrd.cpio"
    vm_log "booting $KVER, ${mem} MB, $smp CPU (initramfs $(du -m "$VM_WORK/initrd.cpio" | cut -f1) MB; modules: ${VM_MODULES[*]})"
    t0=$(date +%s)
    set +e
    timeout "$timeout_s" qemu-system-x86_64 -m "$mem" -smp "$smp" -nographic -no-reboot -net none \
        -kernel "$VMLINUZ" -initrd "$VM_WORK/initrd.cpio" -append 'console=ttyS0 panic=-1 quiet' </dev/null 2>&1 |
        tr -d '\r' | tee "$VM_WORK/serial.log"
    set -e
    vm_log "boot + test took $(($(date +%s) - t0)) s"
    grep -aq "$marker" "$VM_WORK/serial.log"
}
