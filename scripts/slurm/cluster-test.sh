#!/usr/bin/env bash
# Brings up a real single-node Slurm cluster on this machine without systemd (munged as the
# munge user with a generated key, slurmctld and slurmd as root from a generated slurm.conf for
# localhost, state and spool in a temporary folder), then:
#  1. submits a 4-task array sweep and its merge with scripts/slurm/submit.sh, waits (bounded)
#     and checks the merged report equals the single-machine report byte for byte;
#  2. kills a running task of a second sweep, re-submits that task alone and checks it computed
#     only the configurations it had not finished and that the sweep merges byte-identical;
#     then submits the whole sweep again and checks it computes nothing.
# Every daemon it started is stopped on exit (trap EXIT) and it checks nothing is left running.
# Needs root; installs Debian's slurm-wlm and munge if missing. RTACCEL names the binary
# (default: a debug build of this repository).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
started=$(date +%s)
say() { echo "cluster-test [$(($(date +%s) - started)) s]: $*"; }
die() {
    echo "cluster-test: FAILED: $*" >&2
    exit 1
}
[ "$(id -u)" = 0 ] || die "needs root (slurmd runs jobs as any user; munged runs as munge)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    apt-get install -y -q slurm-wlm munge >/dev/null
fi
if [ -z "${RTACCEL:-}" ]; then
    # The rtaccel that `cargo test --workspace` builds (CI runs this script after it, so this is
    # no work there): a `cargo build -p testbenches` resolves the dependencies' features
    # without the dev-dependencies and would compile the workspace again.
    (cd "$repo" && cargo test -q --workspace --no-run)
    RTACCEL=${CARGO_TARGET_DIR:-$repo/target}/debug/rtaccel
    say "built $RTACCEL"
fi
[ -x "$RTACCEL" ] || die "no rtaccel binary at $RTACCEL"
export RTACCEL

work=$(mktemp -d /tmp/rtaccel-slurm.XXXXXX)
chmod 0755 "$work"
pids=()

# Processes whose working directory or open files are inside $work (the daemons, job steps).
inside_work() {
    find /proc/[0-9]*/cwd /proc/[0-9]*/fd -maxdepth 1 \( -lname "$work" -o -lname "$work/*" \) \
        2>/dev/null | cut -d/ -f3 | sort -un | grep -vx -e $$ -e "$BASHPID" || true
}

cleanup() {
    local status=$? pid left i
    trap - EXIT
    cd /
    # Jobs still queued or running on this cluster (it is ours alone) are cancelled first.
    if [ -n "${SLURM_CONF:-}" ] && [ -e "$SLURM_CONF" ] && [ ${#pids[@]} -ge 3 ]; then
        left=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
        if [ -n "${left// /}" ]; then
            # shellcheck disable=SC2086
            scancel --quiet $left 2>/dev/null || true
            for _ in $(seq 100); do
                [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
                sleep 0.1
            done
        fi
    fi
    # Stop slurmd, slurmctld, then munged: TERM, then KILL after 10 s.
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        pid=${pids[i]}
        kill -TERM "$pid" 2>/dev/null || continue
        for _ in $(seq 100); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    # Job steps a stopped slurmd left behind.
    left=$(inside_work)
    if [ -n "$left" ]; then
        echo "cluster-test: ending leftover processes $left" >&2
        # shellcheck disable=SC2086
        kill -KILL $left 2>/dev/null || true
        sleep 0.5
    fi
    left=$(inside_work)
    if [ -n "$left" ]; then
        echo "cluster-test: still running: $left" >&2
        status=1
    else
        echo "cluster-test: every daemon stopped, nothing left running"
    fi
    if [ "$status" != 0 ]; then
        for f in "$work"/log/*.log; do
            [ -e "$f" ] && { echo "--- $f (last lines)"; tail -n 20 "$f"; } >&2
        done
    fi
    if [ -n "${KEEP:-}" ]; then
        echo "cluster-test: kept $work"
    else
        rm -rf "$work"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP

# A free TCP port on localhost.
free_port() {
    local p
    for _ in $(seq 50); do
        p=$((20000 + RANDOM % 20000))
        if ! (echo >"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
            echo "$p"
            return
        fi
    done
    die "no free port"
}

# munge: a generated key, munged as the munge user on a socket of its own.
install -d -o munge -g munge -m 0755 "$work/munge"
install -d -m 0755 "$work/log" "$work/etc" "$work/state" "$work/spool" "$work/run"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$work/munge/munge.key"
chmod 0400 "$work/munge/munge.key"
socket=$work/munge/munge.socket
setpriv --reuid=munge --regid=munge --init-groups -- munged --foreground \
    --key-file="$work/munge/munge.key" --socket="$socket" \
    --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
    --seed-file="$work/munge/munged.seed" >"$work/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
    [ -S "$socket" ] && break
    kill -0 "${pids[0]}" 2>/dev/null || { cat "$work/log/munged.out" >&2; die "munged did not start"; }
    sleep 0.1
done
munge --socket="$socket" --no-input | unmunge --socket="$socket" >/dev/null ||
    die "munge credentials do not round-trip"

# slurm.conf for one node, localhost, as many CPUs as this machine has.
export SLURM_CONF=$work/etc/slurm.conf
cpus=$(nproc)
cat >"$SLURM_CONF" <<CONF
ClusterName=rtaccel-test
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MailProg=/bin/true
MinJobAge=3600
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
pids+=($!)
state=
for _ in $(seq 300); do
    state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    for pid in "${pids[@]}"; do
        kill -0 "$pid" 2>/dev/null || die "a daemon exited (pid $pid)"
    done
    sleep 0.1
done
[ "$state" = idle ] || die "the node is not idle after 30 s (state: ${state:-none})"
say "cluster up: munged, slurmctld, slurmd (pids ${pids[*]}), $cpus CPUs, $(sinfo --version)"

# Waits (at most $2 s) until job $1 (a job or a whole array) has left the queue.
wait_gone() {
    local t0
    t0=$(date +%s)
    while [ -n "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; do
        [ $(($(date +%s) - t0)) -lt "$2" ] || die "job $1 still queued after $2 s: $(squeue -j "$1")"
        sleep 0.2
    done
}
# The state Slurm records for job $1 (COMPLETED, FAILED, CANCELLED, ...).
job_state() { scontrol show job "$1" -o | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort -u | paste -sd,; }
same_report() {
    for f in report.md report.csv error-vs-speed.png; do
        cmp "$1/$f" "$2/$f" || die "$f differs between $1 and $2"
    done
}
# The tally a task printed: "computed skipped".
tally() { sed -n 's/^shard [0-9]*\/[0-9]*: \([0-9]*\) configurations computed, \([0-9]*\) skipped.*/\1 \2/p' "$1"; }
results() { find "$1/results" -name '*.json' -printf '%f\n' | sort; }

cd "$work/run"
cp "$repo/scenes/seed.pov" seed.pov
axes=(--formats "f64,q16.16,q8.24" --presets "seed-parallel,pipelined"
    --algorithms "textbook,robust" --fidelities "at,lt")

# 1. A 4-task array at 24x18 and its merge, against the single-machine report.
sweep=(seed.pov --size 24x18 "${axes[@]}")
"$RTACCEL" report "${sweep[@]}" --out single 2>single.log
say "single-machine report: $(grep -c '^\[' single.log) configurations"
read -r array merge < <("$repo/scripts/slurm/submit.sh" -n 4 -k 2 sweep "${sweep[@]}")
[ -n "${merge:-}" ] || die "submit.sh submitted nothing"
t0=$(date +%s)
wait_gone "$merge" 120
[ "$(job_state "$merge")" = COMPLETED ] || {
    cat sweep/logs/* >&2
    die "merge job $merge: $(job_state "$merge")"
}
[ "$(job_state "$array")" = COMPLETED ] || die "array $array: $(job_state "$array")"
say "array $array (4 tasks) and merge $merge completed in $(($(date +%s) - t0)) s"
same_report single sweep/report
for i in 0 1 2 3; do
    [ "$(tally "sweep/logs/sweep-${array}_$i.out")" = "6 0" ] ||
        die "task $i: $(cat "sweep/logs/sweep-${array}_$i.out")"
done
say "merged report byte-identical to the single-machine report (report.md, report.csv, error-vs-speed.png)"

# 2. Kill a running task, re-submit, resume. One task at a time (%1), at a size whose
# configurations take long enough to kill task 0 between two of them.
sweep=(seed.pov --size 128x96 "${axes[@]}")
"$RTACCEL" report "${sweep[@]}" --out single-big 2>/dev/null
read -r array merge < <("$repo/scripts/slurm/submit.sh" -n 4 -k 1 resume "${sweep[@]}")
[ -n "${merge:-}" ] || die "submit.sh submitted nothing"
t0=$(date +%s)
# Task 0 runs alone: once the reference's timing and two configurations are stored, kill it.
until [ -d resume/results ] && [ "$(results resume | wc -l)" -ge 3 ]; do
    [ $(($(date +%s) - t0)) -lt 60 ] || die "task 0 stored no result in 60 s"
    sleep 0.02
done
scancel --signal=KILL --full "${array}_0"
wait_gone "$array" 120
wait_gone "$merge" 30
[ ! -e resume/shard-0-of-4.json ] || die "task 0 finished before it was killed"
[ "$(job_state "${array}_0")" != COMPLETED ] || die "task 0 completed before it was killed"
[ ! -e resume/report ] || die "the merge ran after a killed task"
before=$(results resume)
kept=$(echo "$before" | wc -l)
mkdir -p resume/kept && cp resume/results/*.json resume/kept/
say "task 0 killed ($(job_state "${array}_0")), merge $(job_state "$merge"), $kept results stored"
configurations_kept=$(grep -l '"kind": "configuration"' resume/kept/*.json | wc -l)
# Tasks 1..3 finished (18 configurations): the rest of the kept ones are task 0's.
kept0=$((configurations_kept - 18))
if [ "$kept0" -lt 1 ] || [ "$kept0" -ge 6 ]; then
    die "task 0 kept $kept0 of its 6 configurations"
fi

# The killed task alone, as the docs say: a one-task array with its slice given.
retry=$(sbatch --parsable --array=0 --output=resume/logs/retry-%A_%a.out \
    "$repo/scripts/slurm/sweep.sbatch" resume "${sweep[@]}" --shard 0/4)
merge2=$(sbatch --parsable --dependency="afterok:$retry" --kill-on-invalid-dep=yes \
    --output=resume/logs/merge-%j.out "$repo/scripts/slurm/merge.sbatch" resume)
wait_gone "$merge2" 120
[ "$(job_state "$merge2")" = COMPLETED ] || {
    cat resume/logs/* >&2
    die "merge job $merge2: $(job_state "$merge2")"
}
read -r c s < <(tally "resume/logs/retry-${retry}_0.out")
[ "$c $s" = "$((6 - kept0)) $kept0" ] ||
    die "re-submitted task 0: $c computed, $s skipped; expected $((6 - kept0)) and $kept0"
# Everything stored before the re-submission is untouched.
for f in $before; do
    cmp "resume/kept/$f" "resume/results/$f" || die "$f was computed again"
done
same_report single-big resume/report
say "re-submitted task 0 resumed: $c computed, $s skipped (kept from before the kill); merged report byte-identical"

# The whole sweep submitted again computes nothing and merges the same report.
read -r array3 merge3 < <("$repo/scripts/slurm/submit.sh" -n 4 -k 2 resume "${sweep[@]}")
[ -n "${merge3:-}" ] || die "submit.sh submitted nothing"
wait_gone "$merge3" 120
[ "$(job_state "$merge3")" = COMPLETED ] || die "merge job $merge3: $(job_state "$merge3")"
for i in 0 1 2 3; do
    [ "$(tally "resume/logs/sweep-${array3}_$i.out")" = "0 6" ] ||
        die "task $i of the repeated sweep: $(cat "resume/logs/sweep-${array3}_$i.out")"
done
same_report single-big resume/report
say "the whole sweep submitted again: 0 computed, 24 skipped; merged report byte-identical"
say "passed in $(($(date +%s) - started)) s"
