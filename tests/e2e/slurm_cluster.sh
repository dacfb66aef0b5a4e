# A one-node Slurm for the tests (sourced by slurm_test.sh after it sets tmp): munged, slurmctld and
# slurmd as root, their config, keys, state, spool and logs in $tmp/slurm-cluster, everything on
# 127.0.0.1 at free ports. slurm_start returns 77 with the reason on stdout where the daemons
# cannot start (not root, no Slurm installed, a daemon that does not come up); slurm_stop stops
# them by their pids (cancelling every job first), and is safe to call more than once.
slurm_dir=""
slurm_pids=()

slurm_free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

slurm_config() {
  local cpus="$1" ctld_port="$2" d_port="$3" host
  host="$(hostname -s)"
  cat >"$slurm_dir/slurm.conf" <<C
ClusterName=pipeflowtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$slurm_dir/munge.socket
StateSaveLocation=$slurm_dir/state
SlurmdSpoolDir=$slurm_dir/spool
SlurmctldPidFile=$slurm_dir/slurmctld.pid
SlurmdPidFile=$slurm_dir/slurmd.pid
SlurmctldLogFile=$slurm_dir/slurmctld.log
SlurmdLogFile=$slurm_dir/slurmd.log
# No cgroups (containers rarely delegate them): processes tracked by their parent pids.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
# Bind to the address the host name resolves to, given as 127.0.0.1 above, not to every interface.
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
ReturnToService=2
# The node may offer more CPUs than the machine has (the tests oversubscribe, as mpirun --oversubscribe does).
SlurmdParameters=config_overrides
# A finished job leaves the queue at once, and the daemons check for work often: the test waits
# on squeue.
MinJobAge=2
KillWait=5
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
C
}

# slurm_wait_up SECONDS: until the node is idle (or mixed) in sinfo.
slurm_wait_up() {
  local k
  for ((k = 0; k < $1 * 5; k++)); do
    case "$(sinfo -h -N -o %t 2>/dev/null | head -1)" in idle*|mix*|alloc*) return 0 ;; esac
    sleep 0.2
  done
  return 1
}

slurm_start() {
  [ "$(id -u)" -eq 0 ] || { echo "not root: slurmd and munged need root"; return 77; }
  local tool
  for tool in munged slurmctld slurmd sbatch squeue scancel sinfo python3; do
    command -v "$tool" >/dev/null || { echo "$tool not installed (scripts/setup.sh installs slurm-wlm and munge)"; return 77; }
  done
  slurm_dir="$tmp/slurm-cluster"
  mkdir -p "$slurm_dir/state" "$slurm_dir/spool"
  chmod 700 "$slurm_dir"
  dd if=/dev/urandom of="$slurm_dir/munge.key" bs=1024 count=1 status=none && chmod 400 "$slurm_dir/munge.key"
  munged --foreground --force --socket="$slurm_dir/munge.socket" --key-file="$slurm_dir/munge.key" \
    --pid-file="$slurm_dir/munged.pid" --log-file="$slurm_dir/munged.log" --seed-file="$slurm_dir/munge.seed" \
    >"$slurm_dir/munged.out" 2>&1 &
  slurm_pids+=($!)
  slurm_config "$(( $(nproc) > 4 ? $(nproc) : 4 ))" "$(slurm_free_port)" "$(slurm_free_port)"
  export SLURM_CONF="$slurm_dir/slurm.conf"
  for tool in 1 2 3 4 5 6 7 8 9 10; do [ -S "$slurm_dir/munge.socket" ] && break; sleep 0.2; done
  [ -S "$slurm_dir/munge.socket" ] || { echo "munged did not start: $(tail -2 "$slurm_dir/munged.out")"; return 77; }
  slurmctld -D -i -f "$SLURM_CONF" >"$slurm_dir/slurmctld.out" 2>&1 &
  slurm_pids+=($!)
  slurmd -D -f "$SLURM_CONF" >"$slurm_dir/slurmd.out" 2>&1 &
  slurm_pids+=($!)
  slurm_wait_up 30 || { echo "the node did not come up: $(tail -2 "$slurm_dir/slurmctld.log" "$slurm_dir/slurmd.log" 2>&1)"; return 77; }
  return 0
}

# slurm_wait_empty SECONDS: until the queue is empty; 1 if it is not by then.
slurm_wait_empty() {
  local k
  for ((k = 0; k < $1 * 5; k++)); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  return 1
}

slurm_stop() {
  local pid
  if [ ${#slurm_pids[@]} -gt 0 ]; then
    scancel --full --signal=KILL --user=root >/dev/null 2>&1
    scancel --user=root >/dev/null 2>&1
    slurm_wait_empty 10
    for pid in "${slurm_pids[@]}"; do kill "$pid" 2>/dev/null; done
    for pid in "${slurm_pids[@]}"; do
      for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
      kill -9 "$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
    done
  fi
  slurm_pids=()
}
