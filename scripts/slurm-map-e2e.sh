#!/usr/bin/env bash
# End-to-end test of docs/map.md's cluster recipe on a one-node Slurm cluster
# on this machine: a job array of `mrlc map --shard K/N` tasks, then
# `mrlc map merge` as a job that depends on the array; the merged map.csv
# must be byte-identical to a local, unsharded `mrlc map` of the same grid.
#
#   bash scripts/slurm-map-e2e.sh
#
# Needs root (it installs Debian's slurm-wlm and munge when missing and runs
# their daemons). Everything else is private to a temporary folder: its own
# munge key and socket, its own slurm.conf (through SLURM_CONF, on ports
# other than Slurm's defaults), state, spool and logs; /etc is not touched.
# The daemons it starts are stopped and the folder removed on any exit.
#
# Environment: MRLC_E2E_TIMEOUT_S (default 600) bounds the wait for the jobs;
# MRLC_E2E_KEEP=1 keeps the temporary folder for a post-mortem.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
timeout_s=${MRLC_E2E_TIMEOUT_S:-600}
shards=4
grid=(--x kp=0.2:0.8:6 --y kd=0:0.04:5 --t-end 30)

start_time=$SECONDS
log() { printf 'slurm-map-e2e: %s\n' "$*" >&2; }
fail() {
    log "FAILED: $*"
    exit 1
}

[[ $(id -u) -eq 0 ]] || fail "must run as root (installs packages, runs the Slurm daemons)"

# ---------------------------------------------------------------- packages
need_install=()
for tool in slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client munged:munge; do
    command -v "${tool%%:*}" > /dev/null || need_install+=("${tool##*:}")
done
if ((${#need_install[@]})); then
    log "installing slurm-wlm and munge (missing: ${need_install[*]})"
    # Keep the packages' maintainer scripts from starting system-wide
    # daemons with the system configuration: only this script's run.
    policy=/usr/sbin/policy-rc.d
    own_policy=0
    if [[ ! -e $policy ]]; then
        printf '#!/bin/sh\nexit 101\n' > "$policy"
        chmod 755 "$policy"
        own_policy=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt_ok=1
    apt-get update -qq || apt_ok=0
    if ((apt_ok)); then
        apt-get install -y -qq -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold \
            slurm-wlm munge > /dev/null || apt_ok=0
    fi
    ((own_policy)) && rm -f "$policy"
    ((apt_ok)) || fail "apt-get could not install slurm-wlm and munge"
    for tool in slurmctld slurmd sbatch squeue scontrol munged; do
        command -v "$tool" > /dev/null || fail "$tool still missing after installing slurm-wlm and munge"
    done
fi

# ---------------------------------------------------------------- cleanup
tmp=$(mktemp -d /tmp/mrlc-slurm-e2e.XXXXXX)
chmod 700 "$tmp"
pids=()
cleanup() {
    local status=$?
    set +e
    if ((${#jobs_to_cancel[@]} && ${#pids[@]})); then
        scancel --quiet --full "${jobs_to_cancel[@]}" 2> /dev/null
        # Give cancelled steps a moment before their slurmd goes.
        sleep 1
    fi
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2> /dev/null
    done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2> /dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2> /dev/null
        wait "$pid" 2> /dev/null
    done
    if ((status != 0)); then
        for f in "$tmp"/log/*.log "$tmp"/work/logs/*.log; do
            [[ -f $f ]] || continue
            log "---- last lines of ${f#"$tmp"/}"
            tail -n 15 "$f" >&2
        done
    fi
    if [[ ${MRLC_E2E_KEEP:-0} == 1 ]]; then
        log "kept $tmp"
    else
        rm -rf "$tmp"
    fi
    exit "$status"
}
jobs_to_cancel=()
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------- build
log "building the release binary"
cd "$repo"
cargo build --release -p mrlc --quiet || fail "cargo build --release -p mrlc failed"
target_dir=${CARGO_TARGET_DIR:-$repo/target}
[[ $target_dir = /* ]] || target_dir=$repo/$target_dir
mrlc=$target_dir/release/mrlc
[[ -x $mrlc ]] || fail "no binary at $mrlc"

# ---------------------------------------------------------------- munge
mkdir -p "$tmp/munge" "$tmp/log" "$tmp/state" "$tmp/spool" "$tmp/work/logs"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
munged --foreground --force \
    --key-file="$tmp/munge/munge.key" \
    --socket="$socket" \
    --pid-file="$tmp/munge/munged.pid" \
    --seed-file="$tmp/munge/munged.seed" \
    --log-file="$tmp/log/munged.log" > "$tmp/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
    [[ -S $socket ]] && break
    kill -0 "${pids[0]}" 2> /dev/null || fail "munged exited at start"
    sleep 0.1
done
[[ -S $socket ]] || fail "munged did not create its socket in 10 s"
if command -v munge > /dev/null && command -v unmunge > /dev/null; then
    munge --socket="$socket" -n | unmunge --socket="$socket" > /dev/null ||
        fail "munge credentials do not round-trip through munged"
fi

# ---------------------------------------------------------------- slurm
# The node as slurmd sees it (its real CPUs, sockets, cores, threads and
# memory), minus the uptime.
node_line=$(slurmd -C | grep '^NodeName=' | sed 's/ UpTime=.*//') ||
    fail "slurmd -C did not describe this node"
node=$(sed 's/^NodeName=\([^ ]*\).*/\1/' <<< "$node_line")
cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<< "$node_line")
[[ -n $node && -n $cpus ]] || fail "could not read the node name and CPU count from: $node_line"
mkdir -p "$tmp/spool/$node"

free_port() {
    local port=$1
    while (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null; do
        port=$((port + 1))
    done
    echo "$port"
}
ctld_port=$(free_port 16817)
slurmd_port=$(free_port $((ctld_port + 1)))

export SLURM_CONF=$tmp/slurm.conf
cat > "$SLURM_CONF" << EOF
# One-node cluster of scripts/slurm-map-e2e.sh: controller and compute node
# on this host.
ClusterName=mrlc-e2e
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool/%n
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerParameters=kill_invalid_depend
ReturnToService=2
MinJobAge=3600
MpiDefault=none
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=e2e Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" > "$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$tmp/log/slurmd.out" 2>&1 &
pids+=($!)

log "waiting for node $node ($cpus CPUs) to come up"
state=""
for _ in $(seq 120); do
    for pid in "${pids[@]}"; do
        kill -0 "$pid" 2> /dev/null || fail "a daemon exited at start (see the logs below)"
    done
    state=$(sinfo -h -n "$node" -o '%T' 2> /dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || fail "node $node is '${state:-unreachable}' after 60 s, not idle"
log "cluster up after $((SECONDS - start_time)) s"

# ---------------------------------------------------------------- jobs
work=$tmp/work
cd "$work"
# docs/map.md's map.sbatch and merge.sbatch, with this test's grid, shard
# count and one CPU per task (a small machine runs them side by side).
cat > map.sbatch << EOF
#!/bin/bash
#SBATCH --job-name=mrlc-map
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --requeue
#SBATCH --output=logs/map-%A_%a.log
set -euo pipefail
SHARDS=$shards
"$mrlc" map ${grid[*]} \\
    --threads "\$SLURM_CPUS_PER_TASK" \\
    --shard "\$SLURM_ARRAY_TASK_ID/\$SHARDS" \\
    --out "shards/\$SLURM_ARRAY_TASK_ID" --no-plot
EOF
cat > merge.sbatch << EOF
#!/bin/bash
#SBATCH --job-name=mrlc-map-merge
#SBATCH --time=00:05:00
#SBATCH --output=logs/merge-%j.log
set -euo pipefail
"$mrlc" map merge shards/* --out map --no-plot
EOF

array=$(sbatch --parsable --chdir="$work" map.sbatch) || fail "sbatch of the array was refused"
array=${array%%;*}
jobs_to_cancel+=("$array")
merge=$(sbatch --parsable --chdir="$work" --dependency=afterok:"$array" merge.sbatch) ||
    fail "sbatch of the merge was refused"
merge=${merge%%;*}
jobs_to_cancel+=("$merge")
log "submitted array job $array ($shards tasks) and merge job $merge"

# The local reference, computed while the cluster works.
"$mrlc" map "${grid[@]}" --out "$tmp/local" --no-plot > "$tmp/log/local.log" 2>&1 ||
    fail "the local mrlc map failed"

deadline=$((SECONDS + timeout_s))
while :; do
    pending=$(squeue -h -j "$array,$merge" -o '%i %T' 2> /dev/null || true)
    [[ -z $pending ]] && break
    ((SECONDS < deadline)) || fail "jobs still queued after ${timeout_s} s: $(tr '\n' ';' <<< "$pending")"
    sleep 1
done

# Every array task and the merge must have completed (scontrol keeps the
# final records for MinJobAge; there is no accounting daemon for sacct).
states=$(scontrol -o show job "$array" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
[[ $(grep -c . <<< "$states") -eq $shards ]] ||
    fail "expected $shards array task records, found: $(tr '\n' ' ' <<< "$states")"
bad=$(grep -vx COMPLETED <<< "$states" || true)
[[ -z $bad ]] || fail "array tasks did not all complete: $(tr '\n' ' ' <<< "$states")"
merge_state=$(scontrol -o show job "$merge" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
[[ $merge_state == COMPLETED ]] || fail "merge job $merge ended ${merge_state:-without a record}"

[[ -f $work/map/map.csv ]] || fail "the merge wrote no map/map.csv"
[[ -f $tmp/local/map.csv ]] || fail "the local run wrote no map.csv"
cmp "$work/map/map.csv" "$tmp/local/map.csv" ||
    fail "merged map.csv differs from the local map.csv"

log "PASSED: merged map.csv of $shards Slurm shards ($(($(wc -l < "$tmp/local/map.csv") - 1)) points) is byte-identical to the local run ($((SECONDS - start_time)) s)"
