#!/usr/bin/env bash
# A Slurm job array that fits every keypoint file of a list, one share of it per task:
#   sbatch --array=0-$((N - 1)) tools/slurm/fit_array.sbatch LIST OUT [kinefit fit options...]
#   kinefit summary OUT --inputs LIST          # afterwards: one CSV row per input
# Task I of N fits the inputs k of LIST with k mod N == I (kinefit fit --shard slurm) into
# OUT/<stem>/, the same files an unsharded `kinefit fit --inputs LIST --out OUT` writes. With
# --resume a task that is requeued (preemption, a node failure, the time limit's SIGTERM) skips
# what it already finished. Any --array works (1-8, 0-14:2): the task's place in the array is
# what counts. KINEFIT names the executable; default: kinefit on the PATH, else build/kinefit
# in the folder sbatch was run from.
#SBATCH --job-name=kinefit-fit
#SBATCH --cpus-per-task=1
#SBATCH --output=kinefit-fit-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-N fit_array.sbatch LIST OUT [kinefit fit options...]" >&2
  exit 2
fi
list=$1
out=$2
shift 2
kinefit=${KINEFIT:-$(command -v kinefit || echo "${SLURM_SUBMIT_DIR:-.}/build/kinefit")}
exec "$kinefit" fit --inputs "$list" --out "$out" --shard slurm --resume --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
