#!/usr/bin/env bash
# Grade the hostile resource submissions on a real cgroup v2 host: a small Debian VM booted with
# the unified hierarchy only (cgroup_no_v1=all).
#
#   sudo tests/hosts/cgroup2_vm.sh [VM_DIR]      (by hand, as root; never by CI)
#
# On this host first (tests/hosts/hostile_batch.py): lesson 1 is released, the honest and the
# hostile memory, fork, /dev/shm and disk submissions are built from that release, and the
# reference cache (the solution's answers, its locked cells' time limits) is filled by grading
# the honest one here; the VM gets copies and only grades.
#
# The VM runs no systemd: its PID 1 is tests/hosts/vm_init.sh, which mounts /proc, /sys, /dev,
# /dev/shm, /tmp and the cgroup2 hierarchy, enables memory, pids and cpu for the root's children
# and delegates a cgroup to uid 1001 by hand, as systemd's Delegate=yes does (a directory whose
# cgroup.procs, cgroup.threads and cgroup.subtree_control that user owns). It prints
# 'rootlocus-grader doctor' three ways and grades the whole batch through the command line as
# root (alone in a cgroup of its own), as uid 1001 in the delegated cgroup behind a wrapper
# shell that stays in that cgroup while the grader runs, and as the same user in a cgroup it
# may not write (rlimits and tmpfs caps only); each run is watched from outside the sandbox
# (tests/hosts/watch.py: every submission cgroup's peak memory and processes, OOM kills, the
# VM's /dev/shm and MemAvailable) and summed up from its results (tests/hosts/summary.py).
# Then the tests RLG_VM_TESTS names (default tests/adversarial/test_limits.py; empty: none) run
# as root with CI=true (their own time limits are not stretched: test_unprivileged.py's grading
# limits are too short for an emulated VM).
# Every step is stamped with the VM's uptime; everything the VM prints is in VM_DIR/console.log
# and its '=== ' sections are printed at the end.
#
# The worktree (with its .venv, bytecode compiled here) and the Python installation the .venv
# was made from are copied into the VM's disk image at their own paths: the VM has no network
# and no shared file system (9p costs a round trip per stat and open, and under emulation that
# made every import minutes long).
#
# RLG_VM_ACCEL=tcg emulates the CPU where KVM cannot run the guest: on a host whose KVM is PVM
# (kvm_pvm, no VMX/SVM, as when this host is itself a VM) only a PVM-enabled guest kernel runs
# natively and Debian's kernel crawls through the decompressor. Emulation is many times slower,
# so the grader's own waits (kernel start, zygote, judging budget) and the time limits are
# multiplied by a factor measured in the VM: Python's import time of the kit's libraries there
# over the same on this host (tests/hosts/slow_grader.py; RLG_VM_SLOWDOWN=N sets it), times
# the number of graders run at once.
# RLG_VM_GRADERS (default 'root delegated plain') picks the grading runs, an empty one only
# measures and runs doctor; RLG_VM_PARALLEL=1 (default) runs them at once, each on its own
# virtual CPU (RLG_VM_SMP, default 2); RLG_BACKEND=fresh grades with the bubblewrap backend
# instead of the fork server; RLG_VM_MINUTES (default 180) bounds the VM's life;
# RLG_VM_BATCH=keep grades the batch already in VM_DIR instead of building it again;
# RLG_VM_SUBS picks the submissions (default 'disk fork honest memory shm'); RLG_VM_DOCTOR=0
# skips doctor; every RLG_VM_PS_SECONDS (default 300; 0: never) the VM prints the grader's
# processes and each submission cgroup's tasks and memory.
#
# Needs Debian's qemu-system-x86, mmdebstrap and e2fsprogs (apt-get install qemu-system-x86
# mmdebstrap e2fsprogs) and /dev/kvm unless emulated; the root file system is built from
# Debian's packages (bookworm, with Debian's kernel) once and kept in VM_DIR (default
# /var/tmp/rlg-vm) with the batch.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
vm=${1:-/var/tmp/rlg-vm}
python_home=$(sed -n 's/^home = //p' "$repo/.venv/pyvenv.cfg")
python_base=$(dirname "$python_home")
python_lib=$(cd "$python_base/lib" && ls -d python3.* | head -1)
[ "${RLG_VM_ACCEL:-kvm}" != kvm ] || [ -e /dev/kvm ] || { echo "cgroup2_vm: /dev/kvm is missing (RLG_VM_ACCEL=tcg emulates)"; exit 1; }
[ -x "$repo/.venv/bin/python" ] || { echo "cgroup2_vm: run 'python3 kit.py test' once first"; exit 1; }
for tool in qemu-system-x86_64 mmdebstrap mkfs.ext4; do
    command -v "$tool" >/dev/null || { echo "cgroup2_vm: $tool is missing"; exit 1; }
done
mkdir -p "$vm"

if [ ! -x "$vm/rootfs/usr/bin/bwrap" ]; then
    rm -rf "$vm/rootfs"
    mmdebstrap --variant=minbase \
        --include=systemd,systemd-sysv,udev,dbus,libpam-systemd,linux-image-amd64,initramfs-tools,python3,bubblewrap,procps,util-linux,passwd,kmod,login \
        bookworm "$vm/rootfs"
fi

root=$vm/rootfs
# the batch is released and its references computed here, on this host; the VM only grades
if [ "${RLG_VM_BATCH:-}" = keep ] && [ -d "$vm/batch/subs" ]; then
    echo "cgroup2_vm: grading the batch built on $(date -r "$vm/batch/subs" -u '+%F %T') (RLG_VM_BATCH=keep)"
else
    echo "cgroup2_vm: building the batch on this host (log: $vm/batch.log)"
    "$repo/.venv/bin/python" "$repo/tests/hosts/hostile_batch.py" "$vm/batch" > "$vm/batch.log" 2>&1 \
        || { tail -20 "$vm/batch.log"; echo "cgroup2_vm: building the batch failed"; exit 1; }
fi
host_imports=$("$repo/.venv/bin/python" "$repo/tests/hosts/slow_grader.py" measure)
echo "cgroup2_vm: importing the kit's libraries takes $host_imports s here"
rm -rf "$root/srv/rlg"
mkdir -p "$root/srv/rlg/subs"
for stem in ${RLG_VM_SUBS:-disk fork honest memory shm}; do
    cp "$vm/batch/subs/$stem.ipynb" "$root/srv/rlg/subs/"
done
for who in root delegated plain; do
    mkdir -p -m 0700 "$root/srv/rlg/out-$who/.private"
    cp "$vm"/batch/seed/.private/references-*.json "$root/srv/rlg/out-$who/.private/"
done
chown -R 1001:1001 "$root/srv/rlg/subs" "$root/srv/rlg/out-delegated" "$root/srv/rlg/out-plain"

# the worktree, its .venv and the base Python, copied at their own paths
rm -rf "${root:?}$repo" "${root:?}$python_base"
mkdir -p "$root$repo" "$root$python_base"
tar -C "$repo" --exclude=./.git --exclude=./out --exclude=./.venv-lab --exclude=.pytest_cache -cf - . | tar -C "$root$repo" -xf -
tar -C "$python_base" --exclude="./lib/$python_lib/site-packages/*" --exclude="./lib/$python_lib/test" \
    -cf - . | tar -C "$root$python_base" -xf -
"$repo/.venv/bin/python" -m compileall -q -j 2 -s "$root" "$root$repo/lib" "$root$repo/autograder" "$root$repo/tests" >/dev/null
chmod 0755 "$root/root"                       # the Python may live under /root
chroot "$root" sh -c 'id student >/dev/null 2>&1 || useradd --uid 1001 --create-home student'
echo rlg-vm > "$root/etc/hostname"
printf '127.0.0.1 localhost\n127.0.1.1 rlg-vm\n::1 localhost ip6-localhost ip6-loopback\n' > "$root/etc/hosts"
echo "/dev/vda / ext4 rw 0 1" > "$root/etc/fstab"

install -m 0755 "$repo/tests/hosts/vm_init.sh" "$root/usr/local/sbin/rlg-init"
cat > "$root/etc/rlg-vm.env" <<EOF
RLG_REPO=$repo
RLG_BACKEND=${RLG_BACKEND:-fork}
RLG_VM_GRADERS="${RLG_VM_GRADERS-root delegated plain}"
RLG_VM_PARALLEL=${RLG_VM_PARALLEL:-1}
RLG_VM_TESTS="${RLG_VM_TESTS-tests/adversarial/test_limits.py}"
RLG_HOST_IMPORT_SECONDS=$host_imports
RLG_VM_SLOWDOWN=${RLG_VM_SLOWDOWN:-}
RLG_VM_DOCTOR=${RLG_VM_DOCTOR:-1}
RLG_VM_PS_SECONDS=${RLG_VM_PS_SECONDS:-300}
EOF

kernel=$(ls "$root"/boot/vmlinuz-* | sort | tail -1)
initrd=$(ls "$root"/boot/initrd.img-* | sort | tail -1)
rm -f "$vm/disk.img"
mkfs.ext4 -q -F -L rlg-root -d "$root" "$vm/disk.img" 8G
echo "cgroup2_vm: $(date -u +%T) booting $(basename "$kernel") (log: $vm/console.log)"
case ${RLG_VM_ACCEL:-kvm} in
    kvm) accel=(-enable-kvm -cpu host) ;;
    *) accel=(-accel tcg,thread=multi -cpu max) ;;     # where nested KVM does not boot a kernel
esac
timeout "${RLG_VM_MINUTES:-180}m" qemu-system-x86_64 "${accel[@]}" -smp "${RLG_VM_SMP:-2}" -m 8192 \
    -nographic -no-reboot -nic none -kernel "$kernel" -initrd "$initrd" \
    -append "root=/dev/vda rw console=ttyS0 quiet panic=1 init=/usr/local/sbin/rlg-init cgroup_no_v1=all" \
    -drive file="$vm/disk.img",format=raw,if=virtio \
    > "$vm/console.log" 2>&1 < /dev/null || true
echo "cgroup2_vm: $(date -u +%T) the VM has stopped"
sed -n '/^=== /,$p' "$vm/console.log" | grep -v '^\[' || true
