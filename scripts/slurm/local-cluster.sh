#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the cluster test of phantasis.
#
#   scripts/slurm/local-cluster.sh start   # install (Debian packages) if missing, configure, start
#   scripts/slurm/local-cluster.sh stop    # cancel our jobs, stop exactly the daemons started
#
# Needs root (CI runs as root on a fresh Debian machine). Works without systemd and cgroups:
# proctrack/linuxproc, task/none, jobacct_gather/none, select/cons_tres with CR_CPU, the node
# line from `slurmd -C`, every daemon bound to 127.0.0.1. Configuration, spool, logs and the
# PIDs of the daemons it started live in $PHANTASIS_SLURM_STATE (default /tmp/phantasis-slurm);
# clients find the cluster with SLURM_CONF=$PHANTASIS_SLURM_STATE/slurm.conf (written to
# $PHANTASIS_SLURM_STATE/env). munged refuses to run as root, so it runs as user munge, and
# /run/munge is created here. A munged that already answers is used and left alone.
set -euo pipefail

STATE=${PHANTASIS_SLURM_STATE:-/tmp/phantasis-slurm}
CONF=$STATE/slurm.conf
PIDS=$STATE/pids

log() { echo "local-cluster: $*" >&2; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

install_packages() {
    local missing=0
    for tool in slurmctld slurmd sbatch munged; do
        command -v "$tool" >/dev/null 2>&1 || [ -x "/usr/sbin/$tool" ] || missing=1
    done
    [ "$missing" = 0 ] && return 0
    local t0; t0=$(now)
    log "installing slurmctld slurmd slurm-client munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurmctld slurmd slurm-client munge >"$STATE/apt.log" 2>&1 || {
        apt-get update -q >>"$STATE/apt.log" 2>&1
        apt-get install -y -q slurmctld slurmd slurm-client munge >>"$STATE/apt.log" 2>&1
    } || { log "apt-get failed; see $STATE/apt.log"; exit 1; }
    log "installed in $(since "$t0") s"
}

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
    local limit=$1; shift
    local t0; t0=$(now)
    until "$@"; do
        if awk -v a="$t0" -v b="$(now)" -v l="$limit" 'BEGIN { exit !(b - a > l) }'; then
            return 1
        fi
        sleep 0.1
    done
}

start_munge() {
    if munge_works; then
        log "munged already answers; using it"
        return 0
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        mkdir -p /etc/munge
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    chown munge:munge /etc/munge /etc/munge/munge.key
    chmod 0700 /etc/munge
    chmod 0400 /etc/munge/munge.key
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge
    chmod 0755 /run/munge
    rm -f /run/munge/munged.pid
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid --force
    wait_for 5 munge_works || { log "munged does not answer"; exit 1; }
    wait_for 5 test -s /run/munge/munged.pid || { log "munged wrote no PID file"; exit 1; }
    echo "munged $(cat /run/munge/munged.pid)" >>"$PIDS"
}

write_config() {
    local host node
    host=$(hostname -s)
    node=$(slurmd -C | head -n 1)
    cat >"$CONF" <<CONF
# Written by scripts/slurm/local-cluster.sh: a single-node cluster on 127.0.0.1.
ClusterName=phantasis
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$STATE/spool/ctld
SlurmdSpoolDir=$STATE/spool/d
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
MinJobAge=300
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
}

node_idle() { sinfo -h -o %T 2>/dev/null | grep -qx idle; }

start() {
    [ "$(id -u)" = 0 ] || { log "needs root"; exit 1; }
    if [ -s "$PIDS" ]; then
        log "already started (PIDs in $PIDS); stop it first"
        exit 1
    fi
    mkdir -p "$STATE"/spool/ctld "$STATE"/spool/d "$STATE"/log "$STATE"/run
    install_packages
    local t0; t0=$(now)
    : >"$PIDS"
    start_munge
    write_config
    export SLURM_CONF=$CONF
    echo "export SLURM_CONF=$CONF" >"$STATE/env"
    /usr/sbin/slurmctld -f "$CONF"
    wait_for 5 test -s "$STATE/run/slurmctld.pid" || { log "slurmctld did not start"; exit 1; }
    echo "slurmctld $(cat "$STATE/run/slurmctld.pid")" >>"$PIDS"
    /usr/sbin/slurmd -f "$CONF"
    wait_for 5 test -s "$STATE/run/slurmd.pid" || { log "slurmd did not start"; exit 1; }
    echo "slurmd $(cat "$STATE/run/slurmd.pid")" >>"$PIDS"
    wait_for 20 node_idle || { log "node not idle; see $STATE/log"; sinfo >&2 || true; exit 1; }
    log "up in $(since "$t0") s: export SLURM_CONF=$CONF"
}

stop() {
    if [ ! -f "$PIDS" ]; then
        log "not started here (no $PIDS)"
        return 0
    fi
    export SLURM_CONF=$CONF
    # Job steps are not children of slurmd: cancel the jobs first, so no step outlives it.
    local jobs
    jobs=$(squeue -h -o %A 2>/dev/null || true)
    if [ -n "$jobs" ]; then
        # shellcheck disable=SC2086
        scancel $jobs 2>/dev/null || true
        wait_for 20 test -z "$(squeue -h -o %A 2>/dev/null)" || log "jobs still listed"
    fi
    # The daemons this script started, newest first, by recorded PID and name.
    tac "$PIDS" | while read -r name pid; do
        if [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]; then
            kill -TERM "$pid"
            wait_for 10 test ! -e "/proc/$pid" || kill -KILL "$pid"
        fi
    done
    rm -f "$PIDS"
    log "stopped"
}

case "${1:-}" in
start) start ;;
stop) stop ;;
*)
    echo "usage: $0 start|stop" >&2
    exit 2
    ;;
esac
