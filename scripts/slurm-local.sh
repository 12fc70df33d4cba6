#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, for testing the pipeline's SLURM profile.
#
#   scripts/slurm-local.sh up       install (apt-get, as root) and start munged, slurmctld, slurmd
#   scripts/slurm-local.sh status   sinfo and the daemons' PIDs
#   scripts/slurm-local.sh running  exit 0 when a cluster brought up by `up` is running
#   scripts/slurm-local.sh down     stop the daemons started by `up`, remove the state
#
# Everything lives in $DRILLSIM_SLURM_DIR (default /tmp/drillsim-slurm): slurm.conf, the
# spool and state directories, logs, PID files and a private munge socket, plus one
# symlink /etc/slurm/slurm.conf -> $DRILLSIM_SLURM_DIR/slurm.conf, removed by `down`. The
# symlink is needed: the Snakemake jobstep plugin clears SLURM_* variables (SLURM_CONF
# too) before its srun, so the commands inside a job read the default path. An existing
# /etc/slurm/slurm.conf (a real site's) is never touched: `up` refuses (exit 3). An
# already running munged is left alone (ours has its own socket); ports can be moved with
# DRILLSIM_SLURM_PORT (default 6817, slurmd on the next one).
#
# Exit status of `up`: 0 when the cluster runs jobs (`srun hostname` answered); 3 when this
# machine cannot host it (not root, no apt-get, the packages cannot be installed), with one
# line saying why; 1 when the daemons were installed but did not come up (their logs are
# printed).
#
# The cluster: one node named after `hostname -s` (its CPUs, sockets, cores from
# `slurmd -C`, RealMemory 90 % of the machine's), one partition `local` (default), no
# accounting (no slurmdbd: sacct does not work, the Snakemake plugin queries squeue), no
# cgroups (proctrack/linuxproc, task/none: containers rarely have usable cgroups),
# select/cons_tres with cores and memory as consumable resources.
set -euo pipefail

DIR=${DRILLSIM_SLURM_DIR:-/tmp/drillsim-slurm}
PORT=${DRILLSIM_SLURM_PORT:-6817}
PACKAGES=(slurmctld slurmd slurm-client munge)

say() { echo "slurm-local: $*" >&2; }

cannot_host() {
    say "cannot host SLURM on this machine: $*"
    exit 3
}

SLURM_CONF="$DIR/slurm.conf"
SITE_CONF=/etc/slurm/slurm.conf

install_packages() {
    local missing=()
    for command in slurmctld slurmd sbatch squeue munged; do
        command -v "$command" >/dev/null 2>&1 || missing+=("$command")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    [ "$(id -u)" -eq 0 ] || cannot_host "not root, and ${missing[*]} not installed"
    command -v apt-get >/dev/null 2>&1 || cannot_host "no apt-get, and ${missing[*]} not installed"
    say "installing ${PACKAGES[*]} (apt-get)"
    local log="${TMPDIR:-/tmp}/slurm-local-apt.log"
    # Debian's postinst scripts try to start the services; policy-rc.d may deny that, which
    # is fine: the daemons are started below, with our own configuration.
    if ! { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
            --no-install-recommends "${PACKAGES[@]}"; } >"$log" 2>&1; then
        tail -n 5 "$log" >&2
        cannot_host "apt-get install ${PACKAGES[*]} failed (log: $log)"
    fi
}

write_config() {
    local node cpus_line mem_kb real_mem
    node=$(hostname -s)
    # slurmd -C: "NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2
    # ThreadsPerCore=1 RealMemory=24105"; keep the topology, declare 90 % of the memory.
    cpus_line=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]* //' -e 's/ RealMemory=[0-9]*//')
    mem_kb=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)
    real_mem=$(( mem_kb * 9 / 10 / 1024 ))
    mkdir -p "$DIR"/{spool,state,log,munge}
    cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm-local.sh: a single-node test cluster on $(hostname -s).
ClusterName=drillsim-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=5
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
# Finished jobs stay visible to squeue for 5 min: the Snakemake plugin reads job states
# from squeue (no accounting) and wants MinJobAge >= 3x its first status-check delay.
MinJobAge=300
KillWait=10
InactiveLimit=0
SlurmdTimeout=60
NodeName=$node NodeAddr=127.0.0.1 $cpus_line RealMemory=$real_mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munge() {
    # A private munged (own socket, PID, log and seed files); the key is the machine's
    # (created by the munge package; created here if missing).
    local key=/etc/munge/munge.key
    if [ ! -s "$key" ]; then
        install -d -o munge -g munge -m 0700 /etc/munge
        runuser -u munge -- mungekey --create --keyfile "$key"
    fi
    chown munge:munge "$DIR/munge"
    chmod 0755 "$DIR/munge"
    runuser -u munge -- munged --socket "$DIR/munge/munge.socket" \
        --pid-file "$DIR/munge/munged.pid" --log-file "$DIR/munge/munged.log" \
        --seed-file "$DIR/munge/munged.seed" --key-file "$key"
    munge -n --socket "$DIR/munge/munge.socket" | unmunge --socket "$DIR/munge/munge.socket" >/dev/null
}

print_logs() {
    local file
    for file in "$DIR"/munge/munged.log "$DIR"/log/slurmctld.log "$DIR"/log/slurmd.log; do
        [ -f "$file" ] && { say "--- $file (last lines)"; tail -n 15 "$file" >&2; }
    done
    return 0
}

fail() {
    say "$*"
    print_logs
    down >/dev/null 2>&1 || true
    exit 1
}

up() {
    if [ -f "$DIR/slurmctld.pid" ] && kill -0 "$(cat "$DIR/slurmctld.pid")" 2>/dev/null; then
        say "already up ($DIR)"
        return 0
    fi
    install_packages
    [ "$(id -u)" -eq 0 ] || cannot_host "the daemons run as root here, and this is not root"
    if [ -e "$SITE_CONF" ] || [ -L "$SITE_CONF" ]; then
        [ "$(readlink "$SITE_CONF" || true)" = "$SLURM_CONF" ] ||
            cannot_host "$SITE_CONF exists (a configured SLURM?); not touching it"
    fi
    rm -rf "$DIR"
    write_config
    mkdir -p "$(dirname "$SITE_CONF")"
    ln -sfn "$SLURM_CONF" "$SITE_CONF"
    start_munge || fail "munged did not start"
    slurmctld -c || fail "slurmctld did not start"
    slurmd || fail "slurmd did not start"
    local i state=""
    for i in $(seq 1 60); do
        state=$(sinfo -h -o %T 2>/dev/null | head -n 1 || true)
        [ "$state" = idle ] && break
        sleep 0.5
    done
    [ "$state" = idle ] || fail "node not idle after 30 s (state: ${state:-none})"
    timeout 60 srun -N 1 -n 1 --mem=10 -t 1 hostname >/dev/null || fail "srun hostname failed"
    say "up: partition $(sinfo -h -o '%P, %D node, %c CPUs, %m MB, %T') ($SLURM_CONF)"
}

stop_pid_file() {
    local file=$1 pid i
    [ -f "$file" ] || return 0
    pid=$(cat "$file")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid" 2>/dev/null || true
        for i in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.2
        done
        kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$file"
}

down() {
    [ -d "$DIR" ] || { say "not up ($DIR absent)"; return 0; }
    # Running jobs first (their slurmstepd), then the daemons, each by its own PID file.
    if [ -f "$DIR/slurmctld.pid" ] && command -v scancel >/dev/null; then
        timeout 10 scancel --full --quiet --user "$(id -un)" 2>/dev/null || true
    fi
    stop_pid_file "$DIR/slurmd.pid"
    stop_pid_file "$DIR/slurmctld.pid"
    stop_pid_file "$DIR/munge/munged.pid"
    [ "$(readlink "$SITE_CONF" 2>/dev/null || true)" = "$SLURM_CONF" ] && rm -f "$SITE_CONF"
    rm -rf "$DIR"
    say "down"
}

status() {
    for name in slurmctld slurmd munge/munged; do
        local file="$DIR/$name.pid"
        if [ -f "$file" ] && kill -0 "$(cat "$file")" 2>/dev/null; then
            echo "$name: running (PID $(cat "$file"))"
        else
            echo "$name: not running"
        fi
    done
    sinfo 2>/dev/null || true
}

running() {
    [ -f "$DIR/slurmctld.pid" ] && kill -0 "$(cat "$DIR/slurmctld.pid")" 2>/dev/null
}

case "${1:-}" in
    up) up ;;
    running) running ;;
    down) down ;;
    status) status ;;
    *) echo "usage: $0 up|down|status|running" >&2; exit 2 ;;
esac
