#!/bin/bash
# Build once, submit the array, and the merge to run when every array task has ended (afterany:
# a failed shard shows up as missing rows; re-submit sweep.sbatch and it resumes).
set -euo pipefail
cargo build --release --bin marble-maze-bench --bin sweep
mkdir -p results/sweep
jid=$(sbatch --parsable docs/slurm/sweep.sbatch)
sbatch --dependency="afterany:${jid}" docs/slurm/merge.sbatch
