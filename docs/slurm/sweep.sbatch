#!/bin/bash
# One shard of the sweep per array task. Slurm sets SLURM_ARRAY_TASK_ID/_MIN/_STEP/_COUNT,
# from which the bench binary takes its shard (K of N, printed to stderr and recorded in every
# result line with the host). Each shard writes its own file; a requeued or re-submitted task
# skips the rows its file already holds and redoes a half-written last line.
#SBATCH --job-name=pylic-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=results/sweep/%x-%A_%a.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
source docs/slurm/sweep-args.sh
mkdir -p results/sweep
srun "${BENCH}" "${ARGS[@]}" --out "${OUT}"
