#!/usr/bin/env bash
# Run the sandbox's resource tests on a real cgroup v2 host: a small Debian VM booted with the
# unified hierarchy only (systemd.unified_cgroup_hierarchy=1 cgroup_no_v1=all).
#
#   sudo bash tests/hosts/cgroup2_vm.sh [VM_DIR]      (by hand, as root)
#
# RLG_VM_ACCEL=tcg emulates the CPU where KVM cannot boot the guest (nested virtualisation that
# hangs before the kernel's first message): many times slower, enough for the cgroup tests but
# not for grading, whose kernels then do not start within the grader's start-up timeouts.
# RLG_BACKEND=fresh grades with the bubblewrap backend instead of the fork server.
#
# Needs /dev/kvm and Debian's qemu-system-x86, mmdebstrap and e2fsprogs (apt-get install
# qemu-system-x86 mmdebstrap e2fsprogs); the root file system is built from Debian's packages
# (bookworm, with Debian's kernel) once and kept in VM_DIR (default /var/tmp/rlg-vm). The VM has
# no network: the kit's worktree (with its .venv) and the Python installation the .venv was
# made from are shared into it read-only at their own paths (9p). In the VM it prints
# 'rootlocus-grader doctor' three ways; runs the cgroup tests (fork bomb, OOM, the wrapper,
# cpu.max, stale cgroups) as root and as an ordinary user (uid 1001) in a cgroup delegated to it
# (systemd-run --uid -p Delegate=yes); and has the hostile memory, fork, /dev/shm and disk
# submissions graded through the command line by that delegated user (cgroup v2) and by an
# ordinary user with nothing delegated (rlimits and tmpfs caps only). Everything the VM prints
# is in VM_DIR/console.log; the tests'
# closing lines are printed at the end.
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
mkdir -p "$root$repo" "$root$python_base"
chmod 0755 "$root/root"                       # the shared Python may live under /root
cat > "$root/etc/fstab" <<EOF
/dev/vda / ext4 rw 0 1
repo $repo 9p trans=virtio,version=9p2000.L,ro,msize=262144 0 0
python $python_base 9p trans=virtio,version=9p2000.L,ro,msize=262144 0 0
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
    local who=\$1; shift
    echo "=== \$(date -u +%T) grading the batch as \$who (\$RLG_BACKEND backend)"
    "\$@" .venv/bin/python tests/hosts/watch.py -- .venv/bin/rootlocus-grader grade \$lesson /srv/rlg/subs --out /srv/rlg/out-\$who --backend \$RLG_BACKEND --jobs 1 --cell-timeout \$RLG_VM_CELL_TIMEOUT --notebook-timeout \$RLG_VM_NOTEBOOK_TIMEOUT 2>&1 | cat
    echo "=== \$(date -u +%T) what the grader wrote for \$who"
    .venv/bin/python tests/hosts/summary.py /srv/rlg/out-\$who 2>&1 | cat
}
echo "=== \$(date -u +%T) kernel \$(uname -r); cgroup2 mounts: \$(grep -c ' - cgroup2 ' /proc/self/mountinfo), cgroup v1 mounts: \$(grep -c ' - cgroup ' /proc/self/mountinfo); root controllers: \$(cat /sys/fs/cgroup/cgroup.controllers)"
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
Environment=RLG_VM_CELL_TIMEOUT=${RLG_VM_CELL_TIMEOUT:-600} RLG_VM_NOTEBOOK_TIMEOUT=${RLG_VM_NOTEBOOK_TIMEOUT:-3600}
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

# the batch is released and its references computed here, on this host; the VM only grades
echo "cgroup2_vm: building the batch on this host (log: $vm/batch.log)"
"$repo/.venv/bin/python" "$repo/tests/hosts/hostile_batch.py" "$vm/batch" > "$vm/batch.log" 2>&1 \
    || { tail -20 "$vm/batch.log"; echo "cgroup2_vm: building the batch failed"; exit 1; }
rm -rf "$root/srv/rlg"
mkdir -p "$root/srv/rlg"
cp -r "$vm/batch/subs" "$root/srv/rlg/subs"
for who in root delegated plain; do
    mkdir -p "$root/srv/rlg/out-$who"
    cp -a "$vm/batch/seed/.private" "$root/srv/rlg/out-$who/.private"
done
chown -R 1001:1001 "$root/srv/rlg/subs" "$root/srv/rlg/out-delegated" "$root/srv/rlg/out-plain"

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
