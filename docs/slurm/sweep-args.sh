# The sweep both jobs run: the same arguments give the same rows (and row keys), so the
# array's shards and the merge step must read them from one place.
# Threads are part of every row's config hash: keep them fixed, not "one per core".
BENCH=target/release/marble-maze-bench
ARGS=(--budget 60 --threads 2 --planner-seeds 0,1,2 --methods pylic,cem --quiet)
OUT=results/sweep/marble_maze.{shard}.jsonl
MERGED=results/marble_maze_sweep.jsonl
