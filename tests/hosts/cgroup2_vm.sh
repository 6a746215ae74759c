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
[ -e /dev/kvm ] || { echo "cgroup2_vm: /dev/kvm is missing"; exit 1; }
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
# the VM's one job: run the resource tests as root and as an ordinary user, then power off
cd $repo
export PYTHONDONTWRITEBYTECODE=1
limits=tests/adversarial/test_limits.py
graded=\$(for t in every_submission_is_graded_and_says_which_limits_held memory_is_capped_per_process_without_a_cgroup a_fork_bomb_stops_at_the_process_cap shared_memory_stops_at_its_tmpfs_cap_and_the_host_never_sees_it home_and_tmp_stop_at_their_tmpfs_caps; do echo "tests/adversarial/test_unprivileged.py::test_\${t}[\$RLG_BACKEND]"; done)
pytest=(.venv/bin/python -m pytest -p no:cacheprovider -q -rA -o timeout=3600 --basetemp)
as_user=(systemd-run --quiet --uid=1001 --gid=1001 -p Delegate=yes --pipe --wait --collect -p WorkingDirectory=$repo -E PYTHONDONTWRITEBYTECODE=1 -E HOME=/home/student)
echo "=== kernel \$(uname -r); cgroup2 mounts: \$(grep -c ' - cgroup2 ' /proc/self/mountinfo), cgroup v1 mounts: \$(grep -c ' - cgroup ' /proc/self/mountinfo); root controllers: \$(cat /sys/fs/cgroup/cgroup.controllers)"
echo "=== doctor as root in \$(cat /proc/self/cgroup)"
.venv/bin/rootlocus-grader doctor
echo "=== cgroup tests as root (CI=true: a missing cgroup fails)"
CI=true "\${pytest[@]}" /tmp/rlg-root \$limits 2>&1 | tail -15
echo "=== doctor as uid 1001 in a delegated cgroup"
"\${as_user[@]}" .venv/bin/rootlocus-grader doctor
echo "=== cgroup tests as uid 1001 in a delegated cgroup (CI=true)"
"\${as_user[@]}" -E CI=true "\${pytest[@]}" /tmp/rlg-user \$limits 2>&1 | tail -15
echo "=== hostile submissions graded by uid 1001 in a delegated cgroup (\$RLG_BACKEND backend)"
"\${as_user[@]}" "\${pytest[@]}" /tmp/rlg-user-graded \$graded 2>&1 | tail -15
echo "=== doctor as an ordinary user without delegation"
setpriv --reuid=1001 --regid=1001 --clear-groups env HOME=/home/student .venv/bin/rootlocus-grader doctor
echo "=== hostile submissions graded by an ordinary user without delegation (\$RLG_BACKEND backend)"
"\${pytest[@]}" /tmp/rlg-plain \$graded 2>&1 | tail -15
echo "=== done"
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
Environment=RLG_BACKEND=${RLG_BACKEND:-fork}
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
