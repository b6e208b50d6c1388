#!/usr/bin/env bash
#SBATCH --job-name=rtaccel-merge
#SBATCH --cpus-per-task=1
# Joins the slices a sweep array wrote into OUT into the report in OUT/report:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch OUT
#
# It refuses slices of different sweeps (scene file, rtaccel version, size, axes) and names the
# configurations no slice has (exit 2). RTACCEL names the binary (default: rtaccel on PATH).
set -euo pipefail
if [ $# -ne 1 ]; then
    echo "usage: sbatch --dependency=afterok:ARRAY_JOB_ID $0 OUT" >&2
    exit 2
fi
exec "${RTACCEL:-rtaccel}" report --merge "$1" --out "$1/report"
