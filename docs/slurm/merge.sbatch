#!/bin/bash
# After the array: combine the shard files (duplicates dropped, two different results of one
# row an error, missing rows listed with exit status 2), print the table and the load range.
#SBATCH --job-name=pylic-sweep-merge
#SBATCH --time=00:10:00
#SBATCH --output=results/sweep/%x-%j.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
source docs/slurm/sweep-args.sh
"${BENCH}" "${ARGS[@]}" --list > results/sweep/rows.txt
target/release/sweep merge --rows results/sweep/rows.txt --out "${MERGED}" results/sweep/*-of-*.jsonl
"${BENCH}" "${ARGS[@]}" --out "${MERGED}" --table
target/release/sweep load "${MERGED}"
