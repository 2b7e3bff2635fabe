#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# Boot Debian's stock kernel under QEMU (software emulation) and run COMMAND
# in the guest, chrooted into the host's / (shared read-only over 9p) with the
# guest's own /proc, /sys, /dev and an empty /tmp and /run.  The exit status is
# COMMAND's, as the guest reports it on the serial console.  Every variable
# ACCELCAL_* of the caller's environment is passed to COMMAND.
#
# usage: run-rig.sh [--work DIR] [--name NAME] [--timeout SECONDS] [--cpus N] [--memory MB] [--accel tcg|auto] [--init FILE [--module M]...] [--disk IMAGE] [--append ARGS] -- COMMAND [ARG...]
#
# DIR (default ~/.cache/accelcal-kernel-rig) caches the vmlinux and the
# initramfs and keeps the console log NAME.log.  Exit status 77 (skip) only when QEMU or
# the Debian kernel are missing.
#
# The system rig (tests/system/run-system.sh) boots systemd with these: its
# own initramfs /init (--init) with more modules (--module), a disk
# (--disk, virtio-blk /dev/vda), kernel arguments (--append), and KVM when
# it works here (--accel auto: a short probe boot, its answer cached in DIR).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=${XDG_CACHE_HOME:-$HOME/.cache}/accelcal-kernel-rig
name=job
timeout=150
cpus=1
memory=768
accel=tcg
init=$here/guest-init.sh
modules=()
disk=
append=

usage() { sed -n 's/^# usage: //p' "$0" >&2; exit 2; }
while [ $# -gt 0 ]; do
    case "$1" in
    --work) work=$2; shift 2 ;;
    --name) name=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --memory) memory=$2; shift 2 ;;
    --accel) accel=$2; shift 2 ;;
    --init) init=$(realpath "$2"); shift 2 ;;
    --module) modules+=("$2"); shift 2 ;;
    --disk) disk=$(realpath "$2"); shift 2 ;;
    --append) append=$2; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
    esac
done
[ $# -gt 0 ] || usage

skip() {
    echo "kernel rig: SKIPPED, $*" >&2
    exit 77
}
command -v qemu-system-x86_64 >/dev/null ||
    skip "qemu-system-x86_64 is not installed (apt-get install qemu-system-x86)"
version=$("$here/kernel-version.sh") ||
    skip "no bootable Debian kernel (apt-get install linux-image-amd64 linux-headers-amd64)"
# The meson tests pass the chip module's path; a build configured before
# the kernel headers were installed has none (and must be reconfigured).
if [ -n "${ACCELCAL_BUILD_DIR:-}" ] && [ -z "${ACCELCAL_CHIP_MODULE:-}" ]; then
    echo "kernel rig: the emulated chip module was not built: $ACCELCAL_BUILD_DIR was" \
        "configured before the kernel headers were installed; run" \
        "'meson setup --reconfigure $ACCELCAL_BUILD_DIR'" >&2
    exit 1
fi

mkdir -p "$work"
work=$(cd "$work" && pwd)

# Shared by concurrent runs: prepare the boot files under a lock.
vmlinux=$work/vmlinux-$version
probe_initramfs=$work/initramfs-$version.cpio
initramfs=$work/initramfs-$version-$(basename "$init" .sh).cpio
[ "$init" != "$here/guest-init.sh" ] || initramfs=$probe_initramfs
make_initramfs() {  # make_initramfs OUTPUT INIT [MODULE...]
    if [ ! "$1" -nt "$2" ] || [ ! "$1" -nt "$here/make-initramfs.sh" ]; then
        "$here/make-initramfs.sh" "$version" "$@"
    fi
}
(
    flock 9
    if [ ! "$vmlinux" -nt "/boot/vmlinuz-$version" ]; then
        python3 "$here/extract-vmlinux.py" "/boot/vmlinuz-$version" "$vmlinux"
    fi
    make_initramfs "$initramfs" "$init" "${modules[@]}"
    [ "$accel" != auto ] || make_initramfs "$probe_initramfs" "$here/guest-init.sh"
) 9>"$work/.lock"

# --accel auto: KVM if a guest boots under it here, else TCG.  /dev/kvm may
# open and still not run a stock kernel (kvm-pvm hangs it before its first
# console line), so a 15 s boot of the kernel rig's initramfs with a job
# that only exits decides, once per work directory and kernel.
kvm_works() {
    local probe=$work/kvm-probe
    [ -r /dev/kvm ] && [ -w /dev/kvm ] || return 1
    echo 'exit 0' >"$probe.job"
    timeout -k 2 15 qemu-system-x86_64 -nodefaults -no-user-config -machine pc,accel=kvm \
        -m 256 -display none -serial stdio -no-reboot -kernel "$vmlinux" -initrd "$probe_initramfs" \
        -append "console=ttyS0 quiet panic=-1 8250.nr_uarts=1 accelcal.job=$probe.job" \
        -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
        </dev/null 2>&1 | tr -d '\r' | grep -qx 'ACCELCAL-RIG: exit 0'
}
if [ "$accel" = auto ]; then
    (
        flock 9
        if [ ! -s "$work/accel-$version" ]; then
            if kvm_works; then echo kvm; else echo tcg; fi >"$work/accel-$version"
        fi
    ) 9>"$work/.lock"
    accel=$(cat "$work/accel-$version")
    echo "run-rig: accelerator $accel (KVM probe cached in $work/accel-$version)" >&2
fi

job=$work/$name.job
log=$work/$name.log
{
    echo "# Written by run-rig.sh; run in the guest by guest-init.sh."
    printf 'cd %q || exit 1\n' "$PWD"
    env | sed -n 's/^\(ACCELCAL_[A-Za-z0-9_]*\)=.*/\1/p' | while read -r var; do
        printf 'export %s=%q\n' "$var" "${!var}"
    done
    # The sanitizers' options, so that a sanitized daemon in the guest stops
    # at its first report as it does on the host (scripts/sanitize.sh), less
    # their log_path: the host's / is read-only there, and the report goes to
    # the console, which is the test's output.
    for var in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS; do
        [ -n "${!var:-}" ] || continue
        printf 'export %s=%q\n' "$var" "$(echo "${!var}" | sed 's/\(^\|:\)log_path=[^:]*//; s/^://')"
    done
    printf 'exec'
    printf ' %q' "$@"
    printf '\n'
} >"$job"

# The guest mounts fresh tmpfs on /tmp and /run.  Host paths the job needs
# that live there (a clone or build directory under /tmp, as CI may use) are
# bound back in by guest-init.sh from the command line's accelcal.keep=.
keep=
for path in "$work" "$PWD" "$here" $(env | sed -n 's/^ACCELCAL_[A-Za-z0-9_]*=\(\/.*\)/\1/p'); do
    [ -f "$path" ] && path=$(dirname "$path")
    [ -d "$path" ] || continue
    path=$(cd "$path" && pwd -P)
    case "$path" in
    /tmp/* | /run/*) ;;
    *) continue ;;
    esac
    case "$path" in
    *[[:space:]:]*) echo "run-rig: cannot share $path (blank or ':' in it) with the guest" >&2; exit 2 ;;
    esac
    case ":$keep:" in *":$path:"*) ;; *) keep=${keep:+$keep:}$path ;; esac
done

# -nodefaults: no VGA, NIC or floppy to probe.  PVH entry of the ELF vmlinux.
# 8250.nr_uarts=1 and the i8042 options skip probing absent hardware.
started=$(date +%s.%N)
rc=0
timeout -k 5 "$timeout" qemu-system-x86_64 \
    -nodefaults -no-user-config -machine "pc,accel=$accel" -m "$memory" -smp "$cpus" \
    -display none -serial stdio -no-reboot \
    -kernel "$vmlinux" -initrd "$initramfs" \
    -append "console=ttyS0 quiet panic=-1 8250.nr_uarts=1 i8042.noaux i8042.nokbd accelcal.job=$job${keep:+ accelcal.keep=$keep}${append:+ $append}" \
    -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
    ${disk:+-drive "file=$disk,if=virtio,format=raw,cache=unsafe"} \
    </dev/null 2>&1 | tr -d '\r' | tee "$log" || rc=$?
elapsed=$(echo "$(date +%s.%N) - $started" | bc)

status=$(sed -n 's/^ACCELCAL-RIG: exit \([0-9]*\)$/\1/p' "$log" | tail -n 1)
if [ -z "$status" ]; then
    if [ "$rc" = 124 ]; then
        echo "kernel rig: FAILED, the guest did not finish within ${timeout}s" >&2
    else
        echo "kernel rig: FAILED, the guest reported no result (QEMU status $rc)" >&2
    fi
    exit 1
fi
printf 'kernel rig: guest exit %s after %.1fs (kernel %s, log %s)\n' \
    "$status" "$elapsed" "$version" "$log" >&2
exit "$status"
