"""Compares two runs of the same sweep row by row: how many rows took the same simulator
calls, nodes and physics steps, which rows changed outcome, and the per-row ratio of times to
solve (first run's over second's, over the rows both solved).

Usage: python3 scripts/compare_runs.py A B   (from the repository root)

A and B are result files, or `REV:path` for a file as committed at git revision REV (a run a
later run overwrote), e.g.
`python3 scripts/compare_runs.py 5012726:results/marble_maze_pylic_benchmark.jsonl results/marble_maze_pylic_benchmark.jsonl`.
Rows are matched by (method, task, planner seed).
"""
import json
import statistics
import subprocess
import sys


def read(spec):
    if ":" in spec and not spec.startswith("results/"):
        text = subprocess.run(["git", "show", spec], capture_output=True, text=True, check=True).stdout
    else:
        text = open(spec).read()
    rows = {}
    for line in text.splitlines():
        if line.strip():
            r = json.loads(line)
            rows[(r.get("method", "pylic"), r["task"], r["seed"])] = r
    return rows


def work(r):
    return (r["calls"], r["nodes"], r["sim_steps"])


def main(a_spec, b_spec):
    a, b = read(a_spec), read(b_spec)
    for method in sorted({k[0] for k in b}):
        keys = [k for k in b if k[0] == method and k in a]
        same = [k for k in keys if work(a[k]) == work(b[k])]
        flips = [(k[1], k[2], a[k]["solved"], b[k]["solved"]) for k in keys if a[k]["solved"] != b[k]["solved"]]
        both = [k for k in keys if a[k]["solved"] and b[k]["solved"]]
        ratios = [a[k]["elapsed_s"] / b[k]["elapsed_s"] for k in both]
        line = f"{method}: {len(keys)} rows in both, solved {sum(a[k]['solved'] for k in keys)} -> {sum(b[k]['solved'] for k in keys)}, same calls/nodes/steps {len(same)}"
        if ratios:
            line += f", time to solve first/second per row: median {statistics.median(ratios):.2f} ({min(ratios):.2f} to {max(ratios):.2f})"
        if flips:
            line += f", outcome changed (task, seed, first, second): {flips}"
        print(line)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
