#!/usr/bin/env bash
# Submits an `rtaccel report` sweep as a Slurm job array of N slices (at most K running at
# once) and its merge, which runs once every slice has succeeded:
#
#   scripts/slurm/submit.sh [-n N] [-k K] OUT SCENE [report options...]
#
# e.g. scripts/slurm/submit.sh -n 8 -k 4 sweep scenes/seed.pov --size 80x60
# The report lands in OUT/report, the jobs' logs in OUT/logs. Submitting the same command again
# re-runs the slices, each skipping the configurations already complete in OUT/results.
# RTACCEL names the binary (default: rtaccel on PATH); sbatch's own variables (SBATCH_PARTITION,
# SBATCH_ACCOUNT, SBATCH_TIMELIMIT, ...) apply to both jobs. Prints "ARRAY_JOB_ID MERGE_JOB_ID".
set -euo pipefail
usage() {
    echo "usage: $0 [-n N] [-k K] OUT SCENE [report options...]" >&2
    exit 2
}
shards=4
limit=
while getopts "n:k:h" opt; do
    case $opt in
    n) shards=$OPTARG ;;
    k) limit=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 2 ] || usage
case $shards in '' | *[!0-9]* | 0) echo "$0: -n $shards: need a count of at least 1" >&2; exit 2 ;; esac
case $limit in *[!0-9]*) echo "$0: -k $limit: need a whole number" >&2; exit 2 ;; esac
out=$1
here=$(cd "$(dirname "$0")" && pwd)
# The jobs run a copy of the scripts: they get the binary by its absolute path.
RTACCEL=$(command -v "${RTACCEL:-rtaccel}") || { echo "$0: no rtaccel binary (set RTACCEL)" >&2; exit 2; }
export RTACCEL
mkdir -p "$out/logs"
array=$(sbatch --parsable --array="0-$((shards - 1))${limit:+%$limit}" \
    --output="$out/logs/sweep-%A_%a.out" "$here/sweep.sbatch" "$@")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --output="$out/logs/merge-%j.out" "$here/merge.sbatch" "$out")
merge=${merge%%;*}
echo "sweep: array job $array ($shards slices), merge: job $merge (after every slice succeeds)" >&2
echo "$array $merge"
