#!/usr/bin/env bash
#SBATCH --job-name=rtaccel-sweep
#SBATCH --cpus-per-task=1
# One slice of an `rtaccel report` sweep per task of a Slurm job array:
#
#   sbatch --array=0-7%4 scripts/slurm/sweep.sbatch OUT SCENE [report options...]
#
# rtaccel takes the slice from the task's variables: shard
# SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT. Each configuration's
# result goes into OUT/results/ as it is done, then the slice into OUT/shard-I-of-N.json; a
# re-submitted task skips the complete results. OUT and SCENE are read from the submission
# directory (a file system every node sees). RTACCEL names the binary (default: rtaccel on
# PATH); the threads are the task's CPUs (--cpus-per-task).
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 OUT SCENE [report options...]" >&2
    exit 2
fi
out=$1
shift
exec "${RTACCEL:-rtaccel}" report "$@" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}"
