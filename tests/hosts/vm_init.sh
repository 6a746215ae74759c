#!/bin/bash
# PID 1 of the cgroup v2 test VM that tests/hosts/cgroup2_vm.sh boots (init=): no systemd.
# Mounts what the grader needs, delegates a cgroup to uid 1001 by hand, reports the host,
# grades the batch in /srv/rlg, prints every step with the VM's uptime, then powers off.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 HOME=/root
export PYTHONDONTWRITEBYTECODE=1
set -u
# shellcheck disable=SC1091
. /etc/rlg-vm.env
say() { echo "=== $(date -u +%T) [up $(cut -d' ' -f1 /proc/uptime) s] $*"; }
off() { say "powering off"; sync; echo o > /proc/sysrq-trigger; sleep 60; exit 1; }
user=(setpriv --reuid=1001 --regid=1001 --clear-groups env HOME=/home/student LANG=C.UTF-8 PYTHONDONTWRITEBYTECODE=1)
join='echo $$ > "$0/cgroup.procs" && exec "$@"'          # sh -c "$join" DIR COMMAND...
wrap='"$@"; echo "wrapper: the command ended with status $?"'   # a shell that waits, and stays
as() {   # as WHO COMMAND...: root alone in grader-root; uid 1001 behind a wrapper shell in the
         # cgroup delegated to it; uid 1001 in a cgroup it may not write
    local who=$1; shift
    case $who in
        root) sh -c "$join" /sys/fs/cgroup/grader-root "$@" ;;
        delegated) sh -c "$join" /sys/fs/cgroup/delegated "${user[@]}" /bin/sh -c "$wrap" wrapper "$@" ;;
        plain) sh -c "$join" /sys/fs/cgroup/plain "${user[@]}" "$@" ;;
    esac
}
cgroup_of() { case $1 in root) echo /sys/fs/cgroup/grader-root ;; *) echo "/sys/fs/cgroup/$1" ;; esac; }

if [ "${1:-}" = as ]; then      # rlg-init as WHO COMMAND...: how the watcher starts a grader
    shift; as "$@"; exit $?
fi
say "PID 1 starts (kernel $(uname -r); kernel and initramfs took the uptime shown)"

mountpoint -q /proc || mount -t proc proc /proc
mountpoint -q /sys || mount -t sysfs sysfs /sys
mountpoint -q /dev || mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /dev/shm
mountpoint -q /dev/pts || mount -t devpts -o gid=5,mode=0620,ptmxmode=0666 devpts /dev/pts
mountpoint -q /dev/shm || mount -t tmpfs -o mode=1777,nosuid,nodev tmpfs /dev/shm
mountpoint -q /run || mount -t tmpfs -o mode=0755,nosuid,nodev tmpfs /run
mount -t tmpfs -o mode=1777,nosuid,nodev tmpfs /tmp
mount -o remount,rw /
mountpoint -q /sys/fs/cgroup || mount -t cgroup2 -o nsdelegate cgroup2 /sys/fs/cgroup
hostname rlg-vm
ip link set lo up

# delegation by hand, as systemd's Delegate=yes does: the controllers enabled for the root's
# children; 'delegated' owned by uid 1001 (the directory, cgroup.procs, cgroup.threads and
# cgroup.subtree_control); 'grader-root' for the root grader; 'plain' a cgroup uid 1001 may
# not write
cg=/sys/fs/cgroup
for controller in memory pids cpu; do echo "+$controller" > $cg/cgroup.subtree_control; done
mkdir $cg/grader-root $cg/delegated $cg/plain
chown 1001:1001 $cg/delegated $cg/delegated/cgroup.procs $cg/delegated/cgroup.threads \
    $cg/delegated/cgroup.subtree_control
say "mounted; cgroup2 mounts: $(grep -c ' - cgroup2 ' /proc/self/mountinfo), cgroup v1 mounts: $(grep -c ' - cgroup ' /proc/self/mountinfo); root controllers: $(cat $cg/cgroup.controllers); enabled for its children: $(cat $cg/cgroup.subtree_control); $(nproc) CPUs, $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) MiB"

cd "$RLG_REPO" || off
lesson=$RLG_REPO/lessons/01_modes_of_motion.ipynb
began=$EPOCHREALTIME
.venv/bin/python -c 'import rootlocus'
say "python -c 'import rootlocus' took $(awk "BEGIN { printf \"%.1f\", $EPOCHREALTIME - $began }") s"
vm_imports=${RLG_VM_SLOWDOWN:+(not measured)}
[ -n "$vm_imports" ] || vm_imports=$(.venv/bin/python tests/hosts/slow_grader.py measure 1)
read -ra graders <<< "$RLG_VM_GRADERS"
at_once=1
[ "$RLG_VM_PARALLEL" = 1 ] && [ ${#graders[@]} -gt 1 ] && at_once=${#graders[@]}
factor=${RLG_VM_SLOWDOWN:-$(python3 -c 'import math, sys; print(max(1, math.ceil(float(sys.argv[1]) / float(sys.argv[2]))) * int(sys.argv[3]))' "$vm_imports" "$RLG_HOST_IMPORT_SECONDS" "$at_once")}
say "importing the kit's libraries takes $vm_imports s here (RLG_VM_SLOWDOWN gives the factor when set), $RLG_HOST_IMPORT_SECONDS s on the host that built the batch; $at_once grader(s) at once: the grader's waits and the time limits x$factor"

if [ "$RLG_VM_DOCTOR" = 1 ]; then
    for who in root delegated plain; do
        say "doctor as $who in $(cgroup_of $who)"
        as $who .venv/bin/rootlocus-grader doctor
    done
fi
if [ "$RLG_VM_PS_SECONDS" -gt 0 ]; then   # what runs, and where, while the graders run
    while sleep "$RLG_VM_PS_SECONDS"; do
        say "processes: $(ps -e --no-headers | wc -l); the grader's, with CPU time:"
        ps -eo pid,ppid,etime,time,rss,args --sort=start_time | grep -E 'python|bwrap|sh -c' \
            | grep -v -E 'grep|watch.py' | cut -c1-160 | sed 's/^/ps| /'
        for d in $(find $cg -mindepth 2 -name 'rootlocus-grader-*' -type d); do
            echo "ps| $d: $(cat "$d/pids.current" 2>/dev/null) tasks, $(($(cat "$d/memory.current" 2>/dev/null || echo 0) / 1048576)) MiB"
        done
    done &
    monitor=$!
fi

grade() {   # grade WHO: the whole batch into /srv/rlg/out-WHO, watched from outside, summed up
    local who=$1
    say "grading the batch as $who in $(cgroup_of "$who") ($RLG_BACKEND backend)"
    .venv/bin/python tests/hosts/watch.py --under "$(cgroup_of "$who")" -- \
        "$0" as "$who" \
        .venv/bin/python tests/hosts/slow_grader.py "$factor" grade "$lesson" /srv/rlg/subs \
        --out "/srv/rlg/out-$who" --backend "$RLG_BACKEND" --jobs 1 \
        --cell-timeout $((60 * factor)) --notebook-timeout $((300 * factor)) 2>&1
    say "what the grader wrote for $who"
    .venv/bin/python tests/hosts/summary.py "/srv/rlg/out-$who" 2>&1
}
if [ "$at_once" -gt 1 ]; then
    running=()
    for who in "${graders[@]}"; do
        grade "$who" 2>&1 | sed -u "s/^/$who| /" | tee "/srv/rlg/log-$who.txt" &
        running+=($!)
    done
    wait "${running[@]}"     # the graders only: the process monitor never ends by itself
else
    for who in "${graders[@]}"; do grade "$who" 2>&1 | sed -u "s/^/$who| /" | tee "/srv/rlg/log-$who.txt"; done
fi

[ -z "${monitor:-}" ] || kill "$monitor" 2>/dev/null || true

if [ -n "$RLG_VM_TESTS" ]; then
    say "$RLG_VM_TESTS as root (CI=true: a missing cgroup fails)"
    # shellcheck disable=SC2086
    as root env CI=true .venv/bin/python -m pytest -p no:cacheprovider -q -rA -o timeout=3600 \
        --basetemp /tmp/rlg-root $RLG_VM_TESTS 2>&1
    say "the tests ended with status $?"
fi
sync
say "done"
off
