# A one-node Slurm cluster in a temporary folder, for tests and benchmarks (sourced by bash).
# slurm_start DIR: munged, slurmctld and slurmd with a generated slurm.conf under DIR, on free
# localhost ports; exports SLURM_CONF; fails with a message unless the node is idle within 30 s.
# slurm_stop: stops the three daemons by their process ids.

slurm_fail() { echo "one_node_slurm: $*" >&2; return 1; }

slurm_free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1]); s.close()'
}

slurm_write_conf() {
  local dir=$1 node=$2 ctld_port=$3 slurmd_port=$4
  cat > "$dir/slurm.conf" <<CONF
ClusterName=texflattest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
KillWait=2
SchedulerTimeSlice=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
}

slurm_start() {
  SLURM_DIR=$1
  mkdir -p "$SLURM_DIR/state" "$SLURM_DIR/spool"
  chmod 700 "$SLURM_DIR"
  local node
  node=$(hostname -s)
  dd if=/dev/urandom of="$SLURM_DIR/munge.key" bs=1024 count=1 status=none && chmod 400 "$SLURM_DIR/munge.key"
  munged -f -F --key-file="$SLURM_DIR/munge.key" --socket="$SLURM_DIR/munge.sock" --pid-file="$SLURM_DIR/munged.pid" \
    --log-file="$SLURM_DIR/munged.log" --seed-file="$SLURM_DIR/munge.seed" 2>>"$SLURM_DIR/munged.err" &
  MUNGED_PID=$!
  slurm_write_conf "$SLURM_DIR" "$node" "$(slurm_free_port)" "$(slurm_free_port)"
  export SLURM_CONF=$SLURM_DIR/slurm.conf
  for _ in $(seq 50); do [ -S "$SLURM_DIR/munge.sock" ] && break; sleep 0.1; done
  [ -S "$SLURM_DIR/munge.sock" ] || { cat "$SLURM_DIR/munged.err" >&2; slurm_fail "munged did not start"; return 1; }
  slurmctld -D -i -f "$SLURM_CONF" 2>>"$SLURM_DIR/slurmctld.err" &
  SLURMCTLD_PID=$!
  slurmd -D -f "$SLURM_CONF" -N "$node" 2>>"$SLURM_DIR/slurmd.err" &
  SLURMD_PID=$!
  for _ in $(seq 60); do
    sinfo -h -N -o '%T' 2>/dev/null | grep -q '^idle' && return 0
    sleep 0.5
  done
  tail -5 "$SLURM_DIR"/slurmctld.log "$SLURM_DIR"/slurmd.log "$SLURM_DIR"/*.err >&2
  slurm_fail "the node did not become idle within 30 s"
}

slurm_stop() {
  local pid
  for pid in ${SLURMD_PID:-} ${SLURMCTLD_PID:-} ${MUNGED_PID:-}; do kill "$pid" 2>/dev/null || true; done
  for pid in ${SLURMD_PID:-} ${SLURMCTLD_PID:-} ${MUNGED_PID:-}; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  SLURMD_PID= SLURMCTLD_PID= MUNGED_PID=
}
