#!/usr/bin/env bash
# A real Slurm on this machine, and the study submitted to it as a user would: a one-node
# cluster (munged, slurmctld, slurmd started as plain processes with a generated
# slurm.conf, state and spool in a temporary folder), then docs/examples/slurm-array.sh
# submitted with sbatch (4 array tasks) and a merge job after it (afterok), whose merged
# summary.json must equal one unsharded run's bytes, for each suite given. Then, on the
# first, a cluster's faults: one task cancelled and one on a hung node killed at its time
# limit leave the others' shards whole, the merge job never runs and a merge by hand names
# the missing shards, and those tasks submitted again mend the study to the same bytes.
#
#   bash bench/slurm.sh [SUITE...]      default: the default suite, then the library of glTF
#                                       assets (assets/library/library.json)
#   BUILD=dev bash bench/slurm.sh quick CI: the debug binary (what `cargo test` built)
#   SLURM_WAIT=600                      the most seconds any one wait may take
#
# Needs root (it installs slurm-wlm and munge with apt when they are missing and runs the
# daemons as root). It stops exactly the daemons it started, on success, failure or Ctrl-C.
# Exit 0: every check held; 1: a check failed; 2: the cluster or the build did not start.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
suites=("$@")
[ ${#suites[@]} -gt 0 ] || suites=(default assets/library/library.json)
# A suite file is found from the job's folder by its absolute path.
for k in "${!suites[@]}"; do
    if [ -f "${suites[k]}" ]; then suites[k]=$(realpath "${suites[k]}"); fi
done
wait_limit=${SLURM_WAIT:-900}

if ! command -v munged >/dev/null || ! command -v slurmctld >/dev/null || ! command -v sbatch >/dev/null; then
    echo "== installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    { apt-get update -q && apt-get install -y -q slurm-wlm munge; } >/dev/null || exit 2
fi

echo "== building shading-study (${BUILD:-release})"
if [ "${BUILD:-release}" = dev ]; then
    cargo build --quiet && bin=$root/target/debug
else
    cargo build --quiet --release && bin=$root/target/release
fi || exit 2
export PATH="$bin:$PATH"

work=$(mktemp -d /tmp/shading-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cluster_up=
stop() {
    status=$?
    trap - EXIT INT TERM
    if [ -n "$cluster_up" ]; then
        scancel --quiet --user="$(id -un)" 2>/dev/null || true
        sleep 1
    fi
    # Job steps (slurmstepd) are ours when they read our slurm.conf; then the daemons,
    # last started first.
    for pid in $(pgrep -x slurmstepd || true); do
        if { tr '\0' '\n' <"/proc/$pid/environ"; } 2>/dev/null | grep -qx "SLURM_CONF=$work/slurm.conf"; then
            kill "$pid" 2>/dev/null || true
        fi
    done
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2>/dev/null || true
        wait "${pids[i]}" 2>/dev/null || true
    done
    if [ "$status" -ne 0 ] && [ -d "$work" ]; then
        for log in slurmctld slurmd munged; do
            [ -s "$work/$log.log" ] && { echo "-- last lines of $log.log"; tail -n 15 "$work/$log.log"; }
        done
    fi
    rm -rf "$work"
    exit "$status"
}
trap stop EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() { echo "FAILED: $*" >&2; exit 1; }

# Waits until `$1` (a command) succeeds, at most wait_limit seconds; `$2` names what.
wait_for() {
    local deadline=$(($(date +%s) + wait_limit))
    until eval "$1"; do
        if [ "$(date +%s)" -ge "$deadline" ]; then
            echo "waited ${wait_limit} s for $2" >&2
            return 1
        fi
        sleep 1
    done
}

echo "== starting a one-node Slurm in $work"
host=$(hostname -s)
mkdir -p "$work/state" "$work/spool"
mungekey --create --keyfile="$work/munge.key" --force
munged --foreground --force --socket="$work/munge.socket" --key-file="$work/munge.key" \
    --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed" \
    >"$work/munged.out" 2>&1 &
pids+=($!)
wait_for "[ -S '$work/munge.socket' ]" "munged's socket" || exit 2

# The node as slurmd finds it (CPUs, sockets, memory), its address this machine's loopback.
node=$(slurmd -C | head -n 1)
cat >"$work/slurm.conf" <<CONF
ClusterName=shading-study
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$(id -un)
SlurmctldPort=${SLURM_PORT:-6817}
SlurmdPort=$((${SLURM_PORT:-6817} + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=3600
# A task past its time limit is killed 5 s after its SIGTERM (default 30 s).
KillWait=5
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -c -i >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$host" >"$work/slurmd.out" 2>&1 &
pids+=($!)
cluster_up=1
wait_for "sinfo -h -o %T 2>/dev/null | grep -qx idle" "the node to be idle in sinfo" || exit 2
sinfo

# What Slurm reports of a job, one line a task: id, array task, state, exit code, run time.
states() {
    scontrol -o show job "$1" | awk '{
        delete v
        for (i = 1; i <= NF; i++) { k = $i; sub(/=.*/, "", k); val = $i; sub(/^[^=]*=/, "", val); v[k] = val }
        printf "job %s task %s: %s exit=%s run=%s on %s\n", v["JobId"], (v["ArrayTaskId"] == "" ? "-" : v["ArrayTaskId"]),
            v["JobState"], v["ExitCode"], v["RunTime"], v["NodeList"]
    }'
}
count_in() { states "$1" | grep -c ": $2 " || true; }
done_jobs() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
millis() { echo $(($(date +%s%N) / 1000000)); }


# The example's 4 tasks and the afterok merge against one unsharded run, for suite $1.
study_on_slurm() {
    local suite=$1 folder=$2 start unsharded sharded array merge
    echo "== $suite: one unsharded run"
    start=$(millis)
    shading-study run --suite "$suite" --quiet --out "$folder/unsharded"
    unsharded=$(($(millis) - start))
    echo "== $suite: the example array job, as a user submits it, and its merge"
    mkdir -p "$folder/study" && cd "$folder/study"
    start=$(millis)
    array=$(sbatch --parsable --export=ALL,STUDY_SUITE="$suite" "$root/docs/examples/slurm-array.sh")
    merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=shading-study-merge \
        --wrap "shading-study merge --quiet shards/* --out merged")
    wait_for "done_jobs $array" "array job $array" || fail "the array did not finish"
    sharded=$(($(millis) - start))
    wait_for "done_jobs $merge" "merge job $merge" || fail "the merge job did not finish"
    states "$array"
    states "$merge"
    [ "$(count_in "$array" 'COMPLETED exit=0:0')" = 4 ] || fail "not every array task completed"
    [ "$(count_in "$merge" 'COMPLETED exit=0:0')" = 1 ] || fail "the merge job did not complete"
    cmp merged/summary.json "$folder/unsharded/summary.json" || fail "the merged summary.json differs from one run's"
    echo "merged summary.json = one unsharded run's, byte for byte"
    printf 'wall time: unsharded %d.%03d s; the array of 4 tasks on %s CPUs, submission to last task, %d.%03d s\n' \
        $((unsharded / 1000)) $((unsharded % 1000)) "$(nproc)" $((sharded / 1000)) $((sharded % 1000))
    cd "$root"
}

k=0
for suite in "${suites[@]}"; do
    k=$((k + 1))
    study_on_slurm "$suite" "$work/suite-$k"
done

suite=${suites[0]}
unsharded="$work/suite-1/unsharded"
echo "== $suite: faults: task 3 cancelled, task 2 on a node that hangs until its time limit"
mkdir "$work/faults" && cd "$work/faults"
# A node that hangs: on task 2 the study starts and is stopped at once (as a process stuck
# in a driver is), so Slurm ends the task at its time limit, set to one minute for it alone.
mkdir hanging-node
cat >hanging-node/shading-study <<SCRIPT
#!/usr/bin/env bash
[ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] || exec "$bin/shading-study" "\$@"
"$bin/shading-study" "\$@" & study=\$!
kill -STOP "\$study"
while kill -0 "\$study" 2>/dev/null; do sleep 1; done
SCRIPT
chmod +x hanging-node/shading-study
# Held, so task 3 is cancelled before it starts, whatever the machine's speed.
array=$(sbatch --parsable --hold --export=ALL,STUDY_SUITE="$suite",PATH="$PWD/hanging-node:$PATH" \
    "$root/docs/examples/slurm-array.sh")
scancel "${array}_3"
scontrol update JobId="${array}_2" TimeLimit=1
# A task cancelled before it starts leaves the array (without accounting, Slurm keeps no
# record of it): the array's pending tasks say so, and the controller's log.
pending=$(squeue -h -r -j "$array" -o %K | sort -n | tr '\n' ' ')
echo "array $array, task 3 cancelled: tasks ${pending}pending"
[ "$pending" = "1 2 4 " ] || fail "task 3 is still in the array (pending: $pending)"
grep -q "REQUEST_KILL_JOB JobId=${array}_3 " "$work/slurmctld.log" || fail "slurmctld did not cancel task 3"
scontrol release "$array"
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=shading-study-merge \
    --wrap "shading-study merge --quiet shards/* --out merged")
wait_for "done_jobs $array" "array job $array" || fail "the array did not finish"
states "$array"
[ "$(count_in "$array" 'COMPLETED exit=0:0')" = 2 ] || fail "tasks 1 and 4 did not complete"
states "$array" | grep -q "task 2: TIMEOUT " || fail "task 2 was not ended by its time limit"
grep -q "Time limit exhausted for JobId=${array}_2" "$work/slurmctld.log" || fail "slurmctld did not time task 2 out"
[ ! -e shards/2 ] && [ ! -e shards/3 ] && [ -f shards/1/shard.json ] && [ -f shards/4/shard.json ] ||
    fail "shards 1 and 4 are not whole, or a task that did not finish wrote something"
wait_for "scontrol -o show job $merge | grep -q 'Reason=DependencyNeverSatisfied'" "the merge job to be held for good" ||
    fail "the merge job after a failed array is not held for good"
echo "merge job $merge: $(scontrol -o show job "$merge" | grep -Eo 'JobState=[A-Z]+ Reason=[A-Za-z]+')"
scancel "$merge"
status=0
shading-study merge --quiet shards/* --out merged 2>refusal.txt || status=$?
cat refusal.txt
[ "$status" = 2 ] || fail "a merge without shards 2 and 3 exited $status, not 2"
grep -q 'shards 2/4, 3/4 missing' refusal.txt || fail "the merge's refusal does not name shards 2/4 and 3/4"
[ ! -e merged ] || fail "the refused merge wrote $PWD/merged"
again=$(sbatch --parsable --array=2-3 --export=ALL,STUDY_SUITE="$suite" "$root/docs/examples/slurm-array.sh")
wait_for "done_jobs $again" "the resubmitted tasks $again" || fail "the resubmitted tasks did not finish"
states "$again"
[ "$(count_in "$again" 'COMPLETED exit=0:0')" = 2 ] || fail "the resubmitted tasks did not complete"
shading-study merge --quiet shards/* --out merged
cmp merged/summary.json "$unsharded/summary.json" || fail "the mended study's summary.json differs from one run's"
echo "mended: merged summary.json = one unsharded run's, byte for byte"
echo "== Slurm: every check held"
