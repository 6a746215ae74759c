#!/usr/bin/env bash
# Grade the hostile resource submissions on a real cgroup v2 host: a small Debian VM booted with
# the unified hierarchy only (systemd.unified_cgroup_hierarchy=1 cgroup_no_v1=all).
#
#   sudo tests/hosts/cgroup2_vm.sh [VM_DIR]      (by hand, as root; never by CI)
#
# On this host first (tests/hosts/hostile_batch.py): lesson 1 is released, the honest and the
# hostile memory, fork, /dev/shm and disk submissions are built from that release, and the
# reference cache (the solution's answers, its locked cells' time limits) is filled by grading
# the honest one here; the VM gets copies and only grades. In the VM it prints 'rootlocus-grader
# doctor' three ways; optionally runs test_limits.py (fork bomb, OOM, the wrapper, cpu.max,
# stale cgroups) as root and as an ordinary user (uid 1001) in a cgroup delegated to it
# (systemd-run --uid -p Delegate=yes); then grades the whole batch through the command line as
# root, as that delegated user and as the same user with nothing delegated (rlimits and tmpfs
# caps only), each run watched from outside the sandbox (tests/hosts/watch.py: every
# submission cgroup's peak memory and processes, OOM kills, the VM's /dev/shm and MemAvailable)
# and summed up from its results (tests/hosts/summary.py). Everything the VM prints is in
# VM_DIR/console.log; its '=== ' sections are printed at the end.
#
# RLG_VM_ACCEL=tcg emulates the CPU where KVM cannot run the guest: on a host whose KVM is PVM
# (kvm_pvm, no VMX/SVM, as when this host is itself a VM) only a PVM-enabled guest kernel runs
# natively and Debian's kernel crawls through the decompressor. Emulation is many times slower,
# so the grader's own waits (kernel start, zygote, judging budget) and the time limits are
# multiplied by a factor measured in the VM: Python's import time of the kit's libraries there
# over the same on this host (tests/hosts/slow_grader.py; RLG_VM_SLOWDOWN=N sets it).
# RLG_BACKEND=fresh grades with the bubblewrap backend instead of the fork server;
# RLG_VM_GRADERS (default 'root delegated plain') picks the grading runs; RLG_VM_LIMIT_TESTS=0
# skips test_limits.py.
#
# Needs Debian's qemu-system-x86, mmdebstrap and e2fsprogs (apt-get install qemu-system-x86
# mmdebstrap e2fsprogs) and /dev/kvm unless emulated; the root file system is built from
# Debian's packages (bookworm, with Debian's kernel) once and kept in VM_DIR (default
# /var/tmp/rlg-vm) with the batch. The VM has no network: the kit's worktree (with its .venv)
# and the Python installation the .venv was made from are shared into it read-only at their
# own paths (9p).
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
vm=${1:-/var/tmp/rlg-vm}
python_home=$(sed -n 's/^home = //p' "$repo/.venv/pyvenv.cfg")
python_base=$(dirname "$python_home")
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
echo "cgroup2_vm: building the batch on this host (log: $vm/batch.log)"
"$repo/.venv/bin/python" "$repo/tests/hosts/hostile_batch.py" "$vm/batch" > "$vm/batch.log" 2>&1 \
    || { tail -20 "$vm/batch.log"; echo "cgroup2_vm: building the batch failed"; exit 1; }
host_imports=$("$repo/.venv/bin/python" "$repo/tests/hosts/slow_grader.py" measure)
echo "cgroup2_vm: importing the kit's libraries takes $host_imports s here"
rm -rf "$root/srv/rlg"
mkdir -p "$root/srv/rlg"
cp -r "$vm/batch/subs" "$root/srv/rlg/subs"
for who in root delegated plain; do
    mkdir -p -m 0700 "$root/srv/rlg/out-$who/.private"
    cp "$vm"/batch/seed/.private/references-*.json "$root/srv/rlg/out-$who/.private/"
done
chown -R 1001:1001 "$root/srv/rlg/subs" "$root/srv/rlg/out-delegated" "$root/srv/rlg/out-plain"

mkdir -p "$root$repo" "$root$python_base"
chmod 0755 "$root/root"                       # the shared Python may live under /root
cat > "$root/etc/fstab" <<EOF
/dev/vda / ext4 rw 0 1
repo $repo 9p trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose 0 0
python $python_base 9p trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose 0 0
EOF
printf '9p\n9pnet\n9pnet_virtio\n' > "$root/etc/modules-load.d/9p.conf"
echo rlg-vm > "$root/etc/hostname"
chroot "$root" sh -c 'id student >/dev/null 2>&1 || useradd --uid 1001 --create-home student'
chroot "$root" passwd -d root >/dev/null
mkdir -p "$root/var/lib/systemd/linger" && touch "$root/var/lib/systemd/linger/student"

cat > "$root/usr/local/sbin/rlg-tests" <<EOF
#!/bin/bash
# the VM's one job: report the host, run the cgroup tests, grade the batch, then power off
cd $repo
export PYTHONDONTWRITEBYTECODE=1
limits=tests/adversarial/test_limits.py
lesson=$repo/lessons/01_modes_of_motion.ipynb
pytest=(.venv/bin/python -m pytest -p no:cacheprovider -q -rA -o timeout=3600 --basetemp)
as_user=(systemd-run --quiet --uid=1001 --gid=1001 -p Delegate=yes --pipe --wait --collect -p WorkingDirectory=$repo -E PYTHONDONTWRITEBYTECODE=1 -E HOME=/home/student -E LANG=C.UTF-8)
plain=(setpriv --reuid=1001 --regid=1001 --clear-groups env HOME=/home/student LANG=C.UTF-8)
grade() {   # grade WHO [PREFIX...]: the whole batch into /srv/rlg/out-WHO, watched, then summed up
    local who=\$1; shift    # the watcher stays outside the grader's cgroup: v2 delegates only a cgroup the grader has to itself
    echo "=== \$(date -u +%T) grading the batch as \$who (\$RLG_BACKEND backend)"
    .venv/bin/python tests/hosts/watch.py --all -- "\$@" .venv/bin/python tests/hosts/slow_grader.py \$factor grade \$lesson /srv/rlg/subs --out /srv/rlg/out-\$who --backend \$RLG_BACKEND --jobs 1 --cell-timeout \$((60 * factor)) --notebook-timeout \$((300 * factor)) 2>&1 | cat
    echo "=== \$(date -u +%T) what the grader wrote for \$who"
    .venv/bin/python tests/hosts/summary.py /srv/rlg/out-\$who 2>&1 | cat
}
echo "=== \$(date -u +%T) kernel \$(uname -r); cgroup2 mounts: \$(grep -c ' - cgroup2 ' /proc/self/mountinfo), cgroup v1 mounts: \$(grep -c ' - cgroup ' /proc/self/mountinfo); root controllers: \$(cat /sys/fs/cgroup/cgroup.controllers)"
vm_imports=\$(.venv/bin/python tests/hosts/slow_grader.py measure 1)    # one run: each takes minutes emulated
factor=\${RLG_VM_SLOWDOWN:-\$(python3 -c 'import math, sys; print(max(1, math.ceil(float(sys.argv[1]) / float(sys.argv[2]))))' \$vm_imports \$RLG_HOST_IMPORT_SECONDS)}
echo "=== \$(date -u +%T) importing the kit's libraries takes \$vm_imports s here, \$RLG_HOST_IMPORT_SECONDS s on the host that built the batch: the grader's waits and the time limits x\$factor"
echo "=== doctor as root in \$(cat /proc/self/cgroup)"
.venv/bin/rootlocus-grader doctor
echo "=== doctor as uid 1001 in a delegated cgroup"
"\${as_user[@]}" .venv/bin/rootlocus-grader doctor
echo "=== doctor as an ordinary user without delegation"
"\${plain[@]}" .venv/bin/rootlocus-grader doctor
if [ "\$RLG_VM_LIMIT_TESTS" = 1 ]; then
    echo "=== \$(date -u +%T) cgroup tests as root (CI=true: a missing cgroup fails)"
    CI=true "\${pytest[@]}" /tmp/rlg-root \$limits 2>&1 | tail -15
    echo "=== \$(date -u +%T) cgroup tests as uid 1001 in a delegated cgroup (CI=true)"
    "\${as_user[@]}" -E CI=true "\${pytest[@]}" /tmp/rlg-user \$limits 2>&1 | tail -15
fi
for who in \$RLG_VM_GRADERS; do
    case \$who in
        root) grade root ;;
        delegated) grade delegated "\${as_user[@]}" ;;
        plain) grade plain "\${plain[@]}" ;;
    esac
done
echo "=== \$(date -u +%T) done"
systemctl poweroff
EOF
chmod 0755 "$root/usr/local/sbin/rlg-tests"
cat > "$root/etc/systemd/system/rlg-tests.service" <<EOF
[Unit]
Description=rootlocus-kit sandbox tests on cgroup v2
After=local-fs.target user@1001.service
Wants=user@1001.service
[Service]
Type=oneshot
Environment=RLG_BACKEND=${RLG_BACKEND:-fork} RLG_VM_LIMIT_TESTS=${RLG_VM_LIMIT_TESTS:-1}
Environment="RLG_VM_GRADERS=${RLG_VM_GRADERS:-root delegated plain}"
Environment=RLG_HOST_IMPORT_SECONDS=$host_imports${RLG_VM_SLOWDOWN:+ RLG_VM_SLOWDOWN=$RLG_VM_SLOWDOWN}
ExecStart=/usr/local/sbin/rlg-tests
StandardOutput=tty
StandardError=tty
TTYPath=/dev/ttyS0
TimeoutStartSec=3h
[Install]
WantedBy=multi-user.target
EOF
chroot "$root" systemctl enable rlg-tests.service >/dev/null 2>&1
chroot "$root" systemctl mask getty@tty1.service serial-getty@ttyS0.service >/dev/null 2>&1

kernel=$(ls "$root"/boot/vmlinuz-* | sort | tail -1)
initrd=$(ls "$root"/boot/initrd.img-* | sort | tail -1)
rm -f "$vm/disk.img"
mkfs.ext4 -q -F -L rlg-root -d "$root" "$vm/disk.img" 6G
echo "cgroup2_vm: booting $(basename "$kernel") (log: $vm/console.log)"
case ${RLG_VM_ACCEL:-kvm} in
    kvm) accel=(-enable-kvm -cpu host) ;;
    *) accel=(-accel tcg,thread=multi -cpu max) ;;     # where nested KVM does not boot a kernel
esac
timeout 3h qemu-system-x86_64 "${accel[@]}" -smp 2 -m 6144 -nographic -no-reboot \
    -nic none -kernel "$kernel" -initrd "$initrd" \
    -append "root=/dev/vda rw console=ttyS0 systemd.show_status=1 systemd.unified_cgroup_hierarchy=1 cgroup_no_v1=all" \
    -drive file="$vm/disk.img",format=raw,if=virtio \
    -virtfs local,path="$repo",mount_tag=repo,security_model=none,readonly=on \
    -virtfs local,path="$python_base",mount_tag=python,security_model=none,readonly=on \
    > "$vm/console.log" 2>&1 < /dev/null || true
sed -n '/^=== /,$p' "$vm/console.log" | grep -v '^\[' || true
