#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for `illum farm` and its tests (README, Rendering on
# a cluster).
#
#   bash tools/slurm-local.sh start   # prints the line to eval: export SLURM_CONF=...
#   bash tools/slurm-local.sh stop
#   bash tools/slurm-local.sh env     # the export line of a running cluster
#
# start installs Debian's slurmctld, slurmd, slurm-client and munge if they are missing (never
# removes a package), writes a slurm.conf and a fresh munge key into its own temporary
# directory, and starts munged, slurmctld and slurmd on loopback (127.0.0.1, free ports), as
# root or as any user (daemons and jobs then run as that user). Nothing outside that directory
# is written. stop ends exactly the processes whose pid files it wrote, then deletes that
# directory and nothing else.
#
# The directory is $ILLUM_SLURM_DIR, else /tmp/illum-slurm-<uid>-<hash of this checkout>, so
# two checkouts get two clusters. Exit codes: 0 up (or stopped), 1 usage, 2 cannot start (the
# reason is printed on stderr and in the logs under the directory).
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
dir="${ILLUM_SLURM_DIR:-/tmp/illum-slurm-$(id -u)-$(printf '%s' "$repo" | cksum | cut -d' ' -f1)}"
marker="$dir/.created-by-slurm-local"
node=illum-node

say() { echo "slurm-local: $*" >&2; }
cleanup_on_fail=0
fail() {
  say "$*"
  if [ "$cleanup_on_fail" -eq 1 ]; then
    say "logs: $(tail -n 20 "$dir"/log/* 2>/dev/null | tr '\n' ' ' | cut -c1-2000)"
    cleanup_on_fail=0
    stop >/dev/null 2>&1 || true
  fi
  exit 2
}

# A pid file's process, if it is alive and is the daemon named (pids are reused).
live_pid() {
  local file="$1" name="$2" pid
  [ -f "$file" ] || return 1
  pid="$(cat "$file" 2>/dev/null)" || return 1
  [[ "$pid" =~ ^[0-9]+$ ]] || return 1
  [ -r "/proc/$pid/cmdline" ] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q "$name" || return 1
  echo "$pid"
}

install_packages() {
  local missing=() p
  for p in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || fail "need root or sudo to install ${missing[*]}"
    sudo="sudo -n"
  fi
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # The packages' maintainer scripts would start the system's own daemons where services run;
  # ours are separate (own key, socket, ports and state), so either way is fine.
  $sudo apt-get update -qq >&2 || fail "apt-get update failed"
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 ||
    fail "apt-get install ${missing[*]} failed"
}

# A TCP port on 127.0.0.1 that nothing listens on, from $1 upwards.
free_port() {
  local port="$1"
  while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
  echo "$port"
}

print_env() { echo "export SLURM_CONF='$dir/slurm.conf'"; }

running() {
  live_pid "$dir/slurmctld.pid" slurmctld >/dev/null && live_pid "$dir/slurmd.pid" slurmd >/dev/null &&
    live_pid "$dir/munged.pid" munged >/dev/null
}

start() {
  if [ -f "$marker" ] && running; then
    say "already running in $dir"
    print_env
    return 0
  fi
  [ -e "$dir" ] && [ ! -f "$marker" ] && fail "$dir exists and is not ours: set ILLUM_SLURM_DIR"
  [ -f "$marker" ] && stop >/dev/null # a half-started or crashed cluster of ours
  install_packages
  for tool in munged slurmctld slurmd sbatch scontrol sinfo; do
    command -v "$tool" >/dev/null || [ -x "/usr/sbin/$tool" ] || fail "$tool not found"
  done
  export PATH="$PATH:/usr/sbin"

  mkdir -m 0711 "$dir" || fail "cannot create $dir"
  touch "$marker"
  # A start that fails half-way stops what it started and removes the directory.
  cleanup_on_fail=1
  mkdir -m 0700 "$dir/state" "$dir/spool" "$dir/log"
  # munged wants its socket's directory searchable by all (clients connect to it) and its key
  # readable by itself alone.
  mkdir -m 0711 "$dir/munge"
  head -c 1024 /dev/urandom >"$dir/munge/munge.key"
  chmod 0400 "$dir/munge/munge.key"

  local user host cpus mem ctld_port slurmd_port
  user="$(id -un)"
  host="$(hostname -s)"
  cpus="$(nproc)"
  mem=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 / 2))
  ctld_port="$(free_port 16817)"
  slurmd_port="$(free_port $((ctld_port + 1)))"
  cat >"$dir/slurm.conf" <<EOF
# Written by tools/slurm-local.sh: a one-node cluster on loopback, deleted by its stop.
ClusterName=illumlocal
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued job may start again after this many seconds (default 120).
AuthInfo=socket=$dir/munge/munge.socket,cred_expire=5
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
# Finished jobs stay visible to squeue and scontrol for an hour (there is no accounting
# database, so sacct has nothing).
MinJobAge=3600
KillWait=10
NodeName=$node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"

  munged --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed" >"$dir/log/munged.out" 2>&1 ||
    fail "munged did not start: $(cat "$dir/log/munged.out" "$dir/log/munged.log" 2>/dev/null | tail -3)"
  slurmctld -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1 ||
    fail "slurmctld did not start: $(tail -3 "$dir/log/slurmctld.out" "$dir/log/slurmctld.log" 2>/dev/null)"
  local i
  for i in $(seq 100); do
    scontrol ping 2>/dev/null | grep -q "is UP" && break
    sleep 0.2
  done
  scontrol ping 2>/dev/null | grep -q "is UP" ||
    fail "slurmctld is not answering: $(tail -5 "$dir/log/slurmctld.log" 2>/dev/null)"
  slurmd -f "$SLURM_CONF" -N "$node" >"$dir/log/slurmd.out" 2>&1 ||
    fail "slurmd did not start: $(tail -3 "$dir/log/slurmd.out" "$dir/log/slurmd.log" 2>/dev/null)"
  local state=""
  for i in $(seq 150); do
    state="$(sinfo -h -N -n "$node" -o %T 2>/dev/null || true)"
    case "$state" in idle* | mixed* | allocated*) break ;; esac
    sleep 0.2
  done
  case "$state" in
    idle* | mixed* | allocated*) ;;
    *) fail "node $node is '${state:-unknown}', not idle: $(tail -5 "$dir/log/slurmd.log" 2>/dev/null)" ;;
  esac
  cleanup_on_fail=0
  say "up in $dir: controller 127.0.0.1:$ctld_port, node $node with $cpus CPUs"
  print_env
}

stop() {
  if [ ! -f "$marker" ]; then
    say "no cluster of ours in $dir"
    return 0
  fi
  # Jobs still on the cluster are cancelled first, so that no slurmstepd of ours outlives
  # its slurmd.
  export SLURM_CONF="$dir/slurm.conf"
  if live_pid "$dir/slurmctld.pid" slurmctld >/dev/null; then
    local jobs i
    jobs="$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')"
    if [ -n "${jobs// /}" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for i in $(seq 150); do
        [ -z "$(squeue -h -t running,completing,configuring -o %A 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  local name pid pids=()
  for name in slurmd slurmctld munged; do
    if pid="$(live_pid "$dir/$name.pid" "$name")"; then
      kill -TERM "$pid" 2>/dev/null || true
      pids+=("$pid")
    fi
  done
  local i p alive
  for i in $(seq 100); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null; done
  rm -rf -- "$dir"
  say "stopped ${#pids[@]} daemon(s) and removed $dir"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  env)
    if [ -f "$marker" ] && running; then print_env; else fail "no cluster running in $dir"; fi
    ;;
  *)
    echo "usage: $0 start|stop|env" >&2
    exit 1
    ;;
esac
